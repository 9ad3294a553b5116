"""The safety supervisor: each cause latches an abort, the latch holds, reset needs it clear."""
import dataclasses
import math

from buoy_control.phases import Phase
from buoy_control.safety import (ACTUATOR_FAULT, FROZEN, Heartbeat, HEARTBEAT_LOST,
                                 HULL_PRESSURE, LEAK, MISSION_OVERTIME, OVER_DEPTH,
                                 PHASE_OVERTIME, SafetyLimits, SafetySupervisor, STALE, STALLED,
                                 STUCK)
from buoy_control.sensors import FirstReadings, Sensors
import pytest

LIMITS = SafetyLimits(
    max_depth=9.0, mission_timeout=1000.0,
    stale_after={'depth': 1.0, 'imu': 1.0, 'hull': 5.0, 'wing': 1.0, 'ballast': 2.0},
    hull_pressure=(80000.0, 110000.0), stuck_window=60.0, stuck_min_motion=0.05,
    stall_window=20.0, stall_min_speed=0.005, stall_min_buoyancy=0.03, heartbeat_timeout=3.0,
    water_depth=10.0, bottom_margin=0.3, surface_depth=0.5, water_density=1025.0,
    lightest_volume=-500e-6, argo_wing_angle=math.pi / 2)


class World:
    """A healthy buoy sinking at 0.1 m/s from 1 m, heard every 0.1 s, with a heartbeat."""

    def __init__(self):
        self.sensors = Sensors()
        self.supervisor = SafetySupervisor(LIMITS)
        self.supervisor.set_limits(LIMITS)     # the mission's plan
        self.depth_of_time = lambda t: 1.0 + 0.1 * t
        self.volume = 100e-6
        self.phase = Phase.DESCENT
        self.phase_elapsed = None
        self.heartbeat = True
        self.silent = set()
        self.imu_frozen = False
        self.hull_pressure = 100000.0

    def run(self, start, end, period=0.1):
        """Step from start to end s; returns the triggers that appeared."""
        triggers = []
        for index in range(int(round((end - start) / period)) + 1):
            now = start + index * period
            s = self.sensors
            if 'depth' not in self.silent:
                s.on_depth(now, self.depth_of_time(now))
            if 'imu' not in self.silent:
                rate = 0.0 if self.imu_frozen else 1e-3 * math.sin(now)   # noise: never twice
                s.on_imu(now, (0.0, 0.0, 0.0, 1.0, 0.0, rate, 0.0))
            if 'hull' not in self.silent:
                s.on_hull(now, self.hull_pressure, s.leak)
            if 'wing' not in self.silent:
                s.on_wing(now, math.pi / 2, math.pi / 2, s.wing_error, s.wing_torque)
            if 'ballast' not in self.silent:
                s.on_ballast(now, self.volume, self.volume, s.ballast_fault, False)
            if self.heartbeat:
                elapsed = self.phase_elapsed if self.phase_elapsed is not None else now
                self.supervisor.on_heartbeat(Heartbeat(now, self.phase, elapsed, 300.0, now))
            triggers += self.supervisor.step(now, s)[1]
        return triggers


def over_depth(world):
    world.depth_of_time = lambda t: 9.5


def leak(world):
    world.sensors.leak = True


def hull_pressure(world):
    world.hull_pressure = 70000.0


def stale_depth(world):
    world.silent.add('depth')


def stale_imu(world):
    world.silent.add('imu')


def frozen_imu(world):
    world.imu_frozen = True


def servo_error(world):
    world.sensors.wing_error = 32


def pump_stall(world):
    world.sensors.ballast_fault = 1


def heartbeat_lost(world):
    world.heartbeat = False


def phase_overtime(world):
    world.phase_elapsed = 400.0


def stuck(world):
    world.depth_of_time = lambda t: 3.0
    world.volume = 10e-6


def stalled(world):
    world.depth_of_time = lambda t: 3.0


CAUSES = [(over_depth, OVER_DEPTH, 'depth 9.50 m below max_depth 9 m'),
          (leak, LEAK, 'leak detected'), (hull_pressure, HULL_PRESSURE, 'hull pressure 70000 Pa'),
          (stale_depth, STALE, 'stale: depth'), (stale_imu, STALE, 'stale: imu'),
          (frozen_imu, FROZEN, 'imu frozen: one reading repeated for'),
          (servo_error, ACTUATOR_FAULT, 'wing servo hardware error 32'),
          (pump_stall, ACTUATOR_FAULT, 'ballast pump fault 1'),
          (heartbeat_lost, HEARTBEAT_LOST, 'no mission heartbeat'),
          (phase_overtime, PHASE_OVERTIME, 'phase descent at 400 s > timeout 300 s'),
          (stuck, STUCK, 'depth within 0.000 m for 60 s in descent'),
          (stalled, STALLED, 'with +100 mL of ballast')]


