"""
What every serial driver node shares: parameters, the lifecycle, topics' stamps, /diagnostics.

A :class:`SerialDriverNode` is an rclpy LifecycleNode around a ROS-free
:class:`~buoy_drivers.link.DeviceLink` (the I/O thread, polls, request/reply matching,
reconnects):

- configure: read and check the parameters, open the port, build the link; FAILURE (reason
  logged) if either is wrong. With ``autostart`` (default true) the node configures and
  activates itself at start-up and, while the device is missing, retries configure every
  ``reconnect_period``: a port that appears within ``startup_grace`` is normal start-up
  (INFO), later it is an ERROR. With ``autostart`` false a lifecycle manager drives it.
- activate: start the link's I/O thread and the publishers; deactivate: stop both;
  cleanup / shutdown: close the port and drop the ROS interfaces.
- ``ros2 param set``: while configured, a parameter in ``live_parameters`` takes effect at
  once; any other is refused with the reason (it is read at configure); unconfigured, every
  change is accepted for the next configure. ``autostart`` is read-only.

Subclasses set ``device``, the defaults and ``device_parameters`` and implement
:meth:`make_parser`, :meth:`create_interfaces`, :meth:`on_message` and optionally
:meth:`read_device_parameters`, :meth:`on_connected`, :meth:`poll`, :meth:`extra_diagnostics`.
"""
import time

from builtin_interfaces.msg import Time
from buoy_runtime import diagnostics as ros_diagnostics
from buoy_runtime import node as runtime
from buoy_runtime import parameters
from buoy_runtime.entities import LeanEntities
from buoy_runtime.parameters import ParameterError
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, LifecyclePublisher, LifecycleState
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.subscription import Subscription
from rclpy.timer import Timer

from . import diagnostics
from .link import DeviceLink
from .transport import SerialTransport, TransportError

READ_TIMEOUT = 0.01                  # s, longest a read blocks the I/O thread
SETUP_RESENDS = 2                    # an unanswered set-up request is sent again this often
BASE_LIVE_PARAMETERS = ('frame_id', 'timeout', 'warn_hold', 'hardware_id')


