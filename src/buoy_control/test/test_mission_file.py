"""Mission files: the examples load and plan; every bad file fails with its expected messages."""
import glob
import math
import os

from buoy_control.mission import load_mission, load_mission_file, MissionError
from buoy_control.phases import Phase
from buoy_control.plan import format_plan, make_plan
import pytest

BAD = sorted(glob.glob(os.path.join(os.path.dirname(__file__), 'bad_missions', '*.yaml')))


def expected_messages(path):
    """Return the '# expect: ...' lines at the top of a bad mission file."""
    with open(path, encoding='utf-8') as stream:
        return [line.split('expect:', 1)[1].strip() for line in stream
                if line.startswith('# expect:')]


@pytest.mark.parametrize('path', BAD, ids=os.path.basename)
def test_bad_file_reports_every_problem_with_file_line_and_key(path, physics):
    expected = expected_messages(path)
    assert expected, f'{path} has no "# expect:" line'
    with pytest.raises(MissionError) as raised:
        load_mission_file(path, physics)
    text = str(raised.value).replace(os.path.dirname(path) + os.sep, '')
    for message in expected:
        assert message in text, f'{message!r} not in:\n{text}'
    assert len(raised.value.problems) >= len(expected)


def test_missing_file_is_a_problem_naming_it(tmp_path, physics):
    path = str(tmp_path / 'absent.yaml')
    with pytest.raises(MissionError, match=r'absent\.yaml:1: \(file\): cannot read'):
        load_mission_file(path, physics)


@pytest.mark.parametrize('name', ['tank_demo.yaml', 'argo_cycle.yaml', 'glide_leg.yaml',
                                  'hold_at_depth.yaml'])
def test_examples_load_and_plan_within_their_limits(name, physics, example):
    mission = load_mission_file(example(name), physics)
    plan = make_plan(mission, physics)
    assert not plan.problems
    assert plan.duration < mission.limits.mission_timeout
    shallow, deep = plan.depth_range
    assert 0.0 <= shallow < deep <= mission.limits.max_depth
    assert plan.steps[0].phase == Phase.SELF_TEST
    assert 'expected duration' in format_plan(mission, plan)


def test_demo_plan_switches_mode_around_three_yos(physics, example):
    mission = load_mission_file(example('tank_demo.yaml'), physics)
    phases = [step.phase for step in make_plan(mission, physics).steps]
    assert phases.count(Phase.MODE_SWITCH) == 3
    assert phases.count(Phase.GLIDE_DIVE) == phases.count(Phase.GLIDE_CLIMB) == 3
    assert phases.index(Phase.PARK) < phases.index(Phase.GLIDE_DIVE) < len(phases) - 1
    assert phases[-2:] == [Phase.ASCENT, Phase.SURFACE]


def test_file_units_become_si_units(physics, example):
    mission = load_mission_file(example('tank_demo.yaml'), physics)
    glide = mission.segments[1].values
    assert glide.wing_angle == pytest.approx(math.radians(30))
    assert mission.vehicle.pump_rate == pytest.approx(10e-6)
    assert mission.vehicle.ballast_range == pytest.approx((-500e-6, 500e-6))
    assert mission.limits.stale_after.hull == 10.0


def test_ascent_rate_sets_the_lift_from_the_model(physics, example):
    mission = load_mission_file(example('argo_cycle.yaml'), physics)
    lift = make_plan(mission, physics).ascent_buoyancy[0]
    speed = physics.vertical_speed(mission.vehicle.argo_wing_angle, -lift)
    assert speed == pytest.approx(0.1, rel=1e-3)


def test_inline_text_names_its_source(physics):
    with pytest.raises(MissionError, match=r'^inline:1: \(file\): empty file'):
        load_mission('', 'inline', physics)
