"""Campaign files: every problem with file, line and key; a deterministic expansion."""
import os

from buoy_campaign.campaign_file import (CampaignError, load_campaign, load_campaign_file,
                                         NORMAL_TRUNCATION)
import pytest

CAMPAIGNS = os.path.join(os.path.dirname(__file__), 'campaigns')
SHIPPED = os.path.join(os.path.dirname(__file__), '..', 'campaigns')


def campaign(name):
    return os.path.join(CAMPAIGNS, name)


def test_a_bad_file_gets_every_problem_with_its_line_and_key():
    with pytest.raises(CampaignError) as caught:
        load_campaign_file(campaign('bad.yaml'))
    found = [(p.line, p.key) for p in caught.value.problems]
    assert found == [
        (2, 'runs'), (3, 'colour'), (4, 'missions[1]'),
        (6, 'vary.plant.environment.current'), (7, 'vary.plant.vehicle.no_such_key'),
        (8, 'vary.weather'), (9, 'vary.perturb.no_such_perturbation'),
        (10, 'vary.plant.vehicle.mass.uniform'), (11, 'vary.plant.wing.chord'),
        (12, 'vary.plant.vehicle.span.poisson'), (13, 'vary.fault.kind'),
        (14, 'vary.fault.phase'), (15, 'vary.mission.segments[0].hold.dead_band'),
        (16, 'vary.mission.segments[3].glide.yos'), (17, 'vary.plant.vehicle.pendulum_offset'),
        (18, 'vary.perturb.drag'), (19, 'measure[1]')]
    lines = caught.value.lines()
    assert lines[0] == f'{campaign("bad.yaml")}:2: runs: 0 is outside 1..1000000'
    assert "'hull.stall'" in lines[10] and "'sinking'" in lines[11]
    assert 'short_hold.yaml invalid' in lines[12] and '500 m is outside' in lines[12]
    assert '0.2: the model refuses it' in lines[14] and 'inside the hull' in lines[14]
    assert '-2.0: the model refuses it' in lines[15]


@pytest.mark.parametrize('text, line, key, words', [
    ('name: x\nmissions: [short_hold.yaml\n', 3, '', 'not valid YAML'),
    ('', 1, '', 'empty file'),
    ('name: x\n', 1, 'missions', 'non-empty list'),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  fault.delay: 3\n', 3, 'vary.fault.kind',
     'fault.kind names'),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  fault.kind: hull.leak\n', 3,
     'vary.fault.phase', 'when the fault strikes'),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  fault.phase: {uniform: [1, 2]}\n', 4,
     'vary.fault.phase.uniform', 'grid or choice'),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  plant.environment.current: {grid: [0, 0]}'
     '\n', 4, 'vary.plant.environment.current.grid', 'listed twice'),
    ('name: x\nmissions: [short_hold.yaml]\nplant_params: none.yaml\n', 3, 'plant_params',
     "no file 'none.yaml'"),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  plant.vehicle.mass: {grid: [14], also: '
     '[mission.name]}\n', 4, 'vary.plant.vehicle.mass.also[0]', 'another plant.* key'),
    ('name: x\nmissions: [short_hold.yaml]\nvary:\n  plant.vehicle.mass: {grid: [25], also: '
     '[plant.vehicle.span]}\n', 4, 'vary.plant.vehicle.mass', '25 m is outside 0.01..20 m'),
])
def test_each_kind_of_problem_names_its_line_and_key(text, line, key, words):
    with pytest.raises(CampaignError) as caught:
        load_campaign(text, campaign('inline.yaml'))
    (problem,) = caught.value.problems
    assert (problem.line, problem.key) == (line, key) and words in problem.message


