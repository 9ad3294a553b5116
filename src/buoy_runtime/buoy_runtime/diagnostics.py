"""
/diagnostics of the buoy's nodes: one status builder and one periodic publisher.

A node builds each of its statuses with :func:`status` and hands a function returning them
to a :class:`DiagnosticsPublisher`, which publishes a diagnostic_msgs/DiagnosticArray on the
absolute topic ``/diagnostics`` (as the ROS diagnostics convention is) every ``period``.
"""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

TOPIC = '/diagnostics'
PERIOD = 1.0          # s, the conventional 1 Hz
OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
STALE = DiagnosticStatus.STALE


def status(name: str, level: int, message: str, hardware_id: str = '',
           values=()) -> DiagnosticStatus:
    """Build a DiagnosticStatus: ``level`` OK/WARN/ERROR/STALE (or 0..3), ``values`` pairs."""
    return DiagnosticStatus(
        level=level if isinstance(level, bytes) else bytes((level,)),
        name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=str(key), value=str(value)) for key, value in values])


class DiagnosticsPublisher:
    """
    Publishes ``report()`` (a list of DiagnosticStatus) on /diagnostics every ``period`` s.

    The period runs on ``clock`` (default: the node's clock, simulation time under
    use_sim_time); ``stamp()`` gives the header stamp (default: the node clock's now).
    """

    def __init__(self, node, report, period: float = PERIOD, clock=None, stamp=None):
        self._node = node
        self._report = report
        self._stamp = stamp or (lambda: node.get_clock().now().to_msg())
        self._publisher = node.create_publisher(DiagnosticArray, TOPIC, 10)
        self._timer = node.create_timer(period, self.publish, clock=clock)

    def publish(self) -> None:
        """Publish the current report now."""
        message = DiagnosticArray(status=list(self._report()))
        message.header.stamp = self._stamp()
        self._publisher.publish(message)

    def destroy(self) -> None:
        """Stop publishing and remove the publisher and its timer from the node."""
        self._node.destroy_timer(self._timer)
        self._node.destroy_publisher(self._publisher)
