"""``model.studies``: its public names resolve lazily to the study modules, and importing it stays light."""

import importlib
import subprocess
import sys

import pytest

import model.studies as studies

STUDY_MODULES = ("surface", "thrust", "sensitivity", "monte_carlo_study", "mission", "report", "reach", "sweep")


def test_importing_the_package_imports_nothing_heavy():
    heavy = ("numpy", "pandas", "scipy", "plotly", "numba", "model.flight", "model.planning", "model.studies.common")
    code = ("import sys, model.studies; "
            f"print(','.join(m for m in {heavy!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


@pytest.mark.parametrize("module", STUDY_MODULES)
def test_every_public_name_of_a_study_module_is_the_same_object_from_the_package(module):
    mod = importlib.import_module(f"model.studies.{module}")
    assert mod.__all__
    for name in mod.__all__:
        assert name in studies.__all__
        assert getattr(studies, name) is getattr(mod, name)


def test_a_function_named_like_a_module_is_the_function():
    importlib.import_module("model.studies.monte_carlo_study")
    from model.studies import monte_carlo, thrust

    assert callable(monte_carlo) and monte_carlo.__module__ == "model.studies.monte_carlo_study"
    assert thrust.__name__ == "model.studies.thrust"  # a submodule, not a public name


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="no_such_study"):
        studies.no_such_study  # noqa: B018
    assert set(studies.__all__) <= set(dir(studies))
