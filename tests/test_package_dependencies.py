"""
Every package declares, in its package.xml, a rosdep key for everything its Python uses.

`rosdep install --from-paths src --ignore-src` installs what package.xml names and nothing
else, so an undeclared import is a node that fails on a fresh system install. Each module is
mapped to the rosdep key that provides it: every key of ``PYTHON_KEYS`` exists in ros/rosdistro
(``rosdep/python.yaml``) or, where rosdistro has none, in this repository's rosdep source
``rosdep/buoy.yaml`` (whose pip packages must be pinned in requirements/python.txt), and a ROS
package is its own key. The code needs its keys as exec dependencies; a package's own tests
(``src/PKG/test``) may use test dependencies too, and also count the ROS packages they start by
module path (``'-m', 'pkg.module'``). A test that needs a package which depends on this one
would make a cycle colcon refuses: it lives in ``tests/``.
"""
import ast
import os
import pathlib
import sys
import xml.etree.ElementTree as ElementTree

import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = sorted(path.parent for path in REPO.glob('src/*/package.xml'))
WORKSPACE_PACKAGES = {path.name for path in PACKAGES}

# Python module -> rosdep key (rosdistro's rosdep/python.yaml, or rosdep/buoy.yaml).
PYTHON_KEYS = {
    'control': 'python-control-pip',  # a pip key
    'distributed': 'python3-dask-distributed-pip',  # a pip key of rosdep/buoy.yaml (dask too)
    'foxglove': 'python3-foxglove-sdk-pip',  # a pip key of rosdep/buoy.yaml (not in rosdistro)
    'hypothesis': 'python3-hypothesis',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'mcap-ros2-support',        # a pip key; mcap-ros2-support requires mcap
    'mcap_ros2': 'mcap-ros2-support',
    'numba': 'python3-numba',
    'numpy': 'python3-numpy',
    'pandas': 'python3-pandas',
    'pyarrow': 'python3-pyarrow-pip',  # a pip key of rosdep/buoy.yaml
    'pytest': 'python3-pytest',
    'rosbags': 'python3-rosbags-pip',
    'scipy': 'python3-scipy',
    'serial': 'python3-serial',
    'tqdm': 'python3-tqdm',
    'websockets': 'python3-websockets',
    'xarray': 'python3-xarray-pip',  # a pip key of rosdep/buoy.yaml
    'yaml': 'python3-yaml',
}

# Keys rosdistro lacks, defined by the repository's own rosdep source.
OWN_KEYS = yaml.safe_load((REPO / 'rosdep/buoy.yaml').read_text())

# ROS 2 Jazzy packages imported as Python modules of the same name (each is its own key).
ROS_PACKAGES = {
    'ament_flake8', 'ament_index_python', 'ament_pep257', 'builtin_interfaces', 'diagnostic_msgs',
    'geometry_msgs', 'launch', 'launch_ros', 'lifecycle_msgs', 'nav_msgs', 'rcl_interfaces',
    'rclpy', 'rosgraph_msgs', 'sensor_msgs', 'std_msgs', 'std_srvs', 'tf2_msgs', 'tf2_ros',
}

EXEC_TAGS = ('depend', 'exec_depend')
TEST_TAGS = EXEC_TAGS + ('test_depend',)


def declared(package, tags):
    """Return the keys that ``package``'s package.xml names under any of ``tags``."""
    root = ElementTree.parse(package / 'package.xml').getroot()
    return {element.text.strip() for tag in tags for element in root.iter(tag)}


def indexed_packages():
    """Return the packages in the ament index of every prefix on AMENT_PREFIX_PATH."""
    names = set()
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        index = pathlib.Path(prefix) / 'share/ament_index/resource_index/packages'
        if index.is_dir():
            names.update(entry.name for entry in index.iterdir())
    return names


