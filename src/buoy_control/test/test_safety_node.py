"""
The safety node alone over DDS, its mission and drivers played by the test.

It arms only on the mission's own plan, re-sends the forwarded commands while armed,
disarms when the mission completes, keeps its limits read-only and its rates live, refuses
a reset while the mission still flies, names an emergency that the pump does not follow,
and sends its emergency in the range the tank and the servo report.
"""
from buoy_control.ros_io import EVENTS_QOS, PLAN_QOS
from buoy_msgs.msg import (BallastCommand, BallastState, Depth, HullStatus, MissionEvent,
                           MissionState, SafetyStatus, WingCommand, WingState)
from buoy_msgs.srv import AbortMission
import pytest
from rcl_interfaces.srv import GetParameters
from sensor_msgs.msg import Imu
from std_msgs.msg import String
from std_srvs.srv import Trigger

pytestmark = pytest.mark.slow

NODE = 'from buoy_control.safety_node import main; main()'
PLAN = """
name: node-test
water_depth: 10.0
vehicle: {pump_rate: 1000}
limits: {max_depth: 9.0, mission_timeout: 3000, imu_frozen_after: 600,
         stale_after: {depth: 60, imu: 60, hull: 60, wing: 60, ballast: 60}}
segments:
  - hold: {depth: 2.0, duration: 1800}
"""


class Mission:
    """The test's mission node and drivers: a heartbeat and healthy readings every 0.2 s."""

    def __init__(self, node):
        self.node, self.phase, self.ticks = node, None, 0
        self.ballast_range = self.wing_range = (0.0, 0.0)    # not reported
        self.publishers = {topic: node.create_publisher(kind, topic, 10) for topic, kind in (
            ('mission/state', MissionState), ('depth', Depth), ('imu/data', Imu),
            ('hull/status', HullStatus), ('wing/state', WingState),
            ('ballast/state', BallastState), ('mission/wing_command', WingCommand),
            ('mission/ballast_command', BallastCommand))}
        node.create_timer(0.2, self.tick)

    def tick(self):
        """Publish the heartbeat (if a phase is set) and a reading of every sensor."""
        self.ticks += 1
        publish = lambda topic, message: self.publishers[topic].publish(message)  # noqa: E731
        if self.phase is not None:
            publish('mission/state', MissionState(phase=self.phase, mission_name='node-test',
                                                  mission_elapsed=10.0 + self.ticks * 0.2))
        publish('depth', Depth(depth=2.0))
        imu = Imu()
        imu.orientation.w = 1.0
        publish('imu/data', imu)
        publish('hull/status', HullStatus(internal_pressure=100000.0))
        low, high = self.wing_range
        publish('wing/state', WingState(angle=1.5708, target=1.5708, torque_enabled=True,
                                        min_angle=low, max_angle=high))
        low, high = self.ballast_range
        publish('ballast/state', BallastState(volume=100e-6, target_volume=100e-6,
                                              min_volume=low, max_volume=high))


def test_the_safety_node_arms_on_the_plan_refreshes_disarms_and_escalates(
        processes, python, ros_node, wait_until, call_service, set_parameter):
    safety = processes.start([python, '-c', NODE], name='safety')
    statuses, wings, ballasts, events = [], [], [], []
    ros_node.create_subscription(SafetyStatus, 'safety/status', statuses.append, 10)
    ros_node.create_subscription(WingCommand, 'wing/command', wings.append, 50)
    ros_node.create_subscription(BallastCommand, 'ballast/command', ballasts.append, 50)
    ros_node.create_subscription(MissionEvent, 'safety/events', events.append, 50)
    mission = Mission(ros_node)
    assert wait_until(lambda: statuses, timeout=30, spin=ros_node), processes.output(safety)

    mission.phase = MissionState.PHASE_HOLD           # a heartbeat before the plan
    seen = len(statuses)
    assert wait_until(lambda: len(statuses) > seen + 3, timeout=20, spin=ros_node)
    assert not any(s.armed for s in statuses), 'armed on parameter defaults'
    plan = ros_node.create_publisher(String, 'mission/plan', PLAN_QOS)
    plan.publish(String(data=PLAN))
    assert wait_until(lambda: statuses[-1].armed, timeout=20, spin=ros_node), statuses[-1]
    assert not statuses[-1].latched, statuses[-1]

    mission.publishers['mission/wing_command'].publish(WingCommand(angle=1.5, max_rate=0.5))
    mission.publishers['mission/ballast_command'].publish(BallastCommand(target_volume=20e-6))
    assert wait_until(lambda: len([w for w in wings if w.angle == 1.5]) >= 4
                      and len([b for b in ballasts if b.target_volume == 20e-6]) >= 4,
                      timeout=20, spin=ros_node), 'one forward, no refresh'

    getter = ros_node.create_client(GetParameters, 'safety/get_parameters')

    refused = set_parameter(ros_node, 'safety', 'max_depth', 2.0)
    assert not refused.successful and 'read-only' in refused.reason
    applied = set_parameter(ros_node, 'safety', 'command_period', 0.2)
    assert applied.successful, applied.reason
    values = call_service(ros_node, getter, GetParameters.Request(names=['command_period',
                                                                         'max_depth']))
    assert [v.double_value for v in values.values] == [0.2, 9.0]
    assert wait_until(lambda: len([w for w in wings if w.angle == 1.5]) >= 12,
                      timeout=20, spin=ros_node), 'the refresh goes on at the new period'

    mission.phase = MissionState.PHASE_COMPLETE
    assert wait_until(lambda: not statuses[-1].armed, timeout=20, spin=ros_node), statuses[-1]
    assert not statuses[-1].latched, statuses[-1]

    mission.phase = MissionState.PHASE_HOLD           # the next mission flies
    assert wait_until(lambda: statuses[-1].armed, timeout=20, spin=ros_node), statuses[-1]
    abort = ros_node.create_client(AbortMission, 'safety/abort')
    reply = call_service(ros_node, abort, AbortMission.Request(reason='node test'), timeout=20)
    assert reply is not None and reply.success, reply
    reset = ros_node.create_client(Trigger, 'safety/reset')
    reply = call_service(ros_node, reset, Trigger.Request(), timeout=20)
    assert reply is not None and not reply.success and 'still in hold' in reply.message, reply
    # The pump stays at +100 mL: 0.6 s of travel at 1000 mL/s, then the margin.
    assert wait_until(lambda: any(e.cause == 'emergency_not_followed' for e in events),
                      timeout=30, spin=ros_node), [(e.cause, e.message) for e in events]
    unmet = next(e for e in events if e.cause == 'emergency_not_followed')
    assert unmet.severity == MissionEvent.SEVERITY_ERROR and '+100 mL' in unmet.message
    assert wings[-1].angle == pytest.approx(1.5707963) and ballasts[-1].target_volume == -500e-6

    mission.phase = MissionState.PHASE_ABORT
    assert wait_until(lambda: (call_service(ros_node, reset, Trigger.Request()) or
                               Trigger.Response()).success, timeout=20, spin=ros_node)
    assert safety.poll() is None, processes.output(safety)


