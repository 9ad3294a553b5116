"""Docstring style of this package: ament_pep257 (PEP 257, the ament convention)."""
import pathlib

from ament_pep257.main import main
import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    assert main(argv=[str(PACKAGE)]) == 0, 'Found code style errors / warnings (printed above)'
