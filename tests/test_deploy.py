"""
The vehicle computer's boot service (deploy/): the systemd unit, the udev rules, the installer.

See deploy/README.md.
"""
import configparser
import os
import pathlib
import re
import shutil
import subprocess

import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[1]
DEPLOY = REPO / 'deploy'
INSTALLED = ('/etc/systemd/system/buoy.service', '/etc/udev/rules.d/99-buoy-devices.rules',
             '/etc/sysusers.d/buoy.conf')


def rendered_unit(directory):
    """Write the unit as install-service writes it, for this repository; return its path."""
    unit = directory / 'buoy.service'
    unit.write_text((DEPLOY / 'buoy.service.in').read_text().replace('@REPO@', str(REPO)))
    return unit


def unit_settings(path):
    parser = configparser.ConfigParser(strict=False, interpolation=None)
    parser.optionxform = str
    parser.read(path)
    return parser


@pytest.mark.skipif(shutil.which('systemd-analyze') is None,
                    reason='systemd-analyze not installed (apt-get install systemd)')
def test_systemd_analyze_verify_finds_nothing_wrong_with_the_unit(tmp_path):
    result = subprocess.run(['systemd-analyze', 'verify', str(rendered_unit(tmp_path))],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and not (result.stdout + result.stderr).strip(), result


def test_the_unit_starts_the_vehicle_graph_and_stops_it_as_ctrl_c_does(tmp_path):
    unit = unit_settings(rendered_unit(tmp_path))
    service = unit['Service']
    assert service['ExecStart'] == f'{REPO}/buoy up vehicle'
    assert (service['User'], service['KillSignal'], service['KillMode']) == (
        'buoy', 'SIGINT', 'mixed')
    assert service['Restart'] == 'on-failure'
    assert int(unit['Unit']['StartLimitBurst']) > 0
    # The launcher waits grace_period after SIGINT, after SIGTERM and after SIGKILL.
    graph = yaml.safe_load((REPO / 'src/buoy_bringup/graphs/vehicle.yaml').read_text())
    assert float(service['TimeoutStopSec']) > 3 * graph['grace_period']


def test_the_rules_name_each_device_the_vehicle_graph_opens_once():
    graph = (REPO / 'src/buoy_bringup/graphs/vehicle.yaml').read_text()
    opened = sorted(re.findall(r'\$\(env BUOY_[A-Z]+_PORT /dev/(buoy/[a-z]+)\)', graph))
    rules = [line for line in (DEPLOY / '99-buoy-devices.rules').read_text().splitlines()
             if line and not line.startswith('#')]
    named = sorted(re.search(r'SYMLINK\+="([^"]+)"', rule).group(1) for rule in rules)
    assert opened == named == sorted(f'buoy/{device}' for device in
                                     ('depth', 'imu', 'hull', 'wing', 'ballast'))
    for rule in rules:
        assert rule.startswith('SUBSYSTEM=="tty", ')
        for key in ('idVendor', 'idProduct', 'serial'):
            assert f'ATTRS{{{key}}}=="' in rule, (key, rule)


def system_state():
    """Return what install-service would change: its files, the user, the unit's state."""
    user = subprocess.run(['getent', 'passwd', 'buoy'], capture_output=True, text=True).stdout
    return {path: os.path.exists(path) for path in INSTALLED}, user


@pytest.mark.parametrize('command', ['install-service', 'remove-service'])
def test_the_dry_run_names_the_unit_the_rules_and_the_user_and_changes_nothing(command):
    before = system_state()
    result = subprocess.run([str(REPO / 'buoy'), command, '--dry-run'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert system_state() == before
    for path in INSTALLED:
        assert path in result.stdout
    assert ('would run: systemctl enable --now buoy.service' if command == 'install-service'
            else 'would run: systemctl disable --now buoy.service') in result.stdout
    if command == 'install-service':
        assert 'u buoy - ' in result.stdout and 'would run: systemd-sysusers' in result.stdout
        assert f'ExecStart={REPO}/buoy up vehicle' in result.stdout
    assert not [line for line in result.stdout.splitlines()
                if not line.startswith(('would ', '    '))], result.stdout


def test_install_service_refuses_an_unknown_argument_before_doing_anything():
    result = subprocess.run([str(REPO / 'buoy'), 'install-service', '--now'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert result.stderr.strip() == 'buoy: usage: ./buoy install-service [--dry-run]'
