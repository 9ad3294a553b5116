"""Emulated ROBOTIS Dynamixel XM430-W350 servo (Protocol 2.0), driving the wing directly."""
import math

from buoy_drivers.protocols import dynamixel as dxl

from .actuators import ServoModel
from .device import DeviceEmulator
from .faults import FAULT_OVERLOAD

# address -> (size, writable, minimum, maximum) of the emulated control-table items
_ITEMS = {
    dxl.MODEL_NUMBER[0]: (2, False, 0, 0xFFFF),
    dxl.FIRMWARE_VERSION[0]: (1, False, 0, 255),
    dxl.ID[0]: (1, True, 0, dxl.MAX_ID),
    dxl.OPERATING_MODE[0]: (1, False, 0, 16),
    dxl.MOVING_THRESHOLD[0]: (4, True, 0, 1023),
    dxl.MAX_POSITION_LIMIT[0]: (4, True, 0, 4095),
    dxl.MIN_POSITION_LIMIT[0]: (4, True, 0, 4095),
    dxl.TORQUE_ENABLE[0]: (1, True, 0, 1),
    dxl.HARDWARE_ERROR_STATUS[0]: (1, False, 0, 255),
    dxl.PROFILE_VELOCITY[0]: (4, True, 0, 32767),
    dxl.GOAL_POSITION[0]: (4, True, -1048575, 1048575),
    dxl.MOVING[0]: (1, False, 0, 1),
    dxl.PRESENT_VELOCITY[0]: (4, False, -(2 ** 31), 2 ** 31 - 1),
    dxl.PRESENT_POSITION[0]: (4, False, -(2 ** 31), 2 ** 31 - 1),
    dxl.PRESENT_TEMPERATURE[0]: (1, False, 0, 100),
}
TABLE_SIZE = 147
FIRMWARE = 46