@pytest.mark.parametrize('inject, cause, reason', CAUSES, ids=[c[0].__name__ for c in CAUSES])
def test_each_cause_latches_an_abort_that_stays_latched(inject, cause, reason):
    world = World()
    assert world.run(0.0, 5.0) == []
    assert world.supervisor.armed and world.supervisor.latched is None
    inject(world)
    world.run(5.1, 80.0)
    latched = world.supervisor.latched
    assert latched is not None and latched.cause == cause and reason in latched.reason
    healed = World()
    world.depth_of_time, world.silent, world.heartbeat = healed.depth_of_time, set(), True
    world.imu_frozen = False
    world.sensors.leak, world.sensors.wing_error, world.sensors.ballast_fault = False, 0, 0
    world.hull_pressure, world.phase_elapsed, world.volume = 100000.0, None, 100e-6
    world.run(80.1, 200.0)
    assert world.supervisor.latched == latched


def test_an_age_cause_needs_a_second_check_that_agrees():
    world = World()
    world.run(0.0, 5.0)
    supervisor = world.supervisor
    # A check after a 3.5 s stall, before the readings queued meanwhile are taken: every
    # sensor and the heartbeat look old to this one check only.
    assert {t.cause for t in supervisor.causes(8.5, world.sensors)} == {STALE, HEARTBEAT_LOST}
    assert supervisor.step(8.5, world.sensors) == (None, [])
    world.run(8.5, 10.0)
    assert supervisor.latched is None
    assert supervisor.step(11.2, world.sensors) == (None, [])
    latched, new = supervisor.step(11.3, world.sensors)
    assert latched.cause == STALE and [t.cause for t in new] == [STALE]


def test_mission_overtime_is_counted_by_the_supervisor_itself():
    world = World()
    world.depth_of_time = lambda t: 1.0 + 0.005 * t
    world.phase_elapsed = 10.0
    world.run(0.0, 1000.0, period=1.0)
    assert world.supervisor.latched is None
    world.run(1001.0, 1010.0, period=1.0)
    assert world.supervisor.latched.cause == MISSION_OVERTIME


def test_disarmed_supervisor_reports_but_never_latches():
    world = World()
    world.phase = Phase.IDLE
    world.sensors.leak = True
    world.run(0.0, 10.0)
    assert not world.supervisor.armed and world.supervisor.latched is None
    assert [t.cause for t in world.supervisor.causes(10.0, world.sensors)] == [LEAK]


def test_self_test_does_not_arm_the_supervisor():
    world = World()
    world.phase = Phase.SELF_TEST
    world.silent.add('depth')
    world.run(0.0, 5.0)
    assert not world.supervisor.armed and world.supervisor.latched is None


def test_reset_waits_until_the_cause_clears_then_disarms():
    world = World()
    world.run(0.0, 2.0)
    world.sensors.leak = True
    world.run(2.1, 3.0)
    assert world.supervisor.latched.cause == LEAK
    assert 'leak' in world.supervisor.reset(3.0, world.sensors)
    assert world.supervisor.latched is not None
    world.sensors.leak = False
    world.phase = Phase.ABORT
    world.run(3.1, 4.0)
    assert world.supervisor.reset(4.0, world.sensors) == ''
    assert world.supervisor.latched is None and not world.supervisor.armed
    world.run(4.1, 10.0)
    assert world.supervisor.latched is None


def test_an_operator_trigger_latches_and_the_first_cause_is_kept():
    world = World()
    world.run(0.0, 2.0)
    latched = world.supervisor.trigger('commanded', 'operator abort', 2.0)
    assert latched.cause == 'commanded'
    world.sensors.leak = True
    triggers = world.run(2.1, 3.0)
    assert [t.cause for t in triggers] == [LEAK]
    assert world.supervisor.latched == latched
    assert world.supervisor.trigger('commanded', 'twice', 3.0) is None


def test_emergency_command_is_full_lift_wings_to_argo():
    command = SafetySupervisor(LIMITS).emergency_command()
    assert command.ballast_volume == -500e-6 and command.wing_angle == pytest.approx(math.pi / 2)


