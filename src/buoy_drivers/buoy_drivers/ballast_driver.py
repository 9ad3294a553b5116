"""
ballast_driver: ``ballast/command`` -> ballast-pump controller -> ``ballast/state``.

On every (re)connection the driver sets the controller's streaming rate (``rate_hz``) and
asks for its tank limits; the accepted range is the intersection of those and the
``min_volume``/``max_volume`` parameters. Each streamed ``$BLST`` becomes ``ballast/state``,
which carries that range (``min_volume``/``max_volume``).
A target outside the range is clipped to it (counted, WARN). Commands pass the supervisor
check and the dead-man of :mod:`buoy_drivers.actuator_driver`; the safe state is the
lightest volume of the range (the tank's own lightest limit). A pump stall or
over-current (latched by the controller) is an ERROR on /diagnostics and the ``fault``
of the state; with ``recover_on_command`` the next accepted command clears the latch
(``$BLSC,CLR``) before the new target is sent.
"""
import math
import time

from buoy_msgs.msg import BallastCommand, BallastState
from buoy_runtime.parameters import flag, floating, require

from . import diagnostics, driver_base
from .actuator_driver import ActuatorDriver
from .command_guard import clip
from .link import reply_of
from .protocols import ascii_line, ballast

FAULT_PUMP = 'pump'
LATCHED_FLAGS = ballast.FLAG_STALL | ballast.FLAG_OVERCURRENT


FAULT_TEXT = {ballast.FAULT_STALL: 'pump stall (motor on, no flow)',
              ballast.FAULT_OVERCURRENT: 'pump over-current',
              ballast.FAULT_SENSOR: 'volume sensor out of range'}


