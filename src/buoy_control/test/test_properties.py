"""
Property tests of the machine and the supervisor under arbitrary readings.

Any readings, staleness, faults and requests leave the machine in a defined phase with a
finite command in range, and an abort (the machine's or the supervisor's) never un-latches
by itself.
"""
import math

from buoy_control.machine import MissionMachine
from buoy_control.phases import Phase
from buoy_control.safety import Heartbeat, SafetyLimits, SafetySupervisor
from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st

SEGMENTS = """  - argo_profile: {park_depth: 3.0, park_time: 20, profile_depth: 6.0}
  - glide: {yos: 1, top: 2.0, bottom: 6.0, wing_angle: 30, dive_buoyancy: 0.12,
             climb_buoyancy: 0.12}
  - hold: {depth: 4.0, duration: 10}
"""

reading = st.fixed_dictionaries({
    'dt': st.floats(0.01, 30.0),
    'depth': st.one_of(st.none(), st.floats(-1.0, 12.0)),
    'heard': st.sets(st.sampled_from(['imu', 'hull', 'wing', 'ballast'])),
    'wing': st.floats(-math.pi / 2, math.pi / 2),
    'volume': st.floats(-600e-6, 600e-6),
    'wing_error': st.sampled_from([0, 0, 0, 32]),
    'pump_fault': st.sampled_from([0, 0, 0, 1]),
    'leak': st.booleans(),
    'hull_pressure': st.sampled_from([100000.0, 100000.0, 50000.0]),
    'request': st.sampled_from([None, None, None, None, 'abort', 'reset', 'start']),
})


@settings(max_examples=100, deadline=None, suppress_health_check=[
    HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(readings=st.lists(reading, min_size=1, max_size=80))
def test_machine_and_supervisor_stay_defined_and_aborts_stay_latched(readings, make_mission):
    mission, plan = make_mission(SEGMENTS)
    machine = MissionMachine()
    supervisor = SafetySupervisor(SafetyLimits.from_mission(mission))
    supervisor.set_limits(supervisor.limits)    # the mission's plan
    machine.start(mission, plan)
    s, now = machine.sensors, 0.0
    for r in readings:
        now += r['dt']
        if r['depth'] is not None:
            s.on_depth(now, r['depth'])
        if 'imu' in r['heard']:
            s.on_imu(now)
        if 'hull' in r['heard']:
            s.on_hull(now, r['hull_pressure'], r['leak'])
        if 'wing' in r['heard']:
            s.on_wing(now, r['wing'], r['wing'], r['wing_error'], True)
        if 'ballast' in r['heard']:
            s.on_ballast(now, r['volume'], r['volume'], r['pump_fault'], False)
        was_aborted, was_latched = machine.phase == Phase.ABORT, supervisor.latched
        reset_asked = r['request'] == 'reset'
        if r['request'] == 'abort':
            machine.abort('property test')
        elif reset_asked:
            machine.safety_latched = supervisor.latched is not None
            machine.reset()
        elif r['request'] == 'start':
            machine.start(mission, plan)
        command, events = machine.step(now)
        status = machine.status(now)
        supervisor.on_heartbeat(Heartbeat(now, status.phase, status.phase_elapsed,
                                          status.phase_timeout, status.mission_elapsed))
        latched, _ = supervisor.step(now, s)
        if latched is not None:
            machine.abort(latched.reason, latched.cause)

        assert machine.phase in set(Phase)
        assert status.phase in set(Phase) and math.isfinite(status.phase_elapsed)
        if command is not None:
            assert math.isfinite(command.wing_angle) and math.isfinite(command.ballast_volume)
            low, high = mission.vehicle.ballast_range
            assert low <= command.ballast_volume <= high
        for event in events:
            assert event.from_phase in set(Phase) and event.to_phase in set(Phase)
        if was_aborted and not reset_asked:
            assert machine.phase == Phase.ABORT
        if was_latched is not None:
            assert supervisor.latched == was_latched