def used_modules(path, module_paths_of=frozenset()):
    """
    Return (line, top-level module) of each absolute import of one file.

    Also of each string ``'pkg.module'`` whose ``pkg`` is in ``module_paths_of`` (a module
    started by path, as in ``['-m', 'pkg.module']``).
    """
    used = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            used.update((node.lineno, alias.name.split('.')[0]) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            used.add((node.lineno, node.module.split('.')[0]))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and '.' in node.value:
            head = node.value.split('.')[0]
            if head.isidentifier() and head in module_paths_of:
                used.add((node.lineno, head))
    return sorted(used)


def key_of(module):
    """Return the rosdep key providing ``module``, or None for the standard library."""
    if module in sys.stdlib_module_names:
        return None
    if module in PYTHON_KEYS:
        return PYTHON_KEYS[module]
    if module in ROS_PACKAGES or module in WORKSPACE_PACKAGES:
        return module
    raise LookupError(f"module '{module}' has no rosdep key in {__name__}: add one that "
                      'exists in rosdistro (rosdep/base.yaml, rosdep/python.yaml)')


def python_files(package):
    """Return the package's Python files but setup.py (setuptools is colcon's, to build)."""
    return [path for path in sorted(package.rglob('*.py')) if path.name != 'setup.py'
            and '__pycache__' not in path.parts]


def undeclared(package, ros_packages):
    """Return 'file:line: key' for each use in ``package`` its package.xml does not declare."""
    found = []
    for path in python_files(package):
        in_tests = 'test' in path.relative_to(package).parts
        tags = TEST_TAGS if in_tests else EXEC_TAGS
        for line, module in used_modules(path, ros_packages if in_tests else frozenset()):
            key = key_of(module)
            if key is not None and key != package.name and key not in declared(package, tags):
                found.append(f'{path.relative_to(package.parent)}:{line}: {key}')
    return found


def test_every_package_is_checked():
    assert {'buoy_bringup', 'buoy_drivers', 'buoy_log', 'buoy_sim'} <= WORKSPACE_PACKAGES


@pytest.mark.parametrize('package', PACKAGES, ids=lambda path: path.name)
def test_every_import_is_declared(package):
    missing = undeclared(package, indexed_packages() | WORKSPACE_PACKAGES)
    assert not missing, (f'{package.name}/package.xml does not declare (declare it, or move '
                         'the test to tests/):\n' + '\n'.join(missing))


@pytest.mark.parametrize('package', PACKAGES, ids=lambda path: path.name)
def test_every_declared_python_key_is_a_known_rosdep_key(package):
    python_keys = {key for key in declared(package, TEST_TAGS) if key.startswith('python3-')
                   or key in PYTHON_KEYS.values()}
    unknown = python_keys - set(PYTHON_KEYS.values())
    assert not unknown, f'{package.name}: keys not in the table of rosdistro keys: {unknown}'


def test_the_repository_rosdep_keys_install_pinned_pip_packages():
    pinned = {line.split('==')[0].lower() for line in
              (REPO / 'requirements/python.txt').read_text().splitlines() if '==' in line}
    assert set(OWN_KEYS) <= set(PYTHON_KEYS.values())
    for key, platforms in OWN_KEYS.items():
        for platform, rule in platforms.items():
            packages = {name.lower() for name in rule['pip']['packages']}
            assert packages <= pinned, f'{key} ({platform}): {packages - pinned} not pinned'


def test_the_check_sees_an_undeclared_import_and_module_path(tmp_path):
    package = tmp_path / 'probe_pkg'
    (package / 'test').mkdir(parents=True)
    (package / 'package.xml').write_text(
        '<package format="3"><name>probe_pkg</name><exec_depend>rclpy</exec_depend></package>')
    (package / 'node.py').write_text('import os\nimport rclpy\nimport scipy\n')
    (package / 'test/test_probe.py').write_text(
        "from buoy_sim.emulators import values\nARGS = ['-m', 'buoy_bringup.executables']\n")
    missing = undeclared(package, {'buoy_sim', 'buoy_bringup'})
    assert missing == ['probe_pkg/node.py:3: python3-scipy',
                       'probe_pkg/test/test_probe.py:1: buoy_sim',
                       'probe_pkg/test/test_probe.py:2: buoy_bringup']


def test_every_package_is_under_the_license_of_the_license_file():
    text = (REPO / 'LICENSE').read_text()
    assert 'Apache License\n                           Version 2.0' in text
    licenses = {package.name: ElementTree.parse(package / 'package.xml').findtext('license')
                for package in PACKAGES}
    assert set(licenses.values()) == {'Apache-2.0'}, licenses
