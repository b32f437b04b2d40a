"""The front doors of planner and objectives: every name in __all__, one DEFAULT_WEIGHTS."""

from __future__ import annotations

import subprocess
import sys

import pytest

import objectives
import planner
from planner import design as design_module_or_function
from planner.design import DEFAULT_WEIGHTS


@pytest.mark.parametrize("package", [planner, objectives], ids=["planner", "objectives"])
def test_every_name_in_all_is_there(package):
    assert len(set(package.__all__)) == len(package.__all__)
    for name in package.__all__:
        assert getattr(package, name) is not None, name


def test_one_default_weights_tuple():
    assert planner.DEFAULT_WEIGHTS is DEFAULT_WEIGHTS
    assert isinstance(DEFAULT_WEIGHTS, tuple) and len(DEFAULT_WEIGHTS) == 4
    assert DEFAULT_WEIGHTS == pytest.approx((2.0, 1.0, 1.0, 0.25), abs=0)


def test_design_is_the_function():
    assert callable(design_module_or_function)
    assert design_module_or_function.__name__ == "design"


@pytest.mark.slow
def test_matplotlib_and_casadi_load_on_first_use():
    code = ("import sys, planner; heavy = {'matplotlib', 'casadi'} & set(sys.modules); "
            "assert not heavy, heavy; planner.draw_plan; planner.refine_casadi; "
            "assert {'matplotlib', 'casadi'} <= set(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)