def test_emergency_command_takes_the_tanks_lightest_limit_and_the_servos_range():
    supervisor = SafetySupervisor(dataclasses.replace(LIMITS, lightest_volume=-800e-6))
    sensors = Sensors()
    command = supervisor.emergency_command(sensors)             # nothing reported yet
    assert command.ballast_volume == -800e-6 and command.wing_angle == pytest.approx(math.pi / 2)
    sensors.on_ballast(1.0, 0.0, 0.0, 0, False, (-400e-6, 450e-6))   # smaller than the file's
    sensors.on_wing(1.0, 0.0, 0.0, 0, True, (-1.2, 1.4))             # a servo short of pi/2
    command = supervisor.emergency_command(sensors)
    assert command.ballast_volume == -400e-6 and command.wing_angle == 1.4
    sensors.on_ballast(2.0, 0.0, 0.0, 0, False, (0.0, 0.0))          # a state with no range
    assert supervisor.emergency_command(sensors).ballast_volume == -400e-6


def test_an_emergency_at_the_tanks_reported_limit_is_followed():
    world = World()
    world.supervisor.set_limits(dataclasses.replace(LIMITS, lightest_volume=-800e-6))
    world.run(0.0, 2.0)
    world.supervisor.trigger('commanded', 'operator abort', 2.0)
    world.sensors.on_ballast(2.0, 100e-6, 100e-6, 0, False, (-400e-6, 450e-6))
    assert world.supervisor.emergency_unmet(2.0, world.sensors) == []
    # From +100 mL to the tank's -400 mL at 10 mL/s: 50 s, then EMERGENCY_MARGIN.
    unmet = world.supervisor.emergency_unmet(57.5, world.sensors)
    assert len(unmet) == 1 and 'not at the emergency -400 mL' in unmet[0]
    world.sensors.on_ballast(58.0, -400e-6, -400e-6, 0, False, (-400e-6, 450e-6))
    assert world.supervisor.emergency_unmet(58.0, world.sensors) == []


def test_resting_on_the_bottom_or_floating_is_not_a_stall():
    for depth in (9.8, 0.3):
        world = World()
        world.supervisor.set_limits(dataclasses.replace(LIMITS, max_depth=9.9))
        world.depth_of_time = lambda t, depth=depth: depth
        world.phase = Phase.PARK                       # not a moving phase: not stuck either
        world.run(0.0, 100.0)
        assert world.supervisor.latched is None


def test_a_frozen_imu_blocks_the_reset_until_it_changes_and_an_unknown_reading_never_freezes():
    world = World()
    world.run(0.0, 2.0)
    world.imu_frozen = True
    world.run(2.1, 4.0)
    assert world.supervisor.latched.cause == FROZEN
    world.phase = Phase.ABORT
    assert 'imu frozen' in world.supervisor.reset(4.0, world.sensors)
    world.imu_frozen = False
    world.run(4.1, 5.0)
    assert world.sensors.imu_frozen_for() == 0.0
    assert world.supervisor.reset(5.0, world.sensors) == ''
    sensors = Sensors()
    for index in range(100):
        sensors.on_imu(index * 0.1)
    assert sensors.imu_frozen_for() == 0.0


def beat(now, phase, mission_elapsed, name=''):
    """Return a heartbeat at ``now`` of a mission ``mission_elapsed`` s old."""
    return Heartbeat(now, phase, 1.0, 0.0, mission_elapsed, name)


def test_two_missions_in_a_row_each_fly_under_their_own_limits_and_idle_time_latches_nothing():
    world = World()
    first = dataclasses.replace(LIMITS, mission_timeout=100.0, mission_name='first')
    second = dataclasses.replace(LIMITS, mission_timeout=500.0, max_depth=5.0,
                                 mission_name='second')
    world.phase_elapsed = 10.0
    supervisor = world.supervisor
    supervisor.set_limits(first)
    world.depth_of_time = lambda t: 1.0 + 0.01 * t
    world.run(0.0, 50.0, period=1.0)
    assert supervisor.armed and supervisor.limits == first
    world.phase = Phase.COMPLETE
    world.run(51.0, 60.0, period=1.0)
    assert not supervisor.armed
    world.phase = Phase.IDLE
    world.depth_of_time = lambda t: 0.2                # floating at the surface
    assert world.run(61.0, 300.0, period=1.0) == []    # well past the first mission_timeout
    assert supervisor.latched is None and not supervisor.armed
    supervisor.set_limits(second)
    world.phase = Phase.DESCENT
    world.depth_of_time = lambda t: 0.2 + 0.01 * (t - 300.0)
    world.heartbeat = False
    for now in (301.0, 302.0):
        supervisor.on_heartbeat(beat(now, Phase.DESCENT, now - 300.0, 'second'))
    assert supervisor.armed and supervisor.limits == second
    assert supervisor.armed_at == 300.0                # the second mission's start
    world.heartbeat = True
    world.run(302.0, 600.0, period=1.0)
    assert supervisor.latched is None                  # 5 m of max_depth not reached yet
    world.depth_of_time = lambda t: 5.5
    world.run(601.0, 602.0, period=1.0)
    assert supervisor.latched.cause == OVER_DEPTH and 'max_depth 5 m' in supervisor.latched.reason


