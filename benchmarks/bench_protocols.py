"""
Parser throughput (frames/s) per device protocol.

Each parser is fed a stream of valid frames in 256-byte chunks (as a serial read
returns them). References measured in the same run: a raw scan that only finds frame
boundaries and checks the checksum (bytes.split for ASCII lines, fixed-length slicing +
CRC for binary frames: the ceiling), and the same parser fed one byte at a time (the
worst case a serial read can produce).
"""
import math
import time

from buoy_drivers.protocols import ballast, dynamixel, hull, keller, vn100
from buoy_drivers.protocols.checksums import crc16_dynamixel, crc16_modbus, xor8
from report import HIGHER, report

FRAMES = 2000
CHUNK = 256


def _line_scan(stream: bytes) -> int:
    count = 0
    for line in stream.split(b'\n'):
        body, _, tail = line.rstrip(b'\r').partition(b'*')
        if tail and int(tail, 16) == xor8(body[1:]):
            count += 1
    return count


def _fixed_scan(crc, length, high_first):
    def scan(stream: bytes) -> int:
        count = 0
        for start in range(0, len(stream), length):
            frame = stream[start:start + length]
            value = (frame[-2] << 8 | frame[-1]) if high_first else (frame[-1] << 8 | frame[-2])
            count += crc(frame[:-2]) == value
        return count
    return scan


def _rate(function, stream: bytes) -> float:
    start = time.perf_counter()
    count = function(stream)
    elapsed = time.perf_counter() - start
    if count != FRAMES:
        raise RuntimeError(f'decoded {count} frames of {FRAMES}')
    return count / elapsed


def _chunked(make):
    def run(stream):
        parser = make()
        return sum(len(parser.feed(stream[i:i + CHUNK])) for i in range(0, len(stream), CHUNK))
    return run


def _bytewise(make):
    def run(stream):
        parser = make()
        return sum(len(parser.feed(stream[i:i + 1])) for i in range(len(stream)))
    return run


def main() -> None:
    ymr = vn100.YmrMeasurement(0.1, math.radians(12.0), -0.02, (2e-5, 0.0, 4.5e-5),
                               (0.1, 0.0, -9.8), (0.0, 0.01, 0.0))
    status = dynamixel.StatusPacket(1, 0, dynamixel.pack_value(2048, 4))
    cases = [
        ('keller F73 reply', lambda: keller.KellerParser(keller.ROLE_HOST),
         keller.encode(keller.ReadChannelResponse(1, 1.2345, 0)),
         _fixed_scan(crc16_modbus, 9, True)),
        ('vn100 $VNYMR', vn100.Vn100Parser, vn100.encode(ymr), _line_scan),
        ('hull $HULL', hull.HullParser,
         hull.encode(hull.HullReading(101325.0, 20.5, 0.42, False)), _line_scan),
        ('dynamixel status', dynamixel.DynamixelParser, dynamixel.encode(status),
         _fixed_scan(crc16_dynamixel, len(dynamixel.encode(status)), False)),
        ('ballast $BLST', ballast.BallastParser,
         ballast.encode(ballast.BallastReading(1e-4, 2e-4, 1e-6, 1)), _line_scan),
    ]
    print(f'{FRAMES} frames per protocol, parser fed {CHUNK}-byte chunks')
    for name, make, frame, scan in cases:
        stream = frame * FRAMES
        chunked = _rate(_chunked(make), stream)
        report('protocols', f'{name} parser, {CHUNK}-byte chunks', chunked, 'frames/s',
               'raw scan (boundaries + checksum)', _rate(scan, stream), HIGHER)
        report('protocols', f'{name} parser, one byte at a time', _rate(_bytewise(make), stream),
               'frames/s', f'{CHUNK}-byte chunks', chunked, HIGHER)


if __name__ == '__main__':
    main()
