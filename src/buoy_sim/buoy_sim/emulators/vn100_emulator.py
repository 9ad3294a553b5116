"""Emulated VectorNav VN-100 IMU/AHRS on its ASCII serial protocol."""
import math

from buoy_drivers.protocols import vn100
from buoy_drivers.protocols.ascii_line import LineFramer
from buoy_drivers.protocols.stream_parser import ProtocolError, UnknownMessage

from .device import DeviceEmulator
from .faults import FAULT_FREEZE
from .values import ImuTruth


class Vn100Emulator(DeviceEmulator):
    """
    Streams $VNYMR at the configured rate; answers RRG 6/7/27 and WRG 6/7, else $VNERR.

    The ``freeze`` fault makes it repeat its last sample, noise and all, as a wedged AHRS
    filter does: the stream goes on at its rate, its values stop changing.
    """

    device = 'imu'
    device_faults = frozenset({FAULT_FREEZE})

    def __init__(
        self,
        values=lambda now: ImuTruth(),
        rate_hz: int = 40,
        seed: int = 0,
        attitude_noise: float = math.radians(0.05),
        heading_noise: float = math.radians(0.3),
        gyro_noise: float = 1e-3,
        accel_noise: float = 1e-2,
        mag_noise: float = 1e-7,
    ):
        if rate_hz not in vn100.ASYNC_FREQUENCIES_HZ:
            raise ValueError(
                f'VN-100 output rate must be one of {vn100.ASYNC_FREQUENCIES_HZ} Hz, got {rate_hz}'
            )
        super().__init__(seed)
        self.values = values
        self.output_type = vn100.ADOR_YMR
        self.rate_hz = rate_hz
        self.noise = (attitude_noise, heading_noise, gyro_noise, accel_noise, mag_noise)
        self._framer = LineFramer(vn100.CHECKSUMS, accept_wildcard=True)
        self._last = None

    def stream_rate(self) -> float:
        """Return the $VNYMR rate, Hz, while the output type is YMR; else 0."""
        return self.rate_hz if self.output_type == vn100.ADOR_YMR else 0.0

    def measurement(self) -> vn100.YmrMeasurement:
        """One noisy, quantised (by printing) YMR sample of the truth now (frozen: the last)."""
        if self._last is not None and self.faults.active(FAULT_FREEZE):
            return self._last
        attitude, heading, gyro, accel, mag = self.noise
        truth = self.values(self.now)
        g = self.rng.gauss
        yaw = math.remainder(truth.yaw + g(0.0, heading), 2 * math.pi)
        self._last = vn100.YmrMeasurement(
            yaw, truth.pitch + g(0.0, attitude), truth.roll + g(0.0, attitude),
            tuple(b + g(0.0, mag) for b in truth.magnetic_field),
            tuple(a + g(0.0, accel) for a in truth.specific_force),
            tuple(w + g(0.0, gyro) for w in truth.angular_rate))
        return self._last

    def _stream(self) -> list:
        return [vn100.encode(self.measurement()) for _ in range(self._frames_due())]

    def _answer(self, data: bytes) -> list:
        checksum_errors = self._framer.stats.checksum_errors
        sentences = self._framer.feed(data)
        replies = [vn100.ErrorReply(vn100.ERR_INVALID_CHECKSUM)] * (
            self._framer.stats.checksum_errors - checksum_errors)
        for sentence in sentences:
            try:
                command = vn100.decode_fields(sentence.fields, vn100.ROLE_DEVICE)
            except UnknownMessage:
                replies.append(vn100.ErrorReply(vn100.ERR_INVALID_COMMAND))
                continue
            except ProtocolError:
                replies.append(vn100.ErrorReply(vn100.ERR_INVALID_PARAMETER))
                continue
            replies.append(self._execute(command))
        return [vn100.encode(reply) for reply in replies]

    def _execute(self, command):
        if isinstance(command, vn100.ReadRegister):
            if command.register == vn100.REG_ASYNC_OUTPUT_TYPE:
                return vn100.RegisterReply('RRG', command.register, (str(self.output_type),))
            if command.register == vn100.REG_ASYNC_OUTPUT_FREQUENCY:
                return vn100.RegisterReply('RRG', command.register, (str(self.rate_hz),))
            if command.register == vn100.REG_YMR:
                return vn100.RegisterReply('RRG', command.register, self.measurement().to_values())
            return vn100.ErrorReply(vn100.ERR_INVALID_REGISTER)
        if isinstance(command, vn100.WriteRegister):
            if command.register == vn100.REG_YMR:
                return vn100.ErrorReply(vn100.ERR_UNAUTHORIZED_ACCESS)
            if command.register not in (
                vn100.REG_ASYNC_OUTPUT_TYPE,
                vn100.REG_ASYNC_OUTPUT_FREQUENCY,
            ):
                return vn100.ErrorReply(vn100.ERR_INVALID_REGISTER)
            if not command.values:
                return vn100.ErrorReply(vn100.ERR_NOT_ENOUGH_PARAMETERS)
            if len(command.values) > 1:
                return vn100.ErrorReply(vn100.ERR_TOO_MANY_PARAMETERS)
            try:
                value = int(command.values[0])
            except ValueError:
                return vn100.ErrorReply(vn100.ERR_INVALID_PARAMETER)
            if command.register == vn100.REG_ASYNC_OUTPUT_TYPE:
                if value not in (vn100.ADOR_OFF, vn100.ADOR_YMR):
                    return vn100.ErrorReply(vn100.ERR_INVALID_PARAMETER)
                self.output_type = value
            else:
                if value not in vn100.ASYNC_FREQUENCIES_HZ:
                    return vn100.ErrorReply(vn100.ERR_INVALID_PARAMETER)
                self.rate_hz = value
            self._restart_stream()
            return vn100.RegisterReply('WRG', command.register, (str(value),))
        return vn100.ErrorReply(
            vn100.ERR_INVALID_COMMAND
        )  # a reply-only sentence sent to the sensor