def test_a_plan_that_comes_while_armed_is_for_the_next_mission():
    world = World()
    world.run(0.0, 2.0)
    world.supervisor.set_limits(dataclasses.replace(LIMITS, max_depth=2.0))
    world.run(2.1, 3.0)
    assert world.supervisor.limits == LIMITS and world.supervisor.latched is None


def test_a_heartbeat_before_the_plan_does_not_arm_and_the_plan_arms_at_the_missions_start():
    supervisor = SafetySupervisor(LIMITS)             # parameter defaults, no plan yet
    supervisor.on_heartbeat(beat(1000.0, Phase.GLIDE_DIVE, 400.0, 'demo'))
    assert not supervisor.armed
    supervisor.set_limits(dataclasses.replace(LIMITS, mission_name='other'))
    supervisor.on_heartbeat(beat(1000.5, Phase.GLIDE_DIVE, 400.5, 'demo'))
    assert not supervisor.armed                        # not this mission's plan
    plan = dataclasses.replace(LIMITS, mission_timeout=500.0, mission_name='demo')
    supervisor.set_limits(plan)
    supervisor.on_heartbeat(beat(1001.0, Phase.GLIDE_DIVE, 401.0, 'demo'))
    assert supervisor.armed and supervisor.limits == plan and supervisor.armed_at == 600.0
    sensors = Sensors()
    sensors.on_depth(1105.0, 3.0)
    supervisor.on_heartbeat(beat(1105.0, Phase.GLIDE_DIVE, 505.0, 'demo'))
    assert MISSION_OVERTIME not in {t.cause for t in supervisor.causes(1105.0, sensors)}
    assert MISSION_OVERTIME in {t.cause for t in supervisor.causes(1105.1, sensors)}


def test_a_gap_in_the_depth_history_restarts_the_stuck_window():
    # A respawned node on simulation time hears a first heartbeat and reading at time 0,
    # before its clock runs; the buoy, still while its commands were not forwarded, then
    # moves again: the window starts after the gap, and no stuck is blamed on the buoy.
    world = World()
    world.phase_elapsed = 100.0
    world.depth_of_time = lambda t: 3.0
    world.run(0.0, 0.0)
    world.run(300.0, 310.0)
    world.depth_of_time = lambda t: 3.0 + 0.1 * (t - 310.0)
    world.run(310.1, 330.0)
    assert world.supervisor.latched is None
    world.depth_of_time = lambda t: 5.0                # a real stuck is still seen
    world.volume = 10e-6
    world.run(330.1, 391.0)
    assert world.supervisor.latched.cause == STUCK


def test_a_mission_node_back_idle_mid_mission_is_a_lost_heartbeat_until_it_reports_abort():
    world = World()
    world.run(0.0, 5.0)
    world.phase = Phase.IDLE
    world.run(5.1, 6.0)
    latched = world.supervisor.latched
    assert latched.cause == HEARTBEAT_LOST and 'mission node restarted' in latched.reason
    world.phase = Phase.ABORT                  # the respawned node has taken the latch
    world.run(6.1, 7.0)
    assert world.supervisor.reset(7.0, world.sensors) == ''


def test_reset_is_refused_while_the_heartbeat_is_lost_or_the_mission_still_flies():
    world = World()
    world.run(0.0, 2.0)
    world.supervisor.trigger('commanded', 'operator abort', 2.0)
    refusal = world.supervisor.reset(2.0, world.sensors)
    assert 'still in descent' in refusal and world.supervisor.latched is not None
    world.heartbeat = False
    world.phase = Phase.ABORT
    world.run(2.1, 8.0)
    refusal = world.supervisor.reset(8.0, world.sensors)
    assert 'no mission heartbeat' in refusal and world.supervisor.latched is not None
    world.heartbeat = True
    world.run(8.1, 9.0)
    assert world.supervisor.reset(9.0, world.sensors) == ''


