"""
numba caches the compiled kernel outside the source tree.

Under a symlink install the installed sources are src/, and a file written there makes
./buoy rebuild the package.
"""
import importlib.util
import os
import pathlib
import subprocess
import sys

import pytest

KERNEL_SOURCE = pathlib.Path(importlib.util.find_spec('buoy_model.kernel').origin)
COMPILE = ('import numpy as np; from buoy_model import kernel; '
           'print(kernel.density_at(5.0, np.array([[0.0, 10.0], [1020.0, 1030.0]])))')


def numba_files(directory):
    """Return the numba index and data files under ``directory``."""
    return {path for pattern in ('*.nbi', '*.nbc') for path in directory.rglob(pattern)}


@pytest.mark.parametrize('variable, cache', [('XDG_CACHE_HOME', 'buoy_model/numba'),
                                             ('NUMBA_CACHE_DIR', '')])
def test_the_compiled_kernel_is_cached_where_the_environment_says(tmp_path, variable, cache):
    env = {name: value for name, value in os.environ.items()
           if name not in ('NUMBA_CACHE_DIR', 'XDG_CACHE_HOME', 'NUMBA_DISABLE_JIT')}
    env[variable] = str(tmp_path)
    beside_the_source = numba_files(KERNEL_SOURCE.parent)
    result = subprocess.run([sys.executable, '-c', COMPILE], env=env, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert float(result.stdout) == pytest.approx(1025.0)
    assert any('density_at' in path.name for path in numba_files(tmp_path / cache))
    assert numba_files(KERNEL_SOURCE.parent) == beside_the_source
