"""Decoding recorded CDR with the definition stored in the bag (no ROS install needed)."""
import json

from mcap.records import Schema
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap_ros2.decoder import DecoderFactory


class DecodeError(ValueError):
    """A message type whose stored definition cannot be used, or bytes that do not decode."""


class Decoders:
    """One decoder per message type, built from the bag's own schema texts."""

    def __init__(self, definitions):
        self.definitions = definitions    # type name -> ros2msg full text
        self._factory = DecoderFactory()
        self._decoders = {}

    def decoder(self, type_name):
        """Return the CDR decoder of ``type_name`` from the bag's definitions."""
        if type_name not in self._decoders:
            text = self.definitions.get(type_name)
            if not text:
                raise DecodeError(f"message type '{type_name}' has no definition in the bag")
            try:
                schema = Schema(id=len(self._decoders) + 1, name=type_name,
                                encoding=SchemaEncoding.ROS2, data=text.encode())
                self._decoders[type_name] = self._factory.decoder_for(MessageEncoding.CDR, schema)
            except Exception as error:  # the parser raises several kinds on bad text
                raise DecodeError(f"definition of '{type_name}' in the bag is unusable: {error}") \
                    from error
        return self._decoders[type_name]

    def decode(self, type_name, data):
        """Decode one CDR message of ``type_name``; DecodeError if it does not."""
        decoder = self.decoder(type_name)
        try:
            return decoder(data)
        except Exception as error:  # short or garbled CDR
            raise DecodeError(f"a '{type_name}' message does not decode: {error!r}") from error


def _is_message(value):
    return hasattr(value, '__slots__') and hasattr(value, '_type')


def _plain(value):
    """Return a decoded value as JSON-ready plain data."""
    if _is_message(value):
        return {name: _plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    return value


def flatten(message, prefix=''):
    """{'a.b.c': scalar} of a decoded message; arrays become one JSON cell."""
    out = {}
    for name in message.__slots__:
        value = getattr(message, name)
        key = prefix + name
        if _is_message(value):
            out.update(flatten(value, key + '.'))
        elif isinstance(value, (list, tuple, bytes, bytearray)):
            out[key] = json.dumps(_plain(value))
        else:
            out[key] = value
    return out
