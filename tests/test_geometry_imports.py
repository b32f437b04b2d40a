"""The geometry front door: what it exports, and that importing it stays light."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

import geometry

ROOT = Path(__file__).resolve().parents[1]

#: Loaded only by the readers, conversions and drawings that need them.
HEAVY = ("pydantic", "PIL", "pymap3d", "matplotlib")
#: The package and its subpackages, and the plan reader that localize imports.
MODULES = ["geometry", "geometry.maps", "geometry.observations", "geometry.planfile"]


@pytest.mark.parametrize("module", MODULES)
def test_import_does_not_load_heavy_dependencies(module: str) -> None:
    code = (f"import {module}, sys; "
            f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [], f"import {module} loaded {proc.stdout.split()}"


@pytest.mark.parametrize("name", ["geometry", "geometry.maps", "geometry.observations"])
def test_front_door_names_exist(name: str) -> None:
    # import_module, not attribute access: geometry.observations is also the function.
    package = importlib.import_module(name)
    missing = [n for n in package.__all__ if not hasattr(package, n)]
    assert missing == []
    assert len(set(package.__all__)) == len(package.__all__)


def test_front_door_keeps_the_names_other_packages_use() -> None:
    assert {"PAPER_MAP", "GeoOrigin", "Map", "load_map", "map_from_polygons", "map_to_geodetic",
            "geodetic_to_map", "load_native_yaml", "load_ros_map", "load_geojson",
            "write_geojson"} <= set(importlib.import_module("geometry.maps").__all__)
    assert {"Sensing", "Patrol", "coverage", "observations", "load_map", "map_from_polygons",
            "PAPER_MAP", "parse_shapes", "load_plan", "PlanFile"} <= set(geometry.__all__)
    assert geometry.PAPER_MAP.is_file()
