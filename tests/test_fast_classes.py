"""objectives.fast.classes: direction classes and the triangulability tables."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from _fast_cases import assert_matches, feasible_candidates, objective_for, random_candidates

from geometry import InputError, Sensing
from objectives.fast import FastEvaluator
from objectives.fast import classes as classes_module
from objectives.fast.classes import MAX_CLASSES, DirectionClasses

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
    assert layout.of_rects(np.array([[0b101]], dtype=np.int64)).tolist() == [0b1]
    # Two of the square's classes make its own E; one class of each robot makes none.
    both = layout.of_rects(np.array([[0b11, 0b10001]], dtype=np.int64))   # (words, masks)
    assert layout.e_bits(both).tolist() == [0b01, 0]


def test_too_many_classes_is_an_input_error():
    DirectionClasses([6] * 21, theta_min=0.5)               # 126 edges, 63 classes: fine
    with pytest.raises(InputError, match="direction classes"):
        DirectionClasses([3] * (MAX_CLASSES // 3 + 1), theta_min=0.5)


# Sixteen robots of the default mix: 64 rectangles (two mask words), 44 classes, so the
# byte tables of triangulability and the windowed E tables are the paths taken.
_SIXTEEN = DirectionClasses([3, 3, 4, 6] * 4, theta_min=Sensing.default("omni").theta_min)


@settings(max_examples=40, deadline=None)
@given(headings=st.lists(st.floats(0.0, 2 * np.pi), min_size=16, max_size=16),
       sets=st.lists(st.integers(0, (1 << 44) - 1), min_size=1, max_size=12))
def test_table_folds_equal_the_definitions(headings, sets):
    layout = _SIXTEEN
    assert layout.masks.words == 2 and layout.n_classes == 44
    # Each robot's edges turn by 2π/n from its heading, as a patrol's do.
    h = np.concatenate([hd + 2 * np.pi * np.arange(n) / n
                        for hd, n in zip(headings, layout.sides)])[None, :]
    direction = (np.cos(h), np.sin(h))
    partners = layout.partners(direction)[0]
    cls = np.array(sets, dtype=np.int64)
    got_t = layout.t_reach(cls, layout.reach_tables(direction), np.zeros(len(cls), dtype=np.int64))
    got_e = layout.e_bits(cls)
    for k, c in enumerate(sets):
        members = [b for b in range(layout.n_classes) if (c >> b) & 1]
        t = any((partners[i] >> j) & 1 for i in members for j in members)
        e = 0
        for i in members:
            for j in members:
                same = layout.class_robot[i] == layout.class_robot[j]
                if i < j and same and layout._within[i, j]:
                    e |= 1 << int(layout.class_robot[i])
        assert bool(got_t[k]) == t
        assert int(got_e[k]) == e


def test_rectangle_masks_fold_across_words():
    layout = _SIXTEEN
    masks = layout.masks.zeros(3)
    rects = [[0, 62], [63], [55, 57, 63]]        # 62 ends word 0; 63 (the last hexagon's
    for k, members in enumerate(rects):          # last edge) is word 1's first bit
        for j in members:
            masks[:, k] |= layout.masks.rect_bits[:, j]
    expected = [sum(1 << int(c) for c in {int(layout.rect_class[j]) for j in m}) for m in rects]
    assert layout.of_rects(masks).tolist() == expected
