"""
Identification where the truth is known: a perturbed plant flies a mission on the engine.

The trial (buoy_identify.validation.fly_trial) flies the mission on buoy_campaign's engine,
the sensors read at their drivers' rates with their noise, and writes a real bag; identify
reads it back.
"""
import dataclasses
import math

from buoy_identify import cli
from buoy_identify.fit import identify, PlantModel, simulate, UNKNOWNS
from buoy_identify.series import read_record, read_track, SeriesError
from buoy_identify.validation import demo_mission, fly_trial, write_trial_bag
from buoy_log.reader import BagReader
from buoy_log.summary import summarize
from buoy_model import Dynamics, kernel, load_parameters
import numpy as np
import pytest

TRIM, DRAG = 20e-6, 1.3 * 1.3      # the perturbed plant: 20 mL mis-trimmed, drag + 30 %
PERTURBED = {'vehicle.hull_volume': 14.7 / 1025.0 + TRIM,
             'hydrodynamics.sphere_drag_factor': DRAG}
# What is "enough" (package README): the depth hold's offset from a trim error is the error
# over 60 mL/m, so +-6 mL keeps it within 0.1 m, a third of the 0.3 m dead band; +-10 % of
# drag is +-5 % of the transit speed the plans and look-aheads use.
ENOUGH = {'trim (neutral ballast volume)': 6e-6, 'Argo vertical drag factor': 0.13}


@pytest.fixture(scope='module')
def short_mission(tmp_path_factory):
    """Return the path of the demo mission with one yo instead of three (a test-length trial)."""
    path = tmp_path_factory.mktemp('mission') / 'short_demo.yaml'
    path.write_text(demo_mission().read_text().replace('yos: 3', 'yos: 1'))
    return path


@pytest.fixture(scope='module')
def perturbed(tmp_path_factory, short_mission):
    """(truth of the unknowns, the engine's RunResult, its bag) of the perturbed plant."""
    truth, result = fly_trial(short_mission, PERTURBED)
    bag = tmp_path_factory.mktemp('trial') / 'bag'
    write_trial_bag(bag, short_mission, result)
    return truth, result, bag


def test_the_trial_flies_the_whole_mission(perturbed):
    _, result, _ = perturbed
    assert result.outcome == 'complete', result.cause


def test_every_identified_value_lies_within_its_interval(perturbed):
    truth, _, bag = perturbed
    result = identify(read_record(BagReader(bag)))
    for j, unknown in enumerate(UNKNOWNS):
        if result.estimate[j] is None:
            continue
        assert abs(result.estimate[j] - truth[j]) <= result.half_width[j], unknown.name
    for name, enough in ENOUGH.items():
        j = [u.name for u in UNKNOWNS].index(name)
        assert result.estimate[j] is not None, result.reasons
        assert result.half_width[j] < enough, name
    assert result.rms['depth'][1] < 0.3 * result.rms['depth'][0]


def test_a_bag_cut_before_the_glides_says_the_wings_were_not_identified(
        perturbed, short_mission, tmp_path):
    truth, result, _ = perturbed
    glide_start = next(t for t, _, target, _ in result.events if target == 'glide_dive')
    bag = tmp_path / 'cut'
    write_trial_bag(bag, short_mission, result, until=glide_start)
    result = identify(read_record(BagReader(bag)))
    names = [u.name for u in UNKNOWNS]
    lift = names.index('wing lift factor')
    assert result.estimate[lift] is None
    assert 'wing lift factor' in result.reasons
    trim = names.index('trim (neutral ballast volume)')
    assert abs(result.estimate[trim] - truth[trim]) <= result.half_width[trim]
    assert result.half_width[trim] < ENOUGH['trim (neutral ballast volume)']


def test_the_parameters_file_gives_the_plant_the_identified_model(perturbed, tmp_path, capsys):
    _, _, bag = perturbed
    out = tmp_path / 'identified.yaml'
    figure = tmp_path / 'identify.png'
    assert cli.main([str(bag), '--out', str(out), '--plot', str(figure)]) == 0
    printed = capsys.readouterr().out
    assert '95 % interval' in printed and 'singular values' in printed
    assert figure.stat().st_size > 10_000
    text = out.read_text()
    assert text.count('# +-') >= 2 and 'hull_volume' in text
    params = load_parameters(out)
    result = identify(read_record(BagReader(bag)))
    model = PlantModel()
    packed, table = model.packed(result.values)
    from_file = Dynamics(params)
    assert np.allclose(from_file.packed, packed, rtol=1e-7, atol=1e-12)
    assert np.allclose(from_file.table, table, rtol=1e-7, atol=1e-12)
    segment = result.segments[0]
    history = simulate(model, segment, result.values, result.starts[0])
    state = history[0].copy()
    again = kernel.rk4_inputs(state, 0.05, segment.wing, segment.ballast, from_file.packed,
                              from_file.table, from_file.profile)
    assert np.allclose(history, again)