def test_an_emergency_the_actuators_do_not_follow_is_reported_after_their_travel_time():
    world = World()
    world.run(0.0, 2.0)
    supervisor = world.supervisor
    supervisor.trigger('commanded', 'operator abort', 2.0)
    assert supervisor.emergency_unmet(2.0, world.sensors) == []
    # From +100 mL to -500 mL at 10 mL/s: 60 s, then EMERGENCY_MARGIN.
    assert supervisor.emergency_unmet(66.5, world.sensors) == []
    unmet = supervisor.emergency_unmet(67.5, world.sensors)
    assert len(unmet) == 1 and 'not at the emergency -500 mL' in unmet[0]
    world.sensors.on_ballast(73.0, -400e-6, -500e-6, 0, True)   # the tank's own light limit
    assert supervisor.emergency_unmet(73.0, world.sensors) == []
    world.sensors.on_wing(73.0, 0.5, 0.5, 0, True)              # a wing that stays angled
    assert 'wing at 28.6 deg' in supervisor.emergency_unmet(73.0, world.sensors)[0]


def test_a_respawned_supervisor_gives_its_sensors_stale_after_before_it_blames_them():
    # Respawned mid-mission: the heartbeat and the plan arm it at once, but its sensor
    # subscriptions have not heard the drivers yet. Found flying ./buoy chaos (seed 19): a
    # supervisor killed at park came back and latched "stale: depth inf s > 3 s".
    world = World()
    world.depth_of_time = lambda t: 3.0
    world.silent = {'depth', 'hull', 'wing', 'ballast'}
    world.run(100.0, 100.8)                     # less than the depth's 1 s
    assert world.supervisor.armed and world.supervisor.latched is None
    world.silent = set()
    world.run(100.9, 110.0)
    assert world.supervisor.latched is None
    # A sensor that never comes is stale once its stale_after has passed since the start.
    respawned = World()
    respawned.depth_of_time = lambda t: 3.0
    respawned.silent = {'ballast'}
    respawned.run(200.0, 201.9)
    assert respawned.supervisor.latched is None
    respawned.run(202.0, 202.5)
    latched = respawned.supervisor.latched
    assert latched.cause == STALE and latched.reason.startswith('stale: ballast 2.'), latched
    assert latched.reason.endswith(' s > 2 s') and latched.time < 202.5


class WallClock:
    """A wall clock the test moves by hand (FirstReadings' discovery window)."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_a_respawned_supervisor_judges_a_sensor_from_when_its_publisher_matched():
    # Respawned at 4x on a loaded machine, the supervisor's subscriptions took longer than
    # the wing's 3 s of simulation time (0.75 s of wall time) to hear the wing driver, and it
    # latched "stale: wing 3.1 s > 3 s" on a healthy buoy (scenario safety_killed).
    world, wall = World(), WallClock()
    world.depth_of_time = lambda t: 3.0
    readings = FirstReadings(world.sensors, window=5.0, wall_now=wall)
    world.silent = {'wing'}                    # the wing driver not discovered yet
    for step in range(30):                     # 3 s of simulation time in 1.5 s of wall time
        now = 100.0 + 0.1 * step
        wall.now = 0.05 * step
        readings.update(now, {name: 0 if name == 'wing' else 1 for name in readings.waiting()})
        world.run(now, now)
    assert world.supervisor.armed and world.supervisor.latched is None
    # Discovered at 103 s: the wing is judged from then, like a sensor heard then.
    readings.update(103.0, {'wing': 1})
    assert readings.waiting() == []
    world.run(103.0, 103.9)
    assert world.supervisor.latched is None
    world.run(104.0, 104.5)
    latched = world.supervisor.latched
    assert latched.cause == STALE and latched.reason.startswith('stale: wing 1.'), latched


def test_a_sensor_whose_publisher_never_comes_is_stale_after_the_discovery_window():
    world, wall = World(), WallClock()
    world.depth_of_time = lambda t: 3.0
    readings = FirstReadings(world.sensors, window=2.0, wall_now=wall)
    world.silent = {'ballast'}
    for step in range(60):
        now = 100.0 + 0.1 * step
        wall.now = 0.1 * step                  # the window ends at 102 s
        readings.update(now, dict.fromkeys(readings.waiting(), 0))
        world.run(now, now)
        if now < 103.9:
            assert world.supervisor.latched is None, (now, world.supervisor.latched)
    latched = world.supervisor.latched
    assert latched.cause == STALE and latched.reason.startswith('stale: ballast 2.'), latched
    assert 104.0 <= latched.time < 104.3
    assert readings.waiting() == ['ballast']
