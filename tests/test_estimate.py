"""Tests of localize.estimate: the estimate object and its JSON form."""

from __future__ import annotations

import json
import math

from localize import RobustSolver

from _lines import BOX, EXACT, line


def test_to_json_dict() -> None:
    e = RobustSolver().solve([line((0.0, 2.0), 0.0), line((5.0, 0.0), math.pi / 2),
                              line((0.0, 0.0), math.pi / 4 + 0.01)], BOX)
    d = e.to_json_dict("run1.csv")
    assert list(d) == ["log", "success", "x", "y", "lines_used", "covariance",
                       "error_ellipse_95", "cep50_m", "reason", "region", "region_area_m2",
                       "posterior"]
    # The solver alone computes no posterior: the region fields are null.
    assert d["region"] is None and d["region_area_m2"] is None and d["posterior"] is None
    assert d["log"] == "run1.csv" and d["success"] is True and d["lines_used"] == 3
    assert set(d["error_ellipse_95"]) == {"a_m", "b_m", "angle_deg"}
    assert len(d["covariance"]) == 2 and len(d["covariance"][0]) == 2
    back = json.loads(json.dumps(d))
    assert abs(back["x"] - e.x) <= EXACT and abs(back["cep50_m"] - e.cep50_m) <= EXACT
    fail = RobustSolver().solve([], BOX).to_json_dict("empty.csv")
    assert fail["success"] is False and fail["x"] is None and fail["covariance"] is None
    assert fail["error_ellipse_95"] is None and fail["cep50_m"] is None and fail["reason"]
    json.dumps(fail)