def test_a_bag_without_a_depth_topic_is_named(tmp_path, perturbed, short_mission):
    _, result, _ = perturbed
    without = dataclasses.replace(result, readings=[r for r in result.readings
                                                    if r[1] != 'depth'])
    bag = tmp_path / 'nodepth'
    write_trial_bag(bag, short_mission, without)
    with pytest.raises(SeriesError, match=r"nodepth: topic 'depth' has 0 readable"):
        read_record(BagReader(bag))


@pytest.mark.parametrize('text, message', [
    ('t,x\n0,1\n', r'track.csv:1: header must be "time,x"'),
    ('time,x\n0,1\n# note\n1,oops\n', r'track.csv:4: not numbers'),
    ('time,x\n0,1\n0,2\n', r'track.csv:3: time 0 s does not increase'),
    ('time,x\n0,1,2\n', r'track.csv:2: expected 2 columns'),
])
def test_a_bad_track_file_is_named_with_its_line(tmp_path, text, message):
    path = tmp_path / 'track.csv'
    path.write_text(text)
    with pytest.raises(SeriesError, match=message):
        read_track(path)


def test_a_track_of_x_is_fitted_too(perturbed, tmp_path):
    truth, result, bag = perturbed
    trajectory = result.trajectory
    rows = ['time,x'] + [f'{t:.2f},{x:.4f}'
                         for t, x in zip(trajectory['time'], trajectory['x'])]
    path = tmp_path / 'track.csv'
    path.write_text('\n'.join(rows) + '\n')
    result = identify(read_record(BagReader(bag), read_track(path)))
    assert 'x' in result.rms and result.rms['x'][1] < 0.05
    lift = [u.name for u in UNKNOWNS].index('wing lift factor')
    assert abs(result.estimate[lift] - truth[lift]) <= result.half_width[lift]
    assert math.isfinite(result.half_width[lift])


def test_glide_angles_agree_with_the_model_flown_the_same_way(perturbed):
    """
    The summary's steady-part angles against the plant's model flown through each leg.

    The same model, the same actuator motion, the same start and the same steadiness test:
    what is left is the model's 0.05 s step against the plant's 0.01 s and the 10 Hz truth,
    well under the 0.2 deg asked here. The steady glide of the commanded buoyancy is only a
    reference: the legs are too short to reach it (a pump reversal takes 24 s of a 55 s leg).
    """
    _, _, bag = perturbed
    params = load_parameters(overrides=PERTURBED)
    summary = summarize(BagReader(bag), Dynamics(params).integrate_inputs)
    (yo,) = summary['yos']
    for leg in ('dive', 'climb'):
        assert yo[f'{leg}_steady_s'] >= 10.0
        assert abs(yo[f'{leg}_angle_deg'] - yo[f'{leg}_model_deg']) < 0.2


def test_a_current_does_not_tilt_the_measured_glide_angles(perturbed, short_mission, tmp_path):
    """
    Check that the angles are through the water: a 5 cm/s current along X leaves them.

    Over ground the dive would flatten and the climb steepen by degrees.
    """
    _, _, still_bag = perturbed
    _, flowing = fly_trial(short_mission, dict(PERTURBED, **{'environment.current': 0.05}))
    bag = tmp_path / 'current'
    write_trial_bag(bag, short_mission, flowing)
    (still,) = summarize(BagReader(still_bag))['yos']
    (moving,) = summarize(BagReader(bag))['yos']
    for leg in ('dive', 'climb'):
        assert abs(still[f'{leg}_angle_deg'] - moving[f'{leg}_angle_deg']) < 0.2
    assert flowing.measures['distance'] > 0.05 * 300     # the current did carry it


@pytest.mark.parametrize('seed', [1, 2, 3, 4])
def test_the_intervals_cover_the_truth_over_noise_seeds(seed, tmp_path):
    """
    Trim and drag perturbed together, the demo mission, four noise seeds in a row.

    Argo drag and wing drag trade off here (in Argo mode the edge-on wing's C_D0 adds to the
    hull's drag), and the wing factors and the trim are told by a few segments only: with the
    t quantile of all the segments (G - 1 degrees of freedom) added mass missed by 1.04
    half-widths at seed 2 and wing drag by 1.03 at seed 4; with each parameter's effective
    degrees of freedom every interval covers (the largest error 0.92 half-widths).
    """
    truth, result = fly_trial(demo_mission(), PERTURBED, seed=seed)
    bag = tmp_path / 'bag'
    write_trial_bag(bag, demo_mission(), result)
    identified = identify(read_record(BagReader(bag)))
    for j, unknown in enumerate(UNKNOWNS):
        assert identified.estimate[j] is not None, identified.reasons
        assert abs(identified.estimate[j] - truth[j]) <= identified.half_width[j], unknown.name
        assert identified.degrees[j] < len(identified.segments) - 1, unknown.name
