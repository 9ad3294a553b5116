"""The vehicle's frames file: the shipped one, rotations, and errors naming file, line and key."""
import math
import pathlib

from buoy_bringup.frames import FramesError, load_frames, parse_frames, quaternion_from_rpy
from buoy_sim.frames import Transform
import pytest
import yaml

PACKAGE = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = PACKAGE / 'config' / 'frames.yaml'
SOURCES = PACKAGE.parent


def rotate(quaternion, vector):
    """``vector`` rotated by the unit ``quaternion`` (x, y, z, w)."""
    x, y, z, w = quaternion
    vx, vy, vz = vector
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (vx + 2 * (w * cx + ccx), vy + 2 * (w * cy + ccy), vz + 2 * (w * cz + ccz))


def matrix_rpy(roll, pitch, yaw, vector):
    """``vector`` turned by Rz(yaw) Ry(pitch) Rx(roll), with rotation matrices."""
    x, y, z = vector
    y, z = y * math.cos(roll) - z * math.sin(roll), y * math.sin(roll) + z * math.cos(roll)
    x, z = x * math.cos(pitch) + z * math.sin(pitch), -x * math.sin(pitch) + z * math.cos(pitch)
    x, y = x * math.cos(yaw) - y * math.sin(yaw), x * math.sin(yaw) + y * math.cos(yaw)
    return (x, y, z)


def problems(text):
    with pytest.raises(FramesError) as error:
        parse_frames(text, 'bad.yaml')
    return str(error.value).splitlines()


def test_the_shipped_file_mounts_every_sensor_frame_of_the_drivers_in_base_link():
    frames = {frame.child: frame for frame in load_frames(SHIPPED)}
    drivers = yaml.safe_load((SOURCES / 'buoy_drivers/config/drivers.yaml').read_text())
    driver_frames = {section['ros__parameters']['frame_id'] for section in drivers.values()}
    # wing_link turns with the wing (joint_states); every other driver frame is fixed here.
    assert set(frames) == driver_frames - {'wing_link'}
    assert frames['imu_link'] == Transform('base_link', 'imu_link', (0.0, 0.0, 0.05))
    assert frames['hull_link'].translation == (0.0, 0.0, 0.10)
    assert frames['ballast_link'].translation == (0.0, 0.0, -0.05)
    assert all(frame.parent == 'base_link' and frame.rotation == (0.0, 0.0, 0.0, 1.0)
               for frame in frames.values())


def test_the_pressure_link_is_where_the_model_measures_depth():
    model = yaml.safe_load((SOURCES / 'buoy_model/config/model.yaml').read_text())
    sensors = next(iter(model.values()))['ros__parameters']['sensors']
    port = {frame.child: frame for frame in load_frames(SHIPPED)}['pressure_link']
    # The model's body frame is z down; base_link is FLU (z up).
    assert port.translation == (sensors['pressure_port_x'], 0.0, -sensors['pressure_port_z'])


@pytest.mark.parametrize('roll, pitch, yaw', [
    (0.3, 0.0, 0.0), (0.0, -0.4, 0.0), (0.0, 0.0, 1.2), (0.3, -0.4, 1.2), (math.pi, 0.1, -2.0)])
def test_rpy_is_fixed_axis_roll_then_pitch_then_yaw(roll, pitch, yaw):
    quaternion = quaternion_from_rpy(roll, pitch, yaw)
    assert sum(c * c for c in quaternion) == pytest.approx(1.0)
    for vector in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        assert rotate(quaternion, vector) == pytest.approx(matrix_rpy(roll, pitch, yaw, vector))


def test_a_chain_of_frames_and_an_orientation_are_read():
    frames = parse_frames('frames:\n'
                          '  mast_link: {parent: base_link, xyz: [0, 0, 0.3]}\n'
                          '  gps_link: {parent: mast_link, xyz: [0.01, 0, 0.02],'
                          ' rpy: [0, 0, 1.5707963267948966]}\n', 'ok.yaml')
    assert [(frame.parent, frame.child) for frame in frames] == [
        ('base_link', 'mast_link'), ('mast_link', 'gps_link')]
    assert frames[0].translation == (0.0, 0.0, 0.3)
    assert rotate(frames[1].rotation, (1.0, 0.0, 0.0)) == pytest.approx((0.0, 1.0, 0.0))


