"""Documentation as tests: every module's doctest examples run, every public name has a docstring."""

import doctest
import importlib
import inspect
import pkgutil

import pytest

import gearsym

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(gearsym.__path__, prefix="gearsym.")
    if not m.name.endswith("__main__")
)


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"


def _public(mod):
    for name, obj in vars(mod).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield name, obj


@pytest.mark.parametrize("name", MODULES)
def test_public_names_have_docstrings(name):
    mod = importlib.import_module(name)
    assert (mod.__doc__ or "").strip(), f"module {name} has no docstring"
    missing = [n for n, obj in _public(mod) if not (obj.__doc__ or "").strip()]
    # the CLI modules' register/run hooks are documented by their module docstring
    if name.startswith("gearsym.cli."):
        missing = [n for n in missing if n not in ("register", "run")]
    assert not missing, f"{name}: no docstring on {missing}"
