"""The public face: what ``import cargoride`` offers, and docstrings that document every argument.

The docstring check follows python-control's ``docstrings_test.py``: every function a package
exports (its ``__all__``) documents each of its parameters in a numpydoc ``Parameters`` section
and documents none it does not have (numpydoc's validation codes PR01 and PR02); every exported
class has a docstring (GL08).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import subprocess
import sys

import pytest
from numpydoc.validate import validate

import cargoride

PACKAGES = ["cargoride"] + sorted(
    m.name for m in pkgutil.iter_modules(cargoride.__path__, "cargoride.") if m.ispkg
)


def public_objects() -> dict[str, object]:
    """Every function and class exported by cargoride or one of its subpackages, by its
    defining module's qualified name."""
    found: dict[str, object] = {}
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                found.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return found


PUBLIC = public_objects()


MAIN = ("simulate", "simulate_batch", "load_scenario", "Result", "BatchResult", "SolverOptions",
        "Status", "paper_configuration", "BumpRoad", "ISO8608Road")  # fmt: skip


def test_the_main_entry_points_are_at_the_top():
    for name in MAIN:
        assert name in cargoride.__all__
        assert getattr(cargoride, name) is not None
    importlib.import_module("cargoride.batch")  # imports the module that defines simulate()
    assert inspect.isfunction(cargoride.simulate)  # a function, not a module of that name
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        cargoride.simulat  # noqa: B018


def test_import_cargoride_loads_no_numerics():
    code = "import sys, cargoride; print(sorted({'numba', 'xarray', 'scipy'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_every_public_object_documents_its_arguments(name):
    obj = PUBLIC[name]
    codes = ("PR01", "PR02", "GL08") if inspect.isfunction(obj) else ("GL08",)
    errors = [m for c, m in validate(name)["errors"] if c in codes]
    assert not errors, f"{name}: {errors}"
