"""Emulated ballast-pump controller: volume sensor, pump with flow and tank limits."""
from buoy_drivers.protocols import ascii_line, ballast

from .actuators import PumpModel
from .faults import FAULT_STALL
from .line_board import LineBoardEmulator

STALL_DETECT_TIME = 0.5     # s of commanded motion without flow before the stall flag latches
VOLUME_RESOLUTION = 0.1e-6  # m^3, the volume sensor's step (0.1 mL)


class BallastEmulator(LineBoardEmulator):
    """Streams $BLST (default 2 Hz); SET/STOP/QRY/LIM/RATE/CLR; stall fault jams the pump."""

    device = 'ballast'
    device_faults = frozenset({FAULT_STALL})
    codec = ballast
    max_rate_hz = ballast.MAX_RATE_HZ

    def __init__(
        self, pump=None, rate_hz: float = 2.0, seed: int = 0, volume_noise: float = 0.05e-6
    ):
        super().__init__(rate_hz, seed)
        self.pump = pump or PumpModel()
        self.volume_noise = volume_noise
        self.latched = 0                # FLAG_STALL / FLAG_OVERCURRENT latched until CLR
        self._no_flow_since = None

    def _on_fault_change(self) -> None:
        self.pump.jammed = self.faults.active(FAULT_STALL)

    def _update(self, now: float) -> None:
        self.pump.step(now)
        if self.pump.commanded and self.pump.flow_rate == 0.0:
            if self._no_flow_since is None:
                self._no_flow_since = now
            if now - self._no_flow_since >= STALL_DETECT_TIME:
                self.latched |= ballast.FLAG_STALL
                self.pump.set_target(self.pump.volume)   # the controller switches the motor off
        else:
            self._no_flow_since = None

    def flags(self) -> int:
        """Return the controller flags now (ballast.FLAG_* bits)."""
        pump = self.pump
        flags = self.latched
        if pump.commanded and not self.latched:
            flags |= ballast.FLAG_MOVING
        if pump.volume <= pump.min_volume:
            flags |= ballast.FLAG_AT_MIN
        if pump.volume >= pump.max_volume:
            flags |= ballast.FLAG_AT_MAX
        return flags

    def reading(self) -> ballast.BallastReading:
        """Return a measured, quantised state line of the pump (m^3, m^3/s)."""
        measured = self.pump.volume + self.rng.gauss(0.0, self.volume_noise)
        measured = round(measured / VOLUME_RESOLUTION) * VOLUME_RESOLUTION
        return ballast.BallastReading(
            measured, self.pump.target, self.pump.flow_rate, self.flags()
        )

    def _execute(self, command):
        pump = self.pump
        if isinstance(command, ballast.SetTarget):
            if not pump.min_volume <= command.target <= pump.max_volume:
                return ascii_line.DeviceError(
                    ascii_line.ERROR_RANGE, f'target {command.target * 1e6:.1f} mL outside tank '
                    f'{pump.min_volume * 1e6:.1f}..{pump.max_volume * 1e6:.1f} mL')
            if self.latched:
                return ascii_line.DeviceError(ascii_line.ERROR_FAULT,
                                              f'fault flags {self.latched:02X} latched; send CLR')
            pump.set_target(command.target)
            return ballast.TargetAck('SET', pump.target)
        if isinstance(command, ballast.Stop):
            pump.set_target(pump.volume)
            return ballast.TargetAck('STOP', pump.target)
        if isinstance(command, ballast.Query):
            return self.reading()
        if isinstance(command, ballast.QueryLimits):
            return ballast.Limits(pump.min_volume, pump.max_volume, pump.max_flow_rate)
        if isinstance(command, ballast.SetRate):
            self._set_rate(command.rate_hz)
            return ballast.RateAck(self.rate_hz)
        if isinstance(command, ballast.ClearFault):
            if self.faults.active(FAULT_STALL):
                return ascii_line.DeviceError(ascii_line.ERROR_FAULT, 'pump still jammed')
            self.latched = 0
            self._no_flow_since = None
            return ballast.ClearAck()
        return ascii_line.DeviceError(
            ascii_line.ERROR_UNKNOWN, f'{type(command).__name__} is controller output'
        )
