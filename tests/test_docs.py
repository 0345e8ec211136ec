"""The examples in the docstrings run and give what they print."""

import doctest
import importlib
from pathlib import Path

import pytest

MODULES = ["statespace.satellite", "statespace.modes", "statespace.frequency_equation",
           "statespace.finite_element",
           "statespace.mode_shapes", "statespace.units", "statespace.general_satellite",
           "statespace.boom_stiffness", "statespace.general_modes", "statespace.general_finite_element",
           "statespace.general_plant", "statespace.plant", "controllers.metrics"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, monkeypatch):
    # the examples name files of the repository (examples/...) from its root
    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
