"""Emulated hull-status board: internal pressure, temperature, humidity, leak contact."""
from buoy_drivers.protocols import ascii_line, hull

from .faults import FAULT_LEAK
from .line_board import LineBoardEmulator
from .values import HullTruth


class HullEmulator(LineBoardEmulator):
    """
    Streams $HULL readings (default 1 Hz); RATE and QRY commands.

    Leak fault wets the contact.
    """

    device = 'hull'
    device_faults = frozenset({FAULT_LEAK})
    codec = hull
    max_rate_hz = hull.MAX_RATE_HZ

    def __init__(
        self,
        values=lambda now: HullTruth(),
        rate_hz: float = 1.0,
        seed: int = 0,
        pressure_noise: float = 10.0,
        temperature_noise: float = 0.02,
        humidity_noise: float = 0.005,
    ):
        super().__init__(rate_hz, seed)
        self.values = values
        self.noise = (pressure_noise, temperature_noise, humidity_noise)

    def reading(self) -> hull.HullReading:
        """Return a noisy reading of the truth now (Pa, degC, 0..1)."""
        truth = self.values(self.now)
        pressure, temperature, humidity = self.noise
        g = self.rng.gauss
        return hull.HullReading(truth.internal_pressure + g(0.0, pressure),
                                truth.temperature + g(0.0, temperature),
                                min(1.0, max(0.0, truth.relative_humidity + g(0.0, humidity))),
                                truth.leak or self.faults.active(FAULT_LEAK))

    def _execute(self, command):
        if isinstance(command, hull.SetRate):
            self._set_rate(command.rate_hz)
            return hull.RateAck(self.rate_hz)
        if isinstance(command, hull.Query):
            return self.reading()
        return ascii_line.DeviceError(
            ascii_line.ERROR_UNKNOWN, f'{type(command).__name__} is board output'
        )