def test_the_emergency_goes_to_the_tanks_and_servos_reported_range(
        processes, python, ros_node, wait_until, call_service):
    safety = processes.start([python, '-c', NODE], name='safety')
    statuses, wings, ballasts = [], [], []
    ros_node.create_subscription(SafetyStatus, 'safety/status', statuses.append, 10)
    ros_node.create_subscription(WingCommand, 'wing/command', wings.append, 50)
    ros_node.create_subscription(BallastCommand, 'ballast/command', ballasts.append, 50)
    mission = Mission(ros_node)
    mission.ballast_range = (-400e-6, 450e-6)    # a tank smaller than the file says
    mission.wing_range = (-1.2, 1.4)             # a servo that stops short of Argo
    assert wait_until(lambda: statuses, timeout=30, spin=ros_node), processes.output(safety)
    mission.phase = MissionState.PHASE_HOLD
    seen = len(statuses)
    assert wait_until(lambda: len(statuses) > seen + 3, timeout=20, spin=ros_node)
    plan = ros_node.create_publisher(String, 'mission/plan', PLAN_QOS)
    plan.publish(String(data=PLAN.replace('vehicle: {', 'vehicle: {ballast_range: [-800, 500], ')))
    assert wait_until(lambda: statuses[-1].armed, timeout=20, spin=ros_node), statuses[-1]
    assert not statuses[-1].latched, statuses[-1]
    abort = ros_node.create_client(AbortMission, 'safety/abort')
    reply = call_service(ros_node, abort, AbortMission.Request(reason='node test'), timeout=20)
    assert reply is not None and reply.success, reply
    assert wait_until(lambda: wings and ballasts and ballasts[-1].target_volume < 0.0,
                      timeout=20, spin=ros_node)
    assert ballasts[-1].target_volume == pytest.approx(-400e-6), 'the tank, not the file'
    assert wings[-1].angle == pytest.approx(1.4), 'Argo clipped to the servo'
    mission.phase = MissionState.PHASE_ABORT
    reset = ros_node.create_client(Trigger, 'safety/reset')
    assert wait_until(lambda: (call_service(ros_node, reset, Trigger.Request()) or
                               Trigger.Response()).success, timeout=20, spin=ros_node)
    assert safety.poll() is None, processes.output(safety)


def test_an_event_published_before_a_subscriber_matched_still_reaches_it(
        processes, python, ros_node, wait_until, call_service):
    # A supervisor respawned mid-mission latched and published its abort before the
    # recorder had matched its new publisher: the event was not in the bag. The recorder
    # subscribes with the durability its publishers offer, as a late subscriber does here.
    safety = processes.start([python, '-c', NODE], name='safety')
    statuses = []
    ros_node.create_subscription(SafetyStatus, 'safety/status', statuses.append, 10)
    assert wait_until(lambda: statuses, timeout=30, spin=ros_node), processes.output(safety)
    reply = call_service(ros_node, ros_node.create_client(AbortMission, 'safety/abort'),
                         AbortMission.Request(reason='before the recorder'))
    assert reply.success, reply.message
    late = []
    ros_node.create_subscription(MissionEvent, 'safety/events', late.append, EVENTS_QOS)
    assert wait_until(lambda: any(e.cause == 'commanded' for e in late), timeout=20,
                      spin=ros_node), [(e.kind, e.cause, e.message) for e in late]
