"""Docstring style of the repository's code outside the packages: ament_pep257."""
import pathlib

from ament_pep257.main import main
import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
PATHS = [REPO / 'tests', REPO / 'benchmarks', REPO / 'tools', REPO / 'conftest.py']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    assert main(argv=[str(path) for path in PATHS]) == 0, 'Found code style errors (printed above)'
