"""
Point the ROS 2 wheels' exported CMake targets at this machine's Python and numpy.

The wheels were built in a manylinux container, so their
``export_*__rosidl_generator_pyExport.cmake`` files name include directories under
``/opt/python/...`` that do not exist here, and any interface package that links
against them fails to configure. Usage: ``python fix_wheel_cmake.py VENV``.
"""
import pathlib
import re
import sys
import sysconfig

import numpy

BUILD_PYTHON_INCLUDE = re.compile(r'/opt/python/cp3\d+-cp3\d+/include/python3\.\d+')
BUILD_NUMPY_INCLUDE = re.compile(
    r'/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include'
)


def fix_exports(prefix: pathlib.Path) -> int:
    """Rewrite every generator-py export under ``prefix/share``; return how many changed."""
    python_include = sysconfig.get_paths()['include']
    numpy_include = numpy.get_include()
    changed = 0
    for path in sorted(prefix.glob('share/*/cmake/export_*__rosidl_generator_pyExport.cmake')):
        text = path.read_text()
        fixed = BUILD_NUMPY_INCLUDE.sub(numpy_include, text)
        fixed = BUILD_PYTHON_INCLUDE.sub(python_include, fixed)
        if fixed != text:
            path.write_text(fixed)
            changed += 1
    return changed


def main() -> None:
    if len(sys.argv) != 2:
        sys.exit('usage: fix_wheel_cmake.py VENV')
    prefix = pathlib.Path(sys.argv[1])
    count = fix_exports(prefix)
    leftover = [p for p in prefix.glob('share/*/cmake/*.cmake') if '/opt/python/' in p.read_text()]
    if leftover:
        sys.exit('still naming /opt/python: ' + ', '.join(str(p) for p in leftover))
    print(f'fixed {count} CMake export files', file=sys.stderr)


if __name__ == '__main__':
    main()
