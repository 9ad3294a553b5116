"""
wing_driver: ``wing/command`` -> Dynamixel Protocol 2.0 wing servo -> ``wing/state``.

Each poll (``rate_hz``) reads the control table from Torque Enable (64) to Present
Position (132..135) in one Read and publishes ``wing/state`` (with the accepted range
``min_angle``/``max_angle``). A command inside
[min_angle, max_angle] writes Profile Velocity (from ``max_rate``, else the parameter
``default_rate``) and Goal Position; an angle outside it is clipped to it (counted, WARN).
Commands pass the supervisor check and the dead-man of :mod:`buoy_drivers.actuator_driver`;
the safe state is Argo mode, alpha_w = pi/2 clipped to the limits, at ``default_rate``.
Servo angle = alpha_w + ``angle_offset``. A hardware error (e.g. overload) is an ERROR on
/diagnostics and shows in ``wing/state``; the servo latches it with the torque off. With
``recover_on_command`` the next accepted command reboots the servo, re-enables the torque
and then moves; without it the wing stays limp until an operator reboots the servo.
With ``publish_joint_state`` (the default) each state also goes out as sensor_msgs/JointState
on ``joint_states``: joint ``wing_joint`` (base_link -> wing_link, about y), position alpha_w
(rad), velocity (rad/s), the reading's stamp; one message built once and refilled.
"""
import math
import time

from buoy_msgs.msg import WingCommand, WingState
from buoy_runtime.parameters import flag, floating, integer, require
from sensor_msgs.msg import JointState

from . import diagnostics, driver_base
from .actuator_driver import ActuatorDriver
from .command_guard import clip
from .link import reply_of
from .protocols import dynamixel as dxl

BLOCK_START = dxl.TORQUE_ENABLE[0]
BLOCK_LENGTH = dxl.PRESENT_POSITION[0] + dxl.PRESENT_POSITION[1] - BLOCK_START
FAULT_HARDWARE = 'hardware'
HARDWARE_ERROR_NAMES = ((dxl.HW_ERROR_INPUT_VOLTAGE, 'input voltage'),
                        (dxl.HW_ERROR_OVERHEATING, 'overheating'),
                        (dxl.HW_ERROR_ENCODER, 'encoder'),
                        (dxl.HW_ERROR_ELECTRICAL_SHOCK, 'electrical shock'),
                        (dxl.HW_ERROR_OVERLOAD, 'overload'))
MAX_PROFILE_VELOCITY = 32767
WING_JOINT = 'wing_joint'        # the joint of joint_states: base_link -> wing_link, about y


def hardware_error_text(bits: int) -> str:
    """Name the Hardware Error Status bits set in ``bits`` ('none' if none)."""
    return ', '.join(name for bit, name in HARDWARE_ERROR_NAMES if bits & bit) or 'none'