@pytest.mark.parametrize('text, expected', [
    ('frames:\n  imu_link: {parent: base_link, xyz: [0, 0]}\n',
     'bad.yaml:2: frames.imu_link.xyz: must be three finite numbers [x, y, z]'),
    ('frames:\n  imu_link:\n    parent: base_link\n    xyz: [0, .nan, 0]\n',
     'bad.yaml:4: frames.imu_link.xyz: must be three finite numbers [x, y, z]'),
    ('frames:\n  imu_link:\n    parent: base_link\n    xyz: [0, "0.1", 0]\n',
     'bad.yaml:4: frames.imu_link.xyz: must be three finite numbers [x, y, z]'),
    ('frames:\n  imu_link:\n    parent: base_link\n    xyz: [0, 0, 0]\n    rpy: [true, 0, 0]\n',
     'bad.yaml:5: frames.imu_link.rpy: must be three finite numbers [roll, pitch, yaw]'),
    ('frames:\n  imu_link:\n    xyz: [0, 0, 0]\n',
     'bad.yaml:3: frames.imu_link.parent: missing'),
    ('frames:\n  imu_link:\n    parent: base_link\n    xyz: [0, 0, 0]\n    colour: red\n',
     'bad.yaml:5: frames.imu_link.colour: unknown key (allowed: parent, xyz, rpy)'),
    ('frames:\n  imu_link:\n    parent: [base_link]\n    xyz: [0, 0, 0]\n',
     'bad.yaml:3: frames.imu_link.parent: must be a frame name'),
    ('frames:\n  imu_link: {parent: mast_link, xyz: [0, 0, 0]}\n',
     "bad.yaml:2: frames.imu_link.parent: 'mast_link' is neither base_link nor a frame "
     'of the file'),
    ('frames:\n  a_link: {parent: b_link, xyz: [0, 0, 0]}\n'
     '  b_link: {parent: a_link, xyz: [0, 0, 0]}\n',
     'bad.yaml:2: frames.a_link.parent: loop: a_link -> b_link -> a_link'),
    ('frames:\n  base_link: {parent: base_link, xyz: [0, 0, 0]}\n',
     'bad.yaml:2: frames.base_link: is the root every frame hangs from'),
    ('frames:\n  imu-link: {parent: base_link, xyz: [0, 0, 0]}\n',
     'bad.yaml:2: frames.imu-link: not a frame name (a letter, then letters, digits or _)'),
    ('frames:\n  imu_link: {parent: base_link, xyz: [0, 0, 0]}\n'
     '  imu_link: {parent: base_link, xyz: [0, 0, 1]}\n',
     'bad.yaml:3: frames.imu_link: duplicate frame'),
    ('frames: {}\n', 'bad.yaml:1: frames: must be a mapping of at least one frame name'),
    ('mounts: {}\n', 'bad.yaml:1: mounts: unknown key (allowed: frames)'),
    ('', 'bad.yaml:1: frames: missing (the file is empty)'),
    ('- frames\n', 'bad.yaml:1: (file): must be a mapping with the key frames'),
])
def test_a_bad_file_names_file_line_and_key(text, expected):
    assert expected in problems(text)


def test_every_problem_is_reported_at_once():
    found = problems('frames:\n'
                     '  imu_link: {parent: base_link, xyz: [0, 0]}\n'
                     '  hull_link: {xyz: [0, 0, 0]}\n')
    assert found == ['bad.yaml:2: frames.imu_link.xyz: must be three finite numbers [x, y, z]',
                     'bad.yaml:3: frames.hull_link.parent: missing']


def test_invalid_yaml_and_a_missing_file_are_named(tmp_path):
    with pytest.raises(FramesError, match=r'^bad\.yaml:2: \(file\): not valid YAML'):
        parse_frames('frames:\n  imu_link: parent: base_link\n', 'bad.yaml')
    missing = tmp_path / 'frames.yaml'
    with pytest.raises(FramesError, match=f'^{missing}: cannot read the frames file'):
        load_frames(missing)
