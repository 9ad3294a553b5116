"""
What the wing and ballast drivers share: the command path guarded by the supervisor.

An :class:`ActuatorDriver` subscribes its command topic and ``safety/status``
(buoy_msgs/SafetyStatus) and runs a :class:`~buoy_drivers.command_guard.CommandGuard`:

- while the last ``safety/status`` said armed, a command is executed only if every
  publisher on the command topic is the node ``supervisor_node``; otherwise it is
  ignored, counted (``commands_foreign``) and a WARN names the other publishers. rclpy
  (7.1) gives no publisher GID with a message, and the EventsExecutor gives no message
  info at all, so the driver cannot tell which publisher sent one message: it looks at the
  graph for each command. Disarmed, every command is executed.
- dead-man: armed, and no command executed for ``deadman_timeout`` s of the node clock
  (simulation time under ``use_sim_time``), the driver sends its safe state (subclass
  :meth:`safe_command`), logs an ERROR, reports the fault ``deadman`` (ERROR) and sends
  the safe state again every second until a command is executed. The last status holds
  when the supervisor goes silent (it may have died).
- a target outside the device's range is clipped to it: counted (``commands_clipped``),
  WARN with what was asked and what was sent.

Subclasses set ``command_topic``, ``command_type`` and ``command_name`` and implement
:meth:`execute` and :meth:`safe_command`.
"""
import time

from buoy_msgs.msg import SafetyStatus
from buoy_runtime.parameters import floating, require, text

from . import driver_base
from .command_guard import CommandGuard, DEADMAN_CHECK_PERIOD, TRIP

FAULT_DEADMAN = 'deadman'


class ActuatorDriver(driver_base.SerialDriverNode):
    """A driver that moves something: its commands pass the :class:`CommandGuard`."""

    command_topic = 'command'
    command_type = None
    command_name = 'command'       # e.g. 'wing command', in logs and diagnostics
    guard = None                   # the CommandGuard, from configure on

    guard_parameters = (
        floating('deadman_timeout', 5.0, 'Silence on the command topic while the supervisor '
                 'is armed after which the driver goes to its safe state, s', 0.5, 600.0),
        text('supervisor_node', 'safety', 'Name of the node whose commands are executed '
             'while it reports armed'),
    )
    guard_live_parameters = ('deadman_timeout', 'supervisor_node')

    # --- hooks for the subclasses ------------------------------------------------------
    def execute(self, command) -> bool:
        """Send an admitted command to the device; return False if it was refused."""
        raise NotImplementedError

    def safe_command(self):
        """Send the safe state (I/O thread work is submitted); return its description."""
        raise NotImplementedError

    # --- parameters and interfaces -----------------------------------------------------
    def read_guard_parameters(self) -> None:
        """Read deadman_timeout and supervisor_node (applied live to the guard)."""
        value = self.get_parameter
        self.deadman_timeout = value('deadman_timeout').value
        self.supervisor_node = value('supervisor_node').value.strip()
        require(self.supervisor_node, 'supervisor_node',
                "is empty: name the supervisor's node (e.g. safety)")
        if self.guard is not None:
            self.guard.dead_man.set_timeout(self.deadman_timeout)
            self.guard.supervisor = self.supervisor_node

    def create_guard_interfaces(self) -> list:
        """Subscribe the command topic and safety/status; start the dead-man timer."""
        self.guard = CommandGuard(self.deadman_timeout, self.supervisor_node)
        return [
            self.create_subscription(self.command_type, self.command_topic, self.on_command, 10),
            self.create_subscription(SafetyStatus, 'safety/status', self.on_safety_status, 10),
            self.create_timer(DEADMAN_CHECK_PERIOD, self.check_dead_man),
        ]

    def guard_diagnostics(self) -> list:
        """Return the guard's (key, value) pairs for /diagnostics."""
        return self.guard.values(self._now()) if self.guard is not None else []

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # --- the command path --------------------------------------------------------------
    def on_command(self, command) -> None:
        """Execute a command if the driver is active and the supervisor's rule admits it."""
        if not self.accepts_commands(self.command_name) or not self._admitted():
            return
        if not self.execute(command):
            return
        was_tripped = self.guard.dead_man.tripped
        self.guard.dead_man.command(self._now())
        if was_tripped:
            self.status.clear_fault(FAULT_DEADMAN)
            self.get_logger().info(f'{self.command_name} executed: dead-man released')

    def _admitted(self) -> bool:
        if not self.guard.dead_man.armed:
            return True
        publishers = self.get_publishers_info_by_topic(self.command_topic)
        foreign = self.guard.check_publishers(info.node_name for info in publishers)
        if not foreign:
            return True
        message = (f"{self.command_name} ignored: the supervisor '{self.guard.supervisor}' "
                   f"is armed and {', '.join(foreign)} also publishes on "
                   f"'{self.command_topic}' ({self.guard.foreign} ignored)")
        self.get_logger().warning(message, throttle_duration_sec=2.0)
        self.status.warn(message, time.monotonic())
        return False

    def clipped(self, asked: str, sent: str, limits: str) -> None:
        """Report a target clipped to the device's range: counted, logged, WARN."""
        self.guard.clipped += 1
        message = f'{self.command_name} clipped: asked {asked}, sent {sent} ({limits})'
        self.get_logger().warning(message, throttle_duration_sec=2.0)
        self.status.warn(message, time.monotonic())

    def on_safety_status(self, status: SafetyStatus) -> None:
        """Take the supervisor's armed flag (the dead-man runs only while armed)."""
        if self.guard.dead_man.status(status.armed, self._now()):
            self.get_logger().info(
                f'supervisor armed: dead-man on ({self.guard.dead_man.timeout:g} s)'
                if status.armed else 'supervisor disarmed: dead-man off')

    def check_dead_man(self) -> None:
        """Go to the safe state when the armed supervisor has been silent too long."""
        if not self.is_active or self.guard is None:
            return
        action = self.guard.dead_man.check(self._now())
        if action is None:
            return
        what = self.safe_command()
        if action == TRIP:
            reason = (f"dead-man: no {self.command_name} from '{self.guard.supervisor}' for "
                      f'{self.guard.dead_man.timeout:g} s while armed; {what}')
            self.get_logger().error(reason)
            self.status.set_fault(FAULT_DEADMAN, reason)