class SerialDriverNode(LeanEntities, LifecycleNode):
    """Base of the five drivers (see the module docstring)."""

    node_name = 'serial_driver'    # default node name
    device = 'device'              # short name: hardware_id default and diagnostics name
    polled = True                  # request/response device: poll() runs at rate_hz
    default_frame = 'device_link'  # frame_id default
    default_port = '/dev/ttyUSB0'
    default_baudrate = 115200
    default_rate_hz = 10.0         # polls per second, or the streaming rate set on the device
    max_rate_hz = 200.0
    default_timeout = 1.0          # s of silence before STALE
    reply_timeout = 0.1            # s a request may wait for its reply
    frame_delimiter = None         # b'\n' for line protocols: each line is stamped on its own
    device_parameters = ()         # the device's own parameters.Spec
    live_parameters = ()           # device parameters that may change while configured

    def __init__(self, node_name: str = None, **kwargs):
        super().__init__(node_name or self.node_name, **kwargs)
        parameters.declare(self, self.base_parameters() + tuple(self.device_parameters))
        self.transport = None
        self.parser = None
        self.status = None
        self.link = None
        self._diagnostics = None
        self._interfaces = []
        self._active = False
        self._configure_error_is_permanent = False
        self._autostart_timer = None
        self._waiting_since = None
        self.add_on_set_parameters_callback(self._check_parameter_changes)
        self.add_post_set_parameters_callback(self._apply_parameter_changes)
        if self.get_parameter('autostart').value:
            self._autostart_timer = self.create_timer(
                self.get_parameter('reconnect_period').value, self._autostart)
            self._autostart()

    @classmethod
    def base_parameters(cls) -> tuple:
        """Return the parameters every driver has (defaults from the class attributes)."""
        return (
            parameters.text('port', cls.default_port, 'Serial device path or pyserial URL '
                            '(e.g. /dev/ttyUSB0, a pty symlink, loop://)'),
            parameters.integer('baudrate', cls.default_baudrate, 'Serial line speed, baud',
                               1200, 4000000),
            parameters.floating('rate_hz', cls.default_rate_hz,
                                'Device poll / output rate, Hz (> 0)', 0.0, cls.max_rate_hz),
            parameters.floating('timeout', cls.default_timeout,
                                'Silence after which the device is reported STALE, s', 0.05, 60.0),
            parameters.floating('reconnect_period', 0.2,
                                'Pause between attempts to reopen a lost port, s', 0.01, 5.0),
            parameters.floating('startup_grace', 10.0, 'How long a port missing at start-up is '
                                'normal (INFO) before it is an ERROR, s', 0.0, 600.0),
            parameters.floating('warn_hold', 5.0, 'How long an error or refused command keeps '
                                'the status at WARN, s', 0.0, 600.0),
            parameters.text('hardware_id', cls.device,
                            'Hardware id in /diagnostics (e.g. the serial number)'),
            parameters.text('frame_id', cls.default_frame,
                            'frame_id stamped on the published messages'),
            parameters.flag('autostart', True, 'Configure and activate at start-up '
                            '(false: wait for a lifecycle manager)', read_only=True),
        )

    # --- hooks for the subclasses ------------------------------------------------------
    def read_device_parameters(self) -> None:
        """Read and check the device's parameters (no other state); raise ParameterError."""

    def make_parser(self):
        """Return the device's stream parser (a buoy_drivers.protocols parser, host role)."""
        raise NotImplementedError

    def create_interfaces(self) -> list:
        """Create publishers / subscriptions; return them (destroyed on cleanup)."""
        raise NotImplementedError

    def on_connected(self) -> None:
        """Send the device's set-up requests: the port was (re)opened (I/O thread)."""

    def poll(self) -> None:
        """Send this cycle's requests (I/O thread, at rate_hz, polled devices only)."""

    def on_message(self, message, request, stamp: Time) -> None:
        """Handle a decoded message; ``request`` is the link.Request it answers or None."""
        raise NotImplementedError

    def extra_diagnostics(self) -> list:
        """(key, value) pairs the device adds to its /diagnostics status."""
        return []

    # --- helpers for the subclasses ----------------------------------------------------
    @property
    def is_active(self) -> bool:
        """Whether the node is active (commands are accepted)."""
        return self._active

    def request(self, data: bytes, kind: str = None, answered_by=None, resends: int = 0) -> None:
        """Write to the device (I/O thread only); see :meth:`DeviceLink.request`."""
        self.link.request(data, kind, answered_by, resends)

    def submit(self, work) -> None:
        """Run ``work()`` in the I/O thread (from a ROS callback); dropped while disconnected."""
        self.link.submit(work)

    def refuse(self, what: str, reason: str) -> None:
        """Refuse a command ``what`` (e.g. 'wing command'): log it and WARN on /diagnostics."""
        self.get_logger().warning(f'{what} refused: {reason}')
        now = time.monotonic()
        self.status.error(diagnostics.ERROR_REFUSED, now)
        self.status.warn(f'command refused: {reason}', now)

    def accepts_commands(self, what: str) -> bool:
        """Whether a command ``what`` can be executed now (logged, throttled, if not)."""
        if not self._active:
            self.get_logger().warning(f'{what} ignored: the driver is not active',
                                      throttle_duration_sec=5.0)
        return self._active

    def on_stop_requested(self) -> None:
        """Expect the device to vanish: the process is stopping (called by the signal handler)."""
        link = self.link
        if link is not None:
            link.stopping()

    # --- parameters --------------------------------------------------------------------
    def _read_parameters(self) -> None:
        value = self.get_parameter
        parameters.require(value('port').value.strip(), 'port',
                           'is empty: give a device path or pyserial URL')
        parameters.require(value('rate_hz').value > 0, 'rate_hz',
                           f'must be > 0: the {self.device} is polled or streams at this rate')
        self.frame_id = value('frame_id').value
        self.read_device_parameters()

    def _check_parameter_changes(self, changes) -> SetParametersResult:
        if self.link is None:       # unconfigured: read at the next configure
            return SetParametersResult(successful=True)
        fixed = sorted(p.name for p in changes
                       if p.name not in BASE_LIVE_PARAMETERS + tuple(self.live_parameters))
        if fixed:
            return SetParametersResult(successful=False, reason=(
                f"{', '.join(fixed)} cannot change while the driver is configured: it is read "
                'at configure (deactivate and clean up the driver, set it, configure again)'))
        return SetParametersResult(successful=True)

    def _apply_parameter_changes(self, changes) -> None:
        if self.link is None:
            return
        self._read_parameters()
        value = self.get_parameter
        self.status.stale_after = value('timeout').value
        self.status.warn_hold = value('warn_hold').value
        self.status.hardware_id = value('hardware_id').value
        self.get_logger().info('parameters changed: ' + ', '.join(
            f'{p.name}={p.value}' for p in changes))

    # --- lifecycle ---------------------------------------------------------------------
    def _autostart(self) -> None:
        """Configure (retrying while the device is missing) and activate; once only."""
        if self._autostart_timer is None:     # a call the executor still had queued
            return
        if self.link is None and self.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            if self._configure_error_is_permanent:
                self._end_autostart()
            return
        self._end_autostart()
        self.trigger_activate()

    def _end_autostart(self) -> None:
        self.destroy_timer(self._autostart_timer)
        self._autostart_timer = None

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Read and check the parameters, open the port, build the link."""
        self._configure_error_is_permanent = True
        value = self.get_parameter
        try:
            self._read_parameters()
            status = diagnostics.DeviceStatus(self.device, value('hardware_id').value,
                                              value('timeout').value,
                                              warn_hold=value('warn_hold').value)
            transport = SerialTransport(value('port').value, value('baudrate').value,
                                        timeout=READ_TIMEOUT)
        except (ParameterError, ValueError) as error:
            self.get_logger().error(f'configure failed: {error}')
            return TransitionCallbackReturn.FAILURE
        try:
            transport.open()
        except TransportError as error:
            self._configure_error_is_permanent = False
            self._report_missing_port(error)
            return TransitionCallbackReturn.FAILURE
        if self._waiting_since is not None:
            self.get_logger().info(f"'{transport.port}' appeared")
            self._waiting_since = None
        status.connected(time.monotonic())
        self.status, self.transport, self.parser = status, transport, self.make_parser()
        rate = value('rate_hz').value
        self.link = DeviceLink(
            transport, self.parser, status, self.get_logger(),
            on_message=self._on_link_message, on_connected=self.on_connected, poll=self.poll,
            poll_period=1.0 / rate if self.polled else None, reply_timeout=self.reply_timeout,
            reconnect_period=value('reconnect_period').value, resync_on_timeout=self.polled,
            half_duplex=self.polled,      # the polled devices sit on half-duplex buses
            frame_delimiter=self.frame_delimiter, poll_clock=self._poll_clock,
            stamp_clock=lambda: self.get_clock().now().nanoseconds)
        self._interfaces = self.create_interfaces()
        self._diagnostics = ros_diagnostics.DiagnosticsPublisher(self, self.diagnostics_report)
        self.get_logger().info(f"configured: {self.device} on '{transport.port}'")
        return TransitionCallbackReturn.SUCCESS

    def _report_missing_port(self, error: TransportError) -> None:
        """Log a port that cannot be opened: INFO within the autostart grace, else ERROR."""
        now = time.monotonic()
        if self._autostart_timer is not None:
            if self._waiting_since is None:
                self._waiting_since = now
                self.get_logger().info(f'waiting for the device: {error}; retrying every '
                                       f"{self.get_parameter('reconnect_period').value:g} s")
                return
            if now - self._waiting_since <= self.get_parameter('startup_grace').value:
                self.get_logger().debug(f'still waiting: {error}')
                return
        self.get_logger().error(f'configure failed: {error}', throttle_duration_sec=10.0)

    def _poll_clock(self) -> float:
        """Return the poll clock, s: the node clock under use_sim_time, else monotonic."""
        if self.get_parameter('use_sim_time').value:
            return self.get_clock().now().nanoseconds * 1e-9
        return time.monotonic()

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Enable the publishers and start the I/O thread."""
        result = super().on_activate(state)
        if result != TransitionCallbackReturn.SUCCESS:
            return result
        self._active = True
        self.link.start(name=f'{self.device}-io')
        self.get_logger().info('active: publishing')
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the I/O thread and disable the publishers (the port stays open)."""
        self._stop_link()
        self.get_logger().info('inactive: stopped publishing')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Close the port and remove the ROS interfaces."""
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """As cleanup."""
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """As cleanup."""
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def destroy_node(self):
        """Stop the I/O thread and close the port before the node goes."""
        self._release()
        return super().destroy_node()

    def _stop_link(self) -> None:
        self._active = False
        if self.link is not None:
            self.link.stop()

    def _release(self) -> None:
        self._stop_link()
        self.link = None
        if self.transport is not None:
            self.transport.close()
            self.transport = None
        for entity in self._interfaces:
            self._destroy_entity(entity)
        self._interfaces = []
        if self._diagnostics is not None:
            self._diagnostics.destroy()
            self._diagnostics = None

    def _destroy_entity(self, entity) -> None:
        if isinstance(entity, LifecyclePublisher):
            self.destroy_lifecycle_publisher(entity)
        elif isinstance(entity, Subscription):
            self.destroy_subscription(entity)
        elif isinstance(entity, Timer):
            self.destroy_timer(entity)
        else:
            self.destroy_publisher(entity)

    def _on_link_message(self, message, request, stamp_ns: int) -> None:
        self.on_message(message, request, Time(sec=stamp_ns // 1_000_000_000,
                                               nanosec=stamp_ns % 1_000_000_000))

    # --- /diagnostics ------------------------------------------------------------------
    def diagnostics_report(self) -> list:
        """Return the device's DiagnosticStatus, named after the node."""
        extra = list(self.extra_diagnostics())
        if self.parser is not None:
            extra.append(('last_frame_error', self.parser.stats.last_error or 'none'))
        if self.transport is not None:
            counters = self.transport.counters
            extra += [('port', self.transport.port), ('bytes_read', counters.bytes_read),
                      ('bytes_written', counters.bytes_written)]
        if self.link is not None:
            counters = self.link.counters
            extra += [('requests', counters.requests), ('replies', counters.replies),
                      ('requests_unanswered', counters.no_reply)]
        report = self.status.report(time.monotonic(), extra)
        return [ros_diagnostics.status(f'{self.get_name()}: {report.name}', report.level,
                                       report.message, report.hardware_id, report.values)]


def main(node_class, args=None) -> None:
    """Run a driver executable (a bad parameter exits with status 2)."""
    runtime.main(node_class, node_class.__name__, args)