class WingDriver(ActuatorDriver):
    """wing/command -> Dynamixel servo -> wing/state."""

    node_name = 'wing_driver'
    device = 'wing'
    default_frame = 'wing_link'
    default_baudrate = 57600
    default_rate_hz = 20.0
    max_rate_hz = 100.0
    reply_timeout = 0.05
    command_topic = 'wing/command'
    command_type = WingCommand
    command_name = 'wing command'
    live_parameters = ActuatorDriver.guard_live_parameters + (
        'angle_offset', 'default_rate', 'recover_on_command')

    device_parameters = ActuatorDriver.guard_parameters + (
        integer('servo_id', 1, 'Dynamixel ID of the wing servo', 0, dxl.MAX_ID),
        floating('min_angle', -math.pi / 2, 'Lowest accepted alpha_w, rad', -math.pi, math.pi),
        floating('max_angle', math.pi / 2, 'Highest accepted alpha_w, rad', -math.pi, math.pi),
        floating('angle_offset', 0.0, 'Servo shaft angle at alpha_w = 0 (calibration), rad',
                 -math.pi, math.pi),
        floating('default_rate', 1.0, 'Slew rate when a command gives max_rate 0, rad/s',
                 0.01, 6.0),
        flag('recover_on_command', True, 'Reboot the servo to clear a latched hardware error '
             'when the next command arrives'),
        flag('publish_joint_state', True, 'Also publish each state on joint_states '
             f'(sensor_msgs/JointState, joint {WING_JOINT})'),
    )

    def read_device_parameters(self) -> None:
        """Read the servo id, the angle limits and offset (rad, min below max), rates, guard."""
        self.read_guard_parameters()
        value = self.get_parameter
        self.servo_id = value('servo_id').value
        self.min_angle = value('min_angle').value
        self.max_angle = value('max_angle').value
        self.angle_offset = value('angle_offset').value
        self.default_rate = value('default_rate').value
        self.recover_on_command = value('recover_on_command').value
        self.publish_joint_state = value('publish_joint_state').value
        require(self.min_angle < self.max_angle, 'min_angle',
                f"({self.min_angle}) must be below 'max_angle' ({self.max_angle})")

    def make_parser(self):
        """Return the Dynamixel parser that checks the state block read at each poll."""
        return dxl.DynamixelParser(read_block=(BLOCK_START, BLOCK_LENGTH))

    def create_interfaces(self) -> list:
        """wing/state, wing/command and (``publish_joint_state``) joint_states."""
        self.hardware_error = 0
        self.state_publisher = self.create_lifecycle_publisher(WingState, 'wing/state', 10)
        interfaces = [self.state_publisher] + self.create_guard_interfaces()
        self.joint_publisher = None
        if self.publish_joint_state:
            # Built once, refilled for each reading (on the I/O thread only).
            self.joint_state = JointState(name=[WING_JOINT], position=[0.0], velocity=[0.0])
            self.joint_publisher = self.create_lifecycle_publisher(JointState, 'joint_states', 10)
            interfaces.append(self.joint_publisher)
        return interfaces

    # --- servo requests (I/O thread) ---------------------------------------------------
    def _request(self, packet, kind: str) -> None:
        """Send ``packet``; the servo's next status packet answers it."""
        self.request(dxl.encode(packet), kind, reply_of(
            dxl.StatusPacket, where=lambda status: status.dxl_id == self.servo_id))

    def on_connected(self) -> None:
        """Enable the torque."""
        self._request(dxl.write(self.servo_id, dxl.TORQUE_ENABLE, 1), 'torque on')

    def poll(self) -> None:
        """Read the control table block from Torque Enable to Present Position."""
        self._request(dxl.read(self.servo_id, (BLOCK_START, 1), BLOCK_LENGTH), 'state')

    def _move(self, angle: float, rate: float) -> None:
        if self.hardware_error and self.recover_on_command:
            errors = hardware_error_text(self.hardware_error)
            self.get_logger().warning(f'rebooting the servo to clear hardware error '
                                      f'({errors}) before moving')
            self._request(dxl.reboot(self.servo_id), 'reboot')
            self._request(dxl.write(self.servo_id, dxl.TORQUE_ENABLE, 1), 'torque on')
        velocity = min(MAX_PROFILE_VELOCITY, max(1, round(rate / dxl.VELOCITY_UNIT)))
        self._request(dxl.write(self.servo_id, dxl.PROFILE_VELOCITY, velocity), 'profile velocity')
        goal = dxl.position_from_angle(angle + self.angle_offset)
        self._request(dxl.write(self.servo_id, dxl.GOAL_POSITION, goal), 'goal position')

    # --- ROS side ----------------------------------------------------------------------
    def execute(self, command: WingCommand) -> bool:
        """Move to the angle clipped to the limits; refuse a command not finite or a rate < 0."""
        problem = self.check_command(command)
        if problem:
            self.refuse('wing command', problem)
            return False
        angle = clip(command.angle, self.min_angle, self.max_angle)
        if angle != command.angle:
            self.clipped(f'{math.degrees(command.angle):.1f} deg',
                         f'{math.degrees(angle):.1f} deg',
                         f'limits {math.degrees(self.min_angle):.1f}..'
                         f'{math.degrees(self.max_angle):.1f} deg')
        rate = command.max_rate if command.max_rate > 0 else self.default_rate
        self.submit(lambda: self._move(angle, rate))
        return True

    def check_command(self, command: WingCommand) -> str:
        """Why the command cannot be executed, or '' if it can."""
        if not math.isfinite(command.angle) or not math.isfinite(command.max_rate):
            return f'angle {command.angle} / max_rate {command.max_rate} not finite'
        if command.max_rate < 0:
            return f'max_rate {command.max_rate} rad/s is negative'
        return ''

    def safe_command(self) -> str:
        """Move to Argo mode: alpha_w = pi/2 clipped to the limits, at default_rate."""
        argo = clip(math.pi / 2, self.min_angle, self.max_angle)
        self.submit(lambda: self._move(argo, self.default_rate))
        return f'wings to Argo {math.degrees(argo):.1f} deg'

    def on_message(self, message, request, stamp) -> None:
        """Count a servo error; publish the answer to a state read."""
        now = time.monotonic()
        if not isinstance(message, dxl.StatusPacket) or message.dxl_id != self.servo_id:
            return
        if message.error_number:
            self.status.error(diagnostics.ERROR_DEVICE, now)
            self.get_logger().warning(f'servo error {message.error_number} to the '
                                      f'{request.kind if request else "unexpected"} request',
                                      throttle_duration_sec=5.0)
        if request is None or request.kind != 'state' or len(message.params) != BLOCK_LENGTH:
            return
        self.publish_state(message.params, stamp)

    def publish_state(self, block: bytes, stamp) -> None:
        """wing/state of a control table block and the accepted range; a hardware error: ERROR."""
        def item(control):
            address, size = control
            offset = address - BLOCK_START
            return dxl.unpack_value(block[offset:offset + size], size)
        self.hardware_error = item(dxl.HARDWARE_ERROR_STATUS)
        if self.hardware_error:
            self.status.set_fault(FAULT_HARDWARE, 'servo hardware error: '
                                  f'{hardware_error_text(self.hardware_error)}'
                                  ' (torque off)')
        else:
            self.status.clear_fault(FAULT_HARDWARE)
        state = WingState()
        state.header.stamp = stamp
        state.header.frame_id = self.frame_id
        state.angle = dxl.angle_from_position(item(dxl.PRESENT_POSITION)) - self.angle_offset
        state.target = dxl.angle_from_position(item(dxl.GOAL_POSITION)) - self.angle_offset
        state.velocity = item(dxl.PRESENT_VELOCITY) * dxl.VELOCITY_UNIT
        state.moving = bool(item(dxl.MOVING))
        state.torque_enabled = bool(item(dxl.TORQUE_ENABLE))
        state.hardware_error = self.hardware_error
        state.min_angle, state.max_angle = self.min_angle, self.max_angle
        self.state_publisher.publish(state)
        if self.joint_publisher is not None:
            joint = self.joint_state
            joint.header.stamp = stamp
            joint.position[0], joint.velocity[0] = state.angle, state.velocity
            self.joint_publisher.publish(joint)

    def extra_diagnostics(self) -> list:
        """Return the servo's hardware errors, named."""
        return [('hardware_error', hardware_error_text(self.hardware_error))
                ] + self.guard_diagnostics()


def main(args=None):
    """Run the wing_driver executable."""
    driver_base.main(WingDriver, args)
