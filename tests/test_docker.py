"""
The Docker image's files, checked without a Docker engine (none exists where this runs).

What is checked: the Dockerfile's instructions (the osrf overlay order: rosdep install, the
build, an entry point that sources the overlay, the demo as the default command), that every
path it copies exists and is not ignored, that .dockerignore keeps out what the host
generates, and that the entry point is valid bash that sources the underlay and the overlay.
docker/README.md lists what only a real build can show.
"""
import json
import os
import pathlib
import re
import shlex
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
DOCKERFILE = REPO / 'docker/Dockerfile'
ENTRYPOINT = REPO / 'docker/entrypoint.sh'


def instructions(path):
    """Return (INSTRUCTION, arguments) of a Dockerfile, lines joined, comments dropped."""
    joined, pending = [], ''
    for line in path.read_text().splitlines():
        if not pending and (not line.strip() or line.lstrip().startswith('#')):
            continue
        if line.rstrip().endswith('\\'):
            pending += line.rstrip()[:-1] + ' '
            continue
        joined.append(pending + line)
        pending = ''
    assert not pending, f'{path}: the last instruction ends with a backslash'
    return [(text.split(None, 1)[0].upper(), text.split(None, 1)[1].strip()) for text in joined]


def ignore_patterns():
    """Return the exclusion patterns of .dockerignore."""
    lines = (REPO / '.dockerignore').read_text().splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith('#')]


def _pattern_regex(pattern):
    """Compile one .dockerignore pattern (Go filepath.Match plus `**`) to a regex."""
    out, i = '', 0
    while i < len(pattern):
        if pattern.startswith('**/', i):
            out, i = out + '(?:.*/)?', i + 3
        elif pattern.startswith('**', i):
            out, i = out + '.*', i + 2
        elif pattern[i] == '*':
            out, i = out + '[^/]*', i + 1
        elif pattern[i] == '?':
            out, i = out + '[^/]', i + 1
        else:
            out, i = out + re.escape(pattern[i]), i + 1
    return re.compile(out + r'\Z')


def ignored(relative):
    """Tell whether Docker leaves ``relative`` (a path in the build context) out."""
    parts = pathlib.PurePosixPath(relative).parts
    prefixes = ['/'.join(parts[:n]) for n in range(1, len(parts) + 1)]
    return any(_pattern_regex(pattern.strip('/')).match(prefix)
               for pattern in ignore_patterns() for prefix in prefixes)


def test_the_image_is_an_overlay_on_the_official_jazzy_image():
    steps = instructions(DOCKERFILE)
    assert steps[0] == ('FROM', 'ros:jazzy')
    runs = [arguments for name, arguments in steps if name == 'RUN']
    rosdep = next(i for i, run in enumerate(runs) if 'rosdep install' in run)
    assert '--from-paths src' in runs[rosdep] and '--ignore-src' in runs[rosdep]
    assert 'rosdep update' in runs[rosdep] and ' -y' in runs[rosdep]
    build = next(i for i, run in enumerate(runs) if run == './buoy build')
    assert rosdep < build


def test_the_entry_point_sources_the_overlay_and_the_demo_is_the_default():
    steps = dict(instructions(DOCKERFILE))
    assert json.loads(steps['ENTRYPOINT']) == ['/buoy/docker/entrypoint.sh']
    assert json.loads(steps['CMD']) == ['./buoy', 'demo']
    assert steps['WORKDIR'] == '/buoy'
    assert os.access(ENTRYPOINT, os.X_OK)


def test_every_copied_path_is_in_the_context():
    for name, arguments in instructions(DOCKERFILE):
        if name == 'COPY':
            *sources, _ = shlex.split(arguments)
            for source in sources:
                assert (REPO / source).exists(), f'COPY {source}: not in the repository'
                assert source == '.' or not ignored(source), \
                    f'COPY {source}: .dockerignore drops it'


def test_dockerignore_keeps_the_hosts_generated_files_out():
    for generated in ['.venv', '.venv/bin/python3', 'ros2_ws/build/buoy_msgs/CMakeCache.txt',
                      'ros2_ws/install/setup.bash', 'ros2_ws/log/latest', 'ros2_ws/.buoy-built',
                      'runs/demo-1/bag/metadata.yaml', 'src/buoy_sim/buoy_sim/__pycache__/x.pyc',
                      'src/buoy_log/buoy_log.egg-info/PKG-INFO', '.git/HEAD']:
        assert ignored(generated), f'.dockerignore lets {generated} into the image'


@pytest.mark.skipif(not (REPO / '.git').exists(),
                    reason='not a git checkout (the image has no .git)')
def test_dockerignore_keeps_the_sources():
    for tracked in subprocess.run(['git', 'ls-files'], cwd=REPO, capture_output=True, text=True,
                                  check=True).stdout.split():
        assert not ignored(tracked), f'.dockerignore drops the tracked file {tracked}'


def test_the_entry_point_is_bash_and_sources_underlay_then_overlay(tmp_path):
    assert subprocess.run(['bash', '-n', str(ENTRYPOINT)]).returncode == 0
    underlay, overlay = tmp_path / 'opt_ros_jazzy', tmp_path / 'install'
    for directory, name in ((underlay, 'underlay'), (overlay, 'overlay')):
        directory.mkdir()
        (directory / 'setup.bash').write_text(f'export SOURCED="${{SOURCED:-}} {name}"\n')
    env = {**os.environ, 'BUOY_UNDERLAY': str(underlay), 'BUOY_OVERLAY': str(overlay)}
    command = ['bash', '-c', 'echo $SOURCED; echo "$0 $1"', 'a', 'b c']
    result = subprocess.run([str(ENTRYPOINT), *command], capture_output=True, text=True, env=env,
                            timeout=30)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ['underlay overlay', 'a b c']


def test_the_entry_point_fails_when_the_overlay_is_missing(tmp_path):
    (tmp_path / 'setup.bash').write_text('true\n')
    env = {**os.environ, 'BUOY_UNDERLAY': str(tmp_path), 'BUOY_OVERLAY': str(tmp_path / 'none')}
    result = subprocess.run([str(ENTRYPOINT), 'true'], capture_output=True, text=True, env=env,
                            timeout=30)
    assert result.returncode != 0 and 'none/setup.bash' in result.stderr
