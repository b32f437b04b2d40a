"""objectives.fast.classes: direction classes and the triangulability tables."""

from __future__ import annotations

import numpy as np
import pytest
from _fast_cases import assert_matches, feasible_candidates, objective_for, random_candidates

from geometry import InputError, Sensing
from objectives.fast import FastEvaluator
from objectives.fast import classes as classes_module
from objectives.fast.classes import MAX_RECTS, DirectionClasses

def test_table_free_paths_agree(monkeypatch):
    # Layouts with many direction classes test triangulability class by class instead of
    # through a per-candidate table; both must give the same areas.
    obj = objective_for()
    x = random_candidates(obj, 8, seed=14)
    expected = FastEvaluator(obj).areas(x)
    monkeypatch.setattr(classes_module, "_MAX_LUT_CLASSES", 0)
    fast = FastEvaluator(obj)
    fast.classes._e_lut = None
    fast.classes._e_bits_table = None
    got = fast.areas(x)
    for key in ("T_M", "U_M", "U", "E"):
        assert np.allclose(got[key], expected[key], rtol=0, atol=1e-9)


def test_five_triangles_match_reference():
    obj = objective_for(shapes=("tri",) * 5)                # 15 direction classes
    x = np.concatenate([random_candidates(obj, 3, seed=15), feasible_candidates(obj, 2, seed=16)], axis=1)
    assert_matches(obj, x)


@pytest.mark.parametrize("theta_min", [0.1, 1.2])
def test_other_independence_angles(theta_min):
    # Above 60° a triangle's or hexagon's own lines are no longer independent.
    obj = objective_for(sensing=Sensing.default("omni", theta_min=theta_min))
    x = np.concatenate([random_candidates(obj, 6, seed=19), feasible_candidates(obj, 3, seed=20)], axis=1)
    assert_matches(obj, x)


@pytest.mark.parametrize("shape, sides, classes", [("tri", 3, 3), ("sq", 4, 2), ("hex", 6, 3)])
def test_parallel_edges_share_a_class(shape, sides, classes):
    # A square's opposite edges, and a hexagon's, give parallel lines: one class each pair.
    layout = DirectionClasses([sides, 3], theta_min=Sensing.default("omni").theta_min)
    assert layout.n_rects == sides + 3
    assert layout.n_classes == classes + 3
    own = layout.rect_class[:sides]
    assert sorted(set(own.tolist())) == list(range(classes))
    assert np.array_equal(own, np.arange(sides) % classes)


def test_class_masks_and_robot_bits():
    omni = Sensing.default("omni")
    layout = DirectionClasses([4, 3], theta_min=omni.theta_min)
    # Rectangles 0 and 2 (the square's opposite edges) fold to class 0 alone.
    assert layout.of_rects(np.array([0b101], dtype=np.int64)).tolist() == [0b1]
    # Two of the square's classes make its own E; one class of each robot makes none.
    both = layout.of_rects(np.array([0b11, 0b10001], dtype=np.int64))
    assert layout.e_bits(both).tolist() == [0b01, 0]


def test_too_many_edges_is_an_input_error():
    with pytest.raises(InputError, match="shapes"):
        DirectionClasses([6] * (MAX_RECTS // 6 + 1), theta_min=0.5)
