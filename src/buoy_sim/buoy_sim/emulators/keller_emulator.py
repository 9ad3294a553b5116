"""Emulated Keller PAA-33X (Series 30) absolute pressure transmitter on RS485."""
from buoy_drivers.protocols import keller

from .device import DeviceEmulator
from .values import PressureTruth

_FUNCTION_OF = {keller.SerialNumberRequest: keller.FUNC_READ_SERIAL_NUMBER,
                keller.ReadChannelRequest: keller.FUNC_READ_CHANNEL_FLOAT}


class KellerEmulator(DeviceEmulator):
    """Answers functions 48, 69 and 73 (channels P1 and TOB1); requires F48 after power-up."""

    device = 'depth'

    def __init__(self, values=lambda now: PressureTruth(), address: int = 1,
                 serial_number: int = 123456, full_scale: float = 30e5,
                 noise: float = 20.0, temperature_noise: float = 0.01, seed: int = 0):
        if not 1 <= address <= keller.MAX_DEVICE_ADDRESS:
            raise ValueError(
                f'Keller address must be 1..{keller.MAX_DEVICE_ADDRESS}, got {address}'
            )
        super().__init__(seed)
        self.values = values
        self.address = address
        self.serial_number = serial_number
        self.full_scale = full_scale            # Pa, absolute range 0..full_scale
        self.resolution = full_scale * 2e-5     # Pa, 0.002 % FS
        self.noise = noise                      # Pa, standard deviation
        self.temperature_noise = temperature_noise
        self.initialised = False
        self._parser = keller.KellerParser(keller.ROLE_DEVICE)

    def power_cycle(self) -> None:
        """Supply interruption: the transmitter must be initialised again (F48)."""
        self.initialised = False
        self._parser.reset()

    def _on_fault_change(self) -> None:
        if self.unplugged:
            self.power_cycle()

    def _answer(self, data: bytes) -> list:
        return [keller.encode(self._reply(request)) for request in self._parser.feed(data)
                if request.address in (self.address, keller.TRANSPARENT_ADDRESS)]

    def _reply(self, request):
        if isinstance(request, keller.InitialiseRequest):
            status = 1 if self.initialised else 0
            self.initialised = True
            return keller.InitialiseResponse(self.address, 5, 20, 10, 30, 10, status)
        if isinstance(request, keller.UnknownRequest):
            return keller.ExceptionResponse(
                self.address, request.function, keller.EXC_NOT_IMPLEMENTED
            )
        function = _FUNCTION_OF[type(request)]
        if not self.initialised:
            return keller.ExceptionResponse(self.address, function, keller.EXC_NOT_INITIALISED)
        if isinstance(request, keller.SerialNumberRequest):
            return keller.SerialNumberResponse(self.address, self.serial_number)
        if request.channel > keller.MAX_CHANNEL:
            return keller.ExceptionResponse(self.address, function, keller.EXC_BAD_PARAMETER)
        return self._read_channel(request.channel)

    def _read_channel(self, channel: int):
        truth = self.values(self.now)
        status = 0
        if channel == keller.CHANNEL_P1:
            measured = truth.pressure + self.rng.gauss(0.0, self.noise)
            measured = round(measured / self.resolution) * self.resolution
            if not 0.0 <= measured <= self.full_scale:
                status |= keller.channel_error_bit(channel)
                measured = min(max(measured, 0.0), self.full_scale)
            value = measured / keller.PASCAL_PER_BAR
        elif channel == keller.CHANNEL_TOB1:
            value = round(truth.temperature + self.rng.gauss(0.0, self.temperature_noise), 2)
        else:                                   # channel not fitted on a standard transmitter
            value = 0.0
            status |= keller.channel_error_bit(channel)
        return keller.ReadChannelResponse(self.address, value, status)
