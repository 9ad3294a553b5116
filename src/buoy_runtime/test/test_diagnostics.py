"""buoy_runtime.diagnostics: statuses built from values, published on /diagnostics over DDS."""
from buoy_runtime import diagnostics
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy


def test_status_carries_level_message_and_values_as_text():
    status = diagnostics.status('plant', diagnostics.WARN, 'behind real time', 'simulation',
                                (('steps', 12), ('factor', '0.80')))
    assert status.level == DiagnosticStatus.WARN
    assert (status.name, status.message, status.hardware_id) == \
        ('plant', 'behind real time', 'simulation')
    assert [(v.key, v.value) for v in status.values] == [('steps', '12'), ('factor', '0.80')]
    assert diagnostics.status('x', 2, '').level == DiagnosticStatus.ERROR


def test_publisher_sends_the_report_periodically_and_stops_when_destroyed(ros_node, wait_until):
    arrays = []
    ros_node.create_subscription(DiagnosticArray, '/diagnostics', arrays.append, 10)
    source = rclpy.create_node('diagnosed', context=ros_node.context)
    ros_node.executor.add_node(source)
    reports = []

    def report():
        reports.append(len(reports))
        return [diagnostics.status('source', diagnostics.OK, f'report {reports[-1]}')]

    publisher = diagnostics.DiagnosticsPublisher(source, report, period=0.05)
    try:
        assert wait_until(lambda: len(arrays) >= 3, timeout=10, spin=ros_node)
        numbers = [int(array.status[0].message.split()[1]) for array in arrays]
        assert numbers == sorted(set(numbers)), 'one fresh report per message, in order'
        assert arrays[-1].header.stamp.sec > 0
        publisher.destroy()

        def publishes_diagnostics():
            return any(name == '/diagnostics' for name, _ in
                       source.get_publisher_names_and_types_by_node('diagnosed', '/'))
        assert wait_until(lambda: not publishes_diagnostics(), timeout=10, spin=ros_node)
    finally:
        ros_node.executor.remove_node(source)
        source.destroy_node()