def test_expansion_depends_only_on_the_file_and_the_index():
    first = load_campaign_file(campaign('tiny.yaml'))
    runs = first.expand()
    assert first.size == len(runs) == 6
    again = load_campaign_file(campaign('tiny.yaml')).expand()
    assert [(r.seed, r.factors, r.spec) for r in runs] == [
        (r.seed, r.factors, r.spec) for r in again]
    assert first.run(4) == runs[4]
    assert len({r.seed for r in runs}) == 6
    currents = [r.factors['plant.environment.current'] for r in runs]
    assert currents == [0.0, 0.0, 0.0, 0.05, 0.05, 0.05]
    depths = [r.factors['mission.segments[0].hold.depth'] for r in runs]
    assert len(set(depths)) == 6 and all(1.2 <= d <= 1.8 for d in depths)
    assert all(f'depth: {d}' in r.mission_text for r, d in zip(runs, depths))
    with pytest.raises(IndexError):
        first.run(6)


def test_a_factor_added_leaves_the_others_draws_alone():
    base = ('name: x\nseed: 5\nruns: 4\nmissions: [short_hold.yaml]\nvary:\n'
            '  plant.hydrodynamics.sphere_drag_factor: {uniform: [1.0, 1.6]}\n')
    more = base + '  plant.environment.current: {uniform: [0.0, 0.1]}\n'
    source = campaign('inline.yaml')
    draws = [[r.factors['plant.hydrodynamics.sphere_drag_factor']
              for r in load_campaign(text, source).expand()] for text in (base, more)]
    assert draws[0] == draws[1]
    other_seed = [r.factors['plant.hydrodynamics.sphere_drag_factor'] for r in load_campaign(
        base.replace('seed: 5', 'seed: 6'), source).expand()]
    assert other_seed != draws[0]


def test_normal_draws_stay_within_the_truncation():
    text = ('name: x\nruns: 400\nmissions: [short_hold.yaml]\nvary:\n'
            '  plant.environment.current: {normal: [0.0, 0.01]}\n')
    values = [r.factors['plant.environment.current']
              for r in load_campaign(text, campaign('inline.yaml')).expand()]
    assert max(abs(v) for v in values) <= NORMAL_TRUNCATION * 0.01
    assert 0.007 < (sum(v * v for v in values) / len(values)) ** 0.5 < 0.013


def test_a_fault_grid_multiplies_the_runs_and_builds_the_fault():
    text = ('name: x\nruns: 2\nmissions: [short_hold.yaml]\nvary:\n'
            '  fault.kind: {grid: [none, hull.leak, ballast.stall]}\n'
            '  fault.phase: {grid: [hold, ascent]}\n  fault.delay: 2.5\n')
    runs = load_campaign(text, campaign('inline.yaml')).expand()
    assert len(runs) == 12
    leak = runs[4].spec.faults[0]
    assert (leak.kind, leak.target, leak.at_phase, leak.delay) == ('leak', 'hull', 'hold', 2.5)
    assert runs[0].spec.faults == () and runs[10].spec.faults[0].at_phase == 'ascent'


def test_also_sets_more_keys_to_the_factor_value():
    text = ('name: x\nmissions: [short_hold.yaml]\nvary:\n'
            '  mission.segments[0].hold.depth: {grid: [1.0, 2.0], also: '
            '[mission.limits.surface_depth]}\n')
    runs = load_campaign(text, campaign('inline.yaml')).expand()
    assert [r.factors for r in runs] == [{'mission.segments[0].hold.depth': 1.0},
                                         {'mission.segments[0].hold.depth': 2.0}]
    assert 'surface_depth: 2.0' in runs[1].mission_text and 'depth: 2.0' in runs[1].mission_text
    text = text.replace('[1.0, 2.0]', '[1.0, 20.0]')
    with pytest.raises(CampaignError, match='20.0 makes short_hold.yaml invalid'):
        load_campaign(text, campaign('inline.yaml'))


@pytest.mark.parametrize('name', sorted(n for n in os.listdir(SHIPPED) if n.endswith('.yaml')))
def test_the_shipped_campaigns_are_valid(name):
    assert load_campaign_file(os.path.join(SHIPPED, name)).size > 0
