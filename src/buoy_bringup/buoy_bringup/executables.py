"""
Find installed executables the way ``ros2 run`` does, and run one.

``ros2 run PKG EXE`` looks in the ament index for the prefix that installed PKG and runs
``<prefix>/lib/PKG/EXE``. Run as ``python -m buoy_bringup.executables PKG EXE [ARGS]``.
"""
import os
import pathlib
import sys

from ament_index_python.packages import get_package_prefix, PackageNotFoundError


class ExecutableNotFound(LookupError):
    """The package or its executable is not installed."""


def package_prefix(package: str) -> pathlib.Path:
    """Return the install prefix that registered ``package`` in the ament index."""
    try:
        return pathlib.Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise ExecutableNotFound(
            f"package '{package}' is not in the ament index (AMENT_PREFIX_PATH); "
            'is the workspace built and sourced?'
        ) from None


def find_executable(package: str, executable: str) -> pathlib.Path:
    """Return the path of ``lib/<package>/<executable>`` under the package's prefix."""
    lib = package_prefix(package) / 'lib' / package
    path = lib / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        available = (
            sorted(p.name for p in lib.iterdir() if os.access(p, os.X_OK)) if lib.is_dir() else []
        )
        raise ExecutableNotFound(
            f"no executable '{executable}' in package '{package}'"
            + (f" (it has: {', '.join(available)})" if available else ' (it installs none)'))
    return path


def main(argv=None) -> None:
    """Run ``PKG EXE [ARGS]`` in place of this process, as ``ros2 run`` does."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2:
        sys.exit('usage: run PKG EXE [ARGS...]')
    try:
        path = find_executable(args[0], args[1])
    except ExecutableNotFound as error:
        sys.exit(f'buoy run: {error}')
    os.execv(str(path), [str(path), *args[2:]])


if __name__ == '__main__':
    main()
