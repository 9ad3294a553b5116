"""The paper's six reported behaviours, checked on the sweep's output, and the CLI."""
import io
import json
import os
from pathlib import Path
import subprocess
import sys

from buoy_model import Dynamics
from buoy_sim.sweep import main as sweep_main
from buoy_sim.sweep import sweep
import numpy as np
import pytest

KEYS = {'alpha_w_deg', 'm0_kg', 'speed_mps', 'forward_mps', 'heave_mps', 'glide_angle_deg',
        'pitch_deg', 'angle_of_attack_deg', 'range_per_10m_m', 'x_at_depth_m', 't_at_depth_s'}


@pytest.fixture(scope='module')
def dynamics():
    return Dynamics()


@pytest.fixture(scope='module')
def by_wing_angle(dynamics):
    return sweep(dynamics, [10, 20, 30, 40, 50], [0.3], 10.0)


@pytest.fixture(scope='module')
def by_net_buoyancy(dynamics):
    return sweep(dynamics, [30], [0.1, 0.2, 0.3, 0.4, 0.5], 10.0)


def column(records, key):
    return np.array([r[key] for r in records])


def peak_pitch(data):
    """Largest pitch excursion (deg) during the dive from rest."""
    return float(np.max(np.abs(data['pitch'])))


def test_1_range_is_largest_near_30_degrees(by_wing_angle):
    records, _ = by_wing_angle
    assert column(records, 'alpha_w_deg')[np.argmax(column(records, 'range_per_10m_m'))] == 30
    assert column(records, 'alpha_w_deg')[np.argmax(column(records, 'x_at_depth_m'))] == 30


def test_2_forward_rises_then_falls_heave_grows(by_wing_angle):
    records, _ = by_wing_angle
    forward = column(records, 'forward_mps')
    assert 0 < np.argmax(forward) < len(forward) - 1
    assert np.all(np.diff(forward[:np.argmax(forward) + 1]) > 0)
    assert np.all(np.diff(forward[np.argmax(forward):]) < 0)
    heave = column(records, 'heave_mps')
    # Flat (within 5 %) from 10 to 30 deg, then clearly rising, as in the reference study.
    assert np.polyfit(column(records, 'alpha_w_deg'), heave, 1)[0] > 0
    assert np.all(np.diff(heave[1:]) > 0)
    assert np.ptp(heave[:3]) < 0.05 * heave[0] and heave[-1] > 1.3 * heave[0]


def test_3_speed_grows_with_m0_glide_angle_stays_near_42(by_net_buoyancy):
    records, _ = by_net_buoyancy
    assert np.all(np.diff(column(records, 'speed_mps')) > 0)
    assert np.all(np.abs(column(records, 'glide_angle_deg') - 42.0) < 1.5)
    assert np.ptp(column(records, 'glide_angle_deg')) < 1.0


def test_4_argo_mode_is_vertical_with_small_pitch(dynamics):
    records, cases = sweep(dynamics, [90], [0.1, 0.2, 0.3], 10.0)
    assert np.allclose(column(records, 'x_at_depth_m'), 0.0, atol=1e-6)
    assert np.all(np.abs(column(records, 'pitch_deg')) < 0.1)
    assert np.all(column(records, 'glide_angle_deg') > 89.9)
    # Vertical speeds of the reference study (0.188 / 0.263 / 0.320 m/s).
    assert column(records, 'heave_mps') == pytest.approx([0.188, 0.263, 0.320], rel=0.03)
    # At 80 deg the path leans about 9 degrees.
    lean = sweep(dynamics, [80], [0.3], 10.0)[0][0]
    assert 90 - lean['glide_angle_deg'] == pytest.approx(9.0, abs=1.5)


def test_5_constant_depth_glide_distance_falls_from_30_to_50(by_wing_angle):
    records, _ = by_wing_angle
    distance = {r['alpha_w_deg']: r['x_at_depth_m'] for r in records}
    assert distance[30] > distance[40] > distance[50]