class BallastDriver(ActuatorDriver):
    """ballast/command -> pump controller -> ballast/state."""

    node_name = 'ballast_driver'
    device = 'ballast'
    default_frame = 'ballast_link'
    default_baudrate = 115200
    default_rate_hz = 5.0
    max_rate_hz = ballast.MAX_RATE_HZ
    polled = False
    reply_timeout = 0.3
    frame_delimiter = b'\n'
    command_topic = 'ballast/command'
    command_type = BallastCommand
    command_name = 'ballast command'
    live_parameters = ActuatorDriver.guard_live_parameters + ('recover_on_command',)

    device_parameters = ActuatorDriver.guard_parameters + (
        floating('min_volume', -500e-6,
                 'Lowest accepted ballast volume, m^3 (relative to neutral trim)', -0.01, 0.01),
        floating('max_volume', 500e-6,
                 'Highest accepted ballast volume, m^3 (relative to neutral trim)', -0.01, 0.01),
        flag('recover_on_command', True,
             'Clear a latched stall / over-current when the next command arrives'),
    )

    def read_device_parameters(self) -> None:
        """Read min_volume/max_volume (m^3, min below max), recover_on_command, the guard's."""
        self.read_guard_parameters()
        value = self.get_parameter
        self.min_volume = value('min_volume').value
        self.max_volume = value('max_volume').value
        require(self.min_volume < self.max_volume, 'min_volume',
                f"({self.min_volume}) must be below 'max_volume' ({self.max_volume})")
        self.recover_on_command = value('recover_on_command').value

    def make_parser(self):
        """Return the controller-line parser."""
        return ballast.BallastParser()

    def create_interfaces(self) -> list:
        """ballast/state and ballast/command; the accepted range starts as the parameters'."""
        self.limits = (self.min_volume, self.max_volume)
        self.flags = 0
        self.state_publisher = self.create_lifecycle_publisher(BallastState, 'ballast/state', 10)
        return [self.state_publisher] + self.create_guard_interfaces()

    # --- controller requests (I/O thread) ----------------------------------------------
    def on_connected(self) -> None:
        """Set the streaming rate and ask for the tank limits."""
        rate = self.get_parameter('rate_hz').value
        resends = driver_base.SETUP_RESENDS
        self._request(ballast.SetRate(rate), 'rate', ballast.RateAck, resends)
        self._request(ballast.QueryLimits(), 'limits', ballast.Limits, resends)

    def _request(self, command, kind: str, ack_type, resends: int = 0) -> None:
        """Send ``command``; its acknowledgement or an error reply answers it."""
        self.request(ballast.encode(command), kind, reply_of(ack_type, ascii_line.DeviceError),
                     resends)

    def _set_target(self, target: float) -> None:
        if self.flags & LATCHED_FLAGS and self.recover_on_command:
            self.get_logger().warning(f'clearing the latched pump fault (flags {self.flags:02X}) '
                                      'before the new target')
            self._request(ballast.ClearFault(), 'clear', ballast.ClearAck)
        self._request(ballast.SetTarget(target), 'set', ballast.TargetAck)

    # --- ROS side ----------------------------------------------------------------------
    def execute(self, command: BallastCommand) -> bool:
        """Send the target clipped to the accepted range; refuse one not finite."""
        low, high = self.limits
        target = command.target_volume
        if not math.isfinite(target):
            self.refuse('ballast command', f'target {target} not finite')
            return False
        sent = clip(target, low, high)
        if sent != target:
            self.clipped(f'{target * 1e6:.1f} mL', f'{sent * 1e6:.1f} mL',
                         f'tank {low * 1e6:.1f}..{high * 1e6:.1f} mL')
        self.submit(lambda: self._set_target(sent))
        return True

    def safe_command(self) -> str:
        """Send the lightest volume of the accepted range."""
        lightest = self.limits[0]
        self.submit(lambda: self._set_target(lightest))
        return f'ballast to the lightest {lightest * 1e6:.1f} mL'

    def on_message(self, message, request, stamp) -> None:
        """Publish a reading; take the tank limits; a range error is a refusal."""
        if isinstance(message, ballast.BallastReading):
            self.publish_state(message, stamp)
        elif isinstance(message, ballast.Limits):
            self.limits = (max(self.min_volume, message.min_volume),
                           min(self.max_volume, message.max_volume))
            self.get_logger().info(
                f'tank limits {message.min_volume * 1e6:.1f}..{message.max_volume * 1e6:.1f} mL;'
                f' accepting {self.limits[0] * 1e6:.1f}..{self.limits[1] * 1e6:.1f} mL')
        elif isinstance(message, ascii_line.DeviceError):
            if message.code == ascii_line.ERROR_RANGE:
                self.refuse('ballast command', f'controller: {message.reason}')
            else:
                self.status.error(diagnostics.ERROR_DEVICE, time.monotonic())
                self.get_logger().warning(f'controller error {message.code}: {message.reason}',
                                          throttle_duration_sec=5.0)

    def publish_state(self, reading, stamp) -> None:
        """
        ballast/state of a reading with the accepted range; a latched pump fault is an ERROR.

        The range is the one commands are clipped to (the tank's limits once reported).
        """
        self.flags = reading.flags
        fault = ballast.fault_of(reading.flags)
        if fault == ballast.FAULT_NONE:
            self.status.clear_fault(FAULT_PUMP)
        else:
            where = ' at a tank limit' if reading.at_limit else ''
            self.status.set_fault(FAULT_PUMP, FAULT_TEXT[fault] + where)
        state = BallastState(volume=reading.volume, target_volume=reading.target,
                             flow_rate=reading.flow_rate, at_limit=reading.at_limit,
                             min_volume=self.limits[0], max_volume=self.limits[1], fault=fault)
        state.header.stamp = stamp
        state.header.frame_id = self.frame_id
        self.state_publisher.publish(state)

    def extra_diagnostics(self) -> list:
        """Return the controller flags (hex) and the accepted volume range (mL)."""
        return [('flags', '%02X' % self.flags),
                ('accepted_volume_ml',
                 '%.1f..%.1f' % (self.limits[0] * 1e6, self.limits[1] * 1e6))
                ] + self.guard_diagnostics()


def main(args=None):
    """Run the ballast_driver executable."""
    driver_base.main(BallastDriver, args)
