"""Dynamixel XM430 emulator: control table, motion, limits, EEPROM lock, overload fault."""
from buoy_drivers.protocols import dynamixel as dxl
from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
import pytest


def transact(emulator, packet, now=0.0):
    return dxl.DynamixelParser().feed(emulator.feed(dxl.encode(packet), now))


def read_value(emulator, item, now):
    [status] = transact(emulator, dxl.read(1, item), now)
    return status, dxl.unpack_value(status.params, item[1])


def test_ping_reports_xm430():
    [status] = transact(DynamixelEmulator(), dxl.ping(1))
    assert dxl.unpack_value(status.params[:2], 2) == dxl.MODEL_XM430_W350


def test_moves_to_goal_at_profile_velocity():
    emulator = DynamixelEmulator(position_noise_ticks=0.0)
    assert transact(emulator, dxl.write(1, dxl.TORQUE_ENABLE, 1)) == [dxl.StatusPacket(1, 0)]
    transact(emulator, dxl.write(1, dxl.PROFILE_VELOCITY, 50))   # 50 x 0.229 rpm = 1.2 rad/s
    transact(emulator, dxl.write(1, dxl.GOAL_POSITION, 2560))    # +45 degrees
    assert read_value(emulator, dxl.MOVING, 0.1)[1] == 1
    _, velocity = read_value(emulator, dxl.PRESENT_VELOCITY, 0.2)
    assert velocity == pytest.approx(50, abs=1)
    _, position = read_value(emulator, dxl.PRESENT_POSITION, 2.0)
    assert position == 2560
    assert read_value(emulator, dxl.MOVING, 2.0)[1] == 0


@pytest.mark.parametrize('packet, error', [
    (dxl.write(1, dxl.GOAL_POSITION, 3500), dxl.ERR_DATA_LIMIT),   # beyond +90 degrees
    (dxl.write(1, dxl.TORQUE_ENABLE, 2), dxl.ERR_DATA_RANGE),
    (dxl.write(1, dxl.PRESENT_POSITION, 0), dxl.ERR_ACCESS),
    (dxl.InstructionPacket(1, dxl.INST_WRITE, b'\x74\x00\x00\x02'), dxl.ERR_DATA_LENGTH),
    (dxl.InstructionPacket(1, 0x06, b'\x01'), dxl.ERR_INSTRUCTION),
])
def test_refusals(packet, error):
    [status] = transact(DynamixelEmulator(), packet)
    assert status.error == error


def test_eeprom_locked_while_torque_on():
    emulator = DynamixelEmulator()
    transact(emulator, dxl.write(1, dxl.TORQUE_ENABLE, 1))
    assert (
        transact(emulator, dxl.write(1, dxl.MAX_POSITION_LIMIT, 4000))[0].error == dxl.ERR_ACCESS
    )


def test_overload_sets_alert_drops_torque_and_needs_reboot():
    emulator = DynamixelEmulator()
    transact(emulator, dxl.write(1, dxl.TORQUE_ENABLE, 1))
    emulator.inject('overload', duration=1.0, now=0.0)
    status, hw_error = read_value(emulator, dxl.HARDWARE_ERROR_STATUS, 0.1)
    assert status.alert and hw_error == dxl.HW_ERROR_OVERLOAD
    assert read_value(emulator, dxl.TORQUE_ENABLE, 0.1)[1] == 0
    assert (
        transact(emulator, dxl.write(1, dxl.TORQUE_ENABLE, 1), 0.2)[0].error_number
        == dxl.ERR_RESULT_FAIL
    )
    assert (
        read_value(emulator, dxl.HARDWARE_ERROR_STATUS, 2.0)[1] == dxl.HW_ERROR_OVERLOAD
    )  # latched
    assert transact(emulator, dxl.reboot(1), 2.0) == [dxl.StatusPacket(1, 0)]
    assert read_value(emulator, dxl.HARDWARE_ERROR_STATUS, 2.1) == (
        dxl.StatusPacket(1, 0, b'\x00'),
        0,
    )


def test_other_id_and_broadcast_write_get_no_status():
    emulator = DynamixelEmulator()
    assert transact(emulator, dxl.ping(2)) == []
    assert transact(emulator, dxl.write(dxl.BROADCAST_ID, dxl.TORQUE_ENABLE, 1)) == []
    assert read_value(emulator, dxl.TORQUE_ENABLE, 0.0)[1] == 1