class DynamixelEmulator(DeviceEmulator):
    """Answers Ping, Read, Write (one item at a time) and Reboot; overload latches until Reboot."""

    device = 'wing'
    device_faults = frozenset({FAULT_OVERLOAD})

    def __init__(
        self,
        servo=None,
        dxl_id: int = 1,
        min_position: int = 1024,
        max_position: int = 3072,
        position_noise_ticks: float = 0.3,
        seed: int = 0,
    ):
        if not 0 <= dxl_id <= dxl.MAX_ID:
            raise ValueError(f'Dynamixel ID must be 0..{dxl.MAX_ID}, got {dxl_id}')
        super().__init__(seed)
        self.servo = servo or ServoModel()
        self.position_noise_ticks = position_noise_ticks
        self.table = bytearray(TABLE_SIZE)
        self.hardware_error = 0
        self._parser = dxl.DynamixelParser()
        self._put(dxl.MODEL_NUMBER, dxl.MODEL_XM430_W350)
        self._put(dxl.FIRMWARE_VERSION, FIRMWARE)
        self._put(dxl.ID, dxl_id)
        self._put(dxl.OPERATING_MODE, 3)                     # position control
        self._put(dxl.MOVING_THRESHOLD, 10)
        self._put(dxl.MAX_POSITION_LIMIT, max_position)
        self._put(dxl.MIN_POSITION_LIMIT, min_position)
        self._put(dxl.PRESENT_TEMPERATURE, 25)
        self._put(dxl.GOAL_POSITION, dxl.position_from_angle(self.servo.angle))

    @property
    def dxl_id(self) -> int:
        """Return the servo ID in the control table."""
        return self.table[dxl.ID[0]]

    def _put(self, item, value: int) -> None:
        address, size = item
        self.table[address:address + size] = dxl.pack_value(value, size)

    def _get(self, item) -> int:
        address, size = item
        return dxl.unpack_value(bytes(self.table[address:address + size]), size)

    def _on_fault_change(self) -> None:
        if self.faults.active(FAULT_OVERLOAD):
            self.hardware_error |= dxl.HW_ERROR_OVERLOAD
            self.servo.set_torque(False)

    def _update(self, now: float) -> None:
        self.servo.step(now)
        present = dxl.position_from_angle(
            self.servo.angle
            + self.rng.gauss(0.0, self.position_noise_ticks)
            * 2
            * math.pi
            / dxl.TICKS_PER_REVOLUTION
        )
        goal = self._get(dxl.GOAL_POSITION)
        self._put(dxl.PRESENT_POSITION, present)
        self._put(dxl.PRESENT_VELOCITY, round(self.servo.velocity / dxl.VELOCITY_UNIT))
        moving = self.servo.torque_enabled and abs(goal - present) > self._get(
            dxl.MOVING_THRESHOLD
        )
        self._put(dxl.MOVING, int(moving))
        self._put(dxl.TORQUE_ENABLE, int(self.servo.torque_enabled))
        self._put(dxl.HARDWARE_ERROR_STATUS, self.hardware_error)

    def _answer(self, data: bytes) -> list:
        replies = []
        for packet in self._parser.feed(data):
            if not isinstance(packet, dxl.InstructionPacket) or packet.dxl_id not in (
                self.dxl_id,
                dxl.BROADCAST_ID,
            ):
                continue
            if packet.dxl_id == dxl.BROADCAST_ID and packet.instruction != dxl.INST_PING:
                self._execute(packet)  # broadcasts get no status, except Ping
                continue
            error, params = self._execute(packet)
            if self.hardware_error:
                error |= dxl.ERROR_ALERT
            replies.append(dxl.encode(dxl.StatusPacket(self.dxl_id, error, params)))
        return replies

    def _execute(self, packet):
        if packet.instruction == dxl.INST_PING:
            return 0, dxl.pack_value(dxl.MODEL_XM430_W350, 2) + bytes((FIRMWARE,))
        if packet.instruction == dxl.INST_READ:
            return self._read(packet.params)
        if packet.instruction == dxl.INST_WRITE:
            return self._write(packet.params), b''
        if packet.instruction == dxl.INST_REBOOT:
            if not self.faults.active(FAULT_OVERLOAD):
                self.hardware_error = 0
            self.servo.set_torque(False)
            self._update(self.now)
            return 0, b''
        return dxl.ERR_INSTRUCTION, b''

    def _read(self, params: bytes):
        if len(params) != 4:
            return dxl.ERR_DATA_LENGTH, b''
        address, length = params[0] | params[1] << 8, params[2] | params[3] << 8
        if length == 0 or address + length > TABLE_SIZE:
            return dxl.ERR_ACCESS, b''
        return 0, bytes(self.table[address:address + length])

    def _write(self, params: bytes) -> int:
        if len(params) < 3:
            return dxl.ERR_DATA_LENGTH
        address, data = params[0] | params[1] << 8, params[2:]
        item = _ITEMS.get(address)
        if item is None or not item[1]:
            return dxl.ERR_ACCESS
        size, _, minimum, maximum = item
        if len(data) != size:
            return dxl.ERR_DATA_LENGTH
        if address < dxl.EEPROM_END and self.servo.torque_enabled:
            return dxl.ERR_ACCESS                            # EEPROM is locked while torque is on
        value = dxl.unpack_value(data, size)
        if not minimum <= value <= maximum:
            return dxl.ERR_DATA_RANGE
        if address == dxl.GOAL_POSITION[0]:
            if not self._get(dxl.MIN_POSITION_LIMIT) <= value <= self._get(dxl.MAX_POSITION_LIMIT):
                return dxl.ERR_DATA_LIMIT
            self.servo.set_goal(dxl.angle_from_position(value),
                                self._get(dxl.PROFILE_VELOCITY) * dxl.VELOCITY_UNIT)
        elif address == dxl.TORQUE_ENABLE[0]:
            if value and self.hardware_error:
                return dxl.ERR_RESULT_FAIL                   # torque stays off until a Reboot
            self.servo.set_torque(bool(value))
        self.table[address:address + size] = data
        self._update(self.now)
        return 0
