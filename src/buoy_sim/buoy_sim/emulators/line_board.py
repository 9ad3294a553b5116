"""Base of the emulated bespoke boards (hull, ballast): NMEA-style lines, a streamed reading."""
from buoy_drivers.protocols import ascii_line
from buoy_drivers.protocols.stream_parser import ProtocolError, RangeError, UnknownMessage

from .device import DeviceEmulator


class LineBoardEmulator(DeviceEmulator):
    """A bespoke line-protocol board: streams a reading at a rate, answers commands."""

    codec = None           # protocol module with encode() and decode_fields()
    max_rate_hz = 0.0

    def __init__(self, rate_hz: float, seed: int):
        if not 0.0 <= rate_hz <= self.max_rate_hz:
            raise ValueError(f'{self.device} rate must be 0..{self.max_rate_hz} Hz, got {rate_hz}')
        super().__init__(seed)
        self.rate_hz = rate_hz
        self._framer = ascii_line.LineFramer()

    def stream_rate(self) -> float:
        """Return the streaming rate, Hz (0 = off)."""
        return self.rate_hz

    def _stream(self) -> list:
        return [self.codec.encode(self.reading()) for _ in range(self._frames_due())]

    def _set_rate(self, rate_hz: float) -> None:
        """Stream at ``rate_hz`` from now (the codec refuses rates outside 0..max_rate_hz)."""
        self.rate_hz = rate_hz
        self._restart_stream()

    def _answer(self, data: bytes) -> list:
        checksum_errors = self._framer.stats.checksum_errors
        sentences = self._framer.feed(data)
        replies = [ascii_line.DeviceError(ascii_line.ERROR_CHECKSUM, 'bad checksum')] * (
            self._framer.stats.checksum_errors - checksum_errors)
        for sentence in sentences:
            try:
                command = self.codec.decode_fields(sentence.fields)
            except UnknownMessage as error:
                replies.append(ascii_line.DeviceError(ascii_line.ERROR_UNKNOWN, str(error)))
                continue
            except RangeError as error:
                replies.append(ascii_line.DeviceError(ascii_line.ERROR_RANGE, str(error)))
                continue
            except ProtocolError as error:
                replies.append(ascii_line.DeviceError(ascii_line.ERROR_SYNTAX, str(error)))
                continue
            replies.append(self._execute(command))
        return [self.codec.encode(reply) for reply in replies]

    def reading(self):
        """Return the reading to stream now (the subclass)."""
        raise NotImplementedError

    def _execute(self, command):
        raise NotImplementedError