def test_6_pitch_motion_grows_at_small_wing_angle_and_large_m0(by_wing_angle, by_net_buoyancy):
    by_angle = [peak_pitch(data) for _, data in by_wing_angle[1]]
    by_mass = [peak_pitch(data) for _, data in by_net_buoyancy[1]]
    assert np.all(np.diff(by_angle) < 0)
    assert np.all(np.diff(by_mass) > 0)
    steady_pitch = column(by_wing_angle[0], 'pitch_deg')
    assert np.all(np.diff(steady_pitch) < 0)


def test_reference_table_figures(by_wing_angle):
    """Close to the calibration figures of the design notes (speed, glide angle)."""
    records, _ = by_wing_angle
    assert column(records, 'speed_mps') == pytest.approx(
        [0.186, 0.212, 0.248, 0.270, 0.288], rel=0.08)
    assert column(records, 'glide_angle_deg') == pytest.approx(
        [65.0, 51.8, 42.0, 47.1, 54.8], abs=5.5)


def test_climb_mirrors_the_dive(dynamics):
    dive, climb = sweep(dynamics, [30], [0.3], 10.0)[0][0], sweep(dynamics, [-30], [-0.3],
                                                                  10.0)[0][0]
    assert climb['heave_mps'] == pytest.approx(-dive['heave_mps'], rel=1e-6)
    assert climb['forward_mps'] == pytest.approx(dive['forward_mps'], rel=1e-6)
    assert climb['x_at_depth_m'] == pytest.approx(dive['x_at_depth_m'], rel=0.02)


def run_cli(*args, tmp_path):
    env = os.environ.copy()
    env['PYTHONPATH'] = os.pathsep.join([str(Path(__file__).resolve().parents[1])]
                                        + sys.path)
    return subprocess.run([sys.executable, '-m', 'buoy_sim.sweep', *args], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=120)


def test_cli_writes_json_and_plots(tmp_path):
    result = run_cli('--alpha-w', '20', '30', '--m0', '0.2', '0.4', '--depth', '5',
                     '--json', 'out/sweep.json', '--plots', 'figs', tmp_path=tmp_path)
    assert result.returncode == 0, result.stderr
    records = json.loads((tmp_path / 'out' / 'sweep.json').read_text())
    assert len(records) == 4 and all(set(r) == KEYS for r in records)
    assert {(r['alpha_w_deg'], r['m0_kg']) for r in records} == {
        (20, 0.2), (30, 0.2), (20, 0.4), (30, 0.4)}
    assert all(r['t_at_depth_s'] > 0 for r in records)
    for name in ('time_series.png', 'trajectories.png'):
        data = (tmp_path / 'figs' / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 20000
    assert 'alpha_w' in result.stdout


@pytest.mark.parametrize('args, message', [
    (['--alpha-w', '95', '--m0', '0.3'], '--alpha-w 95'),
    (['--alpha-w', '30', '--m0', '0'], '--m0 0'),
    (['--alpha-w', '30', '--m0', '0.3', '--depth', '-1'], '--depth -1'),
])
def test_cli_rejects_bad_arguments(tmp_path, args, message):
    result = run_cli(*args, tmp_path=tmp_path)
    assert result.returncode == 2 and message in result.stderr


def test_cli_reports_bad_parameter_file(tmp_path):
    (tmp_path / 'bad.yaml').write_text(
        'plant:\n  ros__parameters:\n    vehicle:\n      mass: -3.0\n'
    )
    result = run_cli('--alpha-w', '30', '--m0', '0.3', '--params', 'bad.yaml',
                     tmp_path=tmp_path)
    assert result.returncode == 2 and 'vehicle.mass' in result.stderr


def test_long_sweeps_show_a_progress_bar_on_a_terminal_only(monkeypatch, capsys):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    arguments = ['--alpha-w', '20', '30', '40', '50', '--m0', '0.3', '--depth', '2']
    terminal = Terminal()
    monkeypatch.setattr(sys, 'stderr', terminal)
    assert sweep_main(arguments) == 0
    assert '4/4' in terminal.getvalue()
    monkeypatch.undo()
    assert sweep_main(arguments) == 0
    assert '4/4' not in capsys.readouterr().err
