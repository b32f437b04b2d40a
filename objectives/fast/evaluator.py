"""The fast evaluator's facade: exact metrics and f of whole populations (omni sensing)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from geometry.errors import InputError
from geometry.sensing import SHAPE_SIDES

from ..metrics import _phase_harmonic
from ..objective import PatrolObjective, population_vertices
from .arrangement import Arrangement, rectangles
from .boundary import FreeBoundary
from .classes import DirectionClasses
from .eta import RoutePenalty

__all__ = ["FastEvaluator"]

#: The metric names :meth:`FastEvaluator.metrics` returns, each an (S,) array.
METRIC_KEYS = ("alpha", "beta", "gamma", "delta", "eta", "tau", "f")


class FastEvaluator:
    """Exact metrics and f of a :class:`PatrolObjective` for whole populations.

    Parameters
    ----------
    objective
        The objective to reproduce (map, shapes, sensing, weights, clearance).
    chunk
        Candidates processed together; bounds the memory (a few MB per 64 candidates).

    Notes
    -----
    The reference evaluator builds E_r and T from pairwise GEOS overlays, some
    milliseconds per candidate.  This one computes the same areas exactly with Green's
    theorem, in numpy, for a whole population at once: the areas of T, E_r and ∪E_r from
    the arrangement of the observation rectangles and ∂M
    (:class:`~objectives.fast.arrangement.Arrangement`), η from the routes grown as GEOS
    grows them (:class:`~objectives.fast.eta.RoutePenalty`), δ in closed form.  The
    values agree with the reference to rounding (the tests hold them to 1e-7).

    Any swarm size up to 63 direction classes (a triangle or hexagon has 3, a square 2:
    21 hexagons, 31 squares) is computed; the sets of rectangles are bit masks of
    ``ceil((edges + 1) / 63)`` int64 words (:class:`~objectives.fast.masks.RectMasks`),
    so 16 robots of the default mix (64 edges) take two words.  More classes raise
    :class:`~geometry.errors.InputError` (field ``shapes``).

    ``supports`` is True for omni sensing.  Directional sensing (parallelograms, turn
    sectors with point-dependent lines) is not implemented: :meth:`areas` raises, and
    :meth:`metrics` and ``__call__`` fall back to the reference evaluator candidate by
    candidate.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    >>> objective = PatrolObjective(world, ("sq",), Sensing.default("omni"),
    ...                             (2.0, 1.0, 1.0, 0.25))
    >>> fast = FastEvaluator(objective)
    >>> x = np.array([20.0, 15.0, 0.0, 4.0])
    >>> bool(abs(fast(x) - objective(x)) < 1e-9)
    True
    """

    def __init__(self, objective: PatrolObjective, *, chunk: int = 64) -> None:
        self.objective = objective
        self.chunk = max(1, int(chunk))
        sensing = objective.sensing
        self._supports = sensing.antenna == "omni"
        self.shapes = tuple(objective.shapes)
        self.n_robots = len(self.shapes)
        self.sides = [SHAPE_SIDES[s] for s in self.shapes]
        self.range_m = float(sensing.range_m)
        self.theta_min = float(sensing.theta_min)
        self.weights = tuple(float(w) for w in objective.weights)
        self.clearance = float(objective.clearance)
        self.dimension = objective.dimension
        world = objective.world
        self.area_m = float(world.area)
        self.harmonic = _phase_harmonic(list(self.shapes)) if self.n_robots >= 2 else 0
        x0, y0, x1, y1 = world.bounds
        scale = max(x1 - x0, y1 - y0, self.range_m, 1.0)
        # Distances below tol count as coincidence (collinear overlap, point on a line).
        self.tol = 1e-9 * scale
        self.boundary = FreeBoundary(world.free, self.tol)
        self.classes = DirectionClasses(self.sides, self.theta_min)
        self.arrangement = Arrangement(self.classes, self.boundary, self.range_m, self.tol)
        self.penalty = RoutePenalty(objective, self.sides, self.boundary, self.tol)

    @property
    def supports(self) -> bool:
        """True when the areas are computed here (omni sensing)."""
        return self._supports

    @classmethod
    def supports_objective(cls, objective: PatrolObjective) -> bool:
        """Whether :class:`FastEvaluator` computes ``objective`` itself (omni sensing)."""
        return objective.sensing.antenna == "omni"

    # ------------------------------------------------------------------ candidates

    def _check(self, x: Sequence[float] | np.ndarray) -> tuple[np.ndarray, bool]:
        x = np.asarray(x, dtype=float)
        single = x.ndim == 1
        if single:
            x = x[:, None]
        if x.ndim != 2 or x.shape[0] != self.dimension:
            raise InputError("FastEvaluator", "x",
                             f"shape ({self.dimension},) or ({self.dimension}, S)",
                             f"shape {np.shape(x)}")
        return x, single

    def _patrols(self, x: np.ndarray) -> list[np.ndarray]:
        """Vertices (S, n, 2) per robot (:func:`~objectives.objective.population_vertices`)."""
        return population_vertices(self.sides, x)

    # ------------------------------------------------------------------ areas

    def areas(self, x: Sequence[float] | np.ndarray) -> dict[str, np.ndarray]:
        """Exact areas per candidate: 'T_M' = |T ∩ M|, 'U_M' = |∪E ∩ M|, 'U' = |∪E|,
        'E' = |E_r| (S, R)."""
        if not self._supports:
            raise NotImplementedError("FastEvaluator computes omni sensing only")
        x, _ = self._check(x)
        parts = [self._areas_chunk(x[:, k:k + self.chunk])
                 for k in range(0, x.shape[1], self.chunk)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def _areas_chunk(self, x: np.ndarray, verts: list[np.ndarray] | None = None
                     ) -> dict[str, np.ndarray]:
        verts = self._patrols(x) if verts is None else verts
        heading, corners = rectangles(verts, self.range_m)
        return self.arrangement.areas(heading, corners)

    # ------------------------------------------------------------------ metrics

    def metrics(self, x: Sequence[float] | np.ndarray) -> dict[str, np.ndarray]:
        """α, β, γ, δ, η, τ and f per candidate, each (S,), as the reference computes them."""
        x, _ = self._check(x)
        if not self._supports:
            rows = [self.objective.metrics(x[:, k]).as_dict() for k in range(x.shape[1])]
            return {key: np.array([row[key] for row in rows]) for key in METRIC_KEYS}
        parts = [self._metrics_chunk(x[:, k:k + self.chunk])
                 for k in range(0, x.shape[1], self.chunk)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def __call__(self, x: Sequence[float] | np.ndarray) -> float | np.ndarray:
        """f of one vector (D,) -> float, or of a population (D, S) -> (S,)."""
        x, single = self._check(x)
        f = self.metrics(x)["f"]
        return float(f[0]) if single else f

    def _metrics_chunk(self, x: np.ndarray) -> dict[str, np.ndarray]:
        verts = self._patrols(x)
        a = self._areas_chunk(x, verts)
        m_area = self.area_m
        alpha = a["U_M"] / m_area
        tau = a["T_M"] / m_area
        total = a["E"].sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            beta = np.where(total > 0, 1.0 - a["U"] / np.where(total > 0, total, 1.0), 0.0)
        gamma = np.maximum(tau - alpha, 0.0)
        delta = self._delta(x, verts)
        eta = self.penalty(x, verts)
        w1, w2, w3, w4 = self.weights
        # As objectives.metrics.metrics: f takes β before it is clipped at 0.
        f = -w1 * alpha + w2 * beta - w3 * gamma - w4 * delta + eta
        return {"alpha": alpha, "beta": np.maximum(beta, 0.0), "gamma": gamma, "delta": delta,
                "eta": eta, "tau": tau, "f": f}

    def _delta(self, x: np.ndarray, verts: list[np.ndarray] | None = None) -> np.ndarray:
        """δ of objectives.metrics.direction_diversity, vectorised (omni lines)."""
        S = x.shape[1]
        if self.n_robots < 2:
            return np.zeros(S)
        phases = []
        for v in (self._patrols(x) if verts is None else verts):
            h0 = np.arctan2(v[:, 1, 1] - v[:, 0, 1], v[:, 1, 0] - v[:, 0, 0])
            phases.append(np.mod(h0 + np.pi / 2, np.pi))
        stacked = np.stack(phases, axis=1)
        resultant = np.abs(np.mean(np.exp(1j * self.harmonic * stacked), axis=1))
        return np.clip(1.0 - resultant, 0.0, 1.0)
