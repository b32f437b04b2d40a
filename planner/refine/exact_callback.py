"""The exact objective as a casadi function: the fast evaluator behind a ``Callback``, with a
finite-difference gradient scored as one population."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from objectives import FastEvaluator, PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["ExactObjective"]

#: Relative finite-difference step: h_i = step · max(1, |x_i|).  The areas are exact to
#: about 1e-13 of f, so a central difference of this step is good to about 1e-7, and the
#: step is short enough to stay on one smooth piece of f almost everywhere.
DEFAULT_STEP = 1e-6


class ExactObjective:
    """f − η of a :class:`~objectives.PatrolObjective`, exact, as casadi sees it.

    Parameters
    ----------
    objective
        The objective; its sensing must be one :class:`~objectives.FastEvaluator`
        computes itself (omni).
    step
        Relative step of the central differences.

    Attributes
    ----------
    function
        A casadi ``Function`` (D,) -> scalar whose Jacobian is the central difference.
    evaluations
        Candidates scored so far (gradients count 2·D + 1).
    best
        ``(x, f)`` of the feasible candidate (η = 0) of lowest f scored since the last
        :meth:`reset`, f with η, inside the box (rotations aside); the gradients'
        neighbours count too.

    Notes
    -----
    η (the clearance penalty, a jump of 100 where a route leaves its margin) is left out:
    the refinement imposes the clearance as constraints instead, and the caller checks η
    on the result.  A gradient scores the point and its 2·D neighbours as one population,
    which costs about as much as five single candidates; the value at the point is kept,
    so that IPOPT's next request for f there is free.  Every scored candidate competes
    for :attr:`best`: IPOPT's filter does not force f down on every step, and the exact
    values are at hand anyway.
    """

    def __init__(self, objective: PatrolObjective, *, step: float = DEFAULT_STEP) -> None:
        if not FastEvaluator.supports_objective(objective):
            raise NotImplementedError("the exact refinement needs the fast evaluator (omni)")
        self.fast = FastEvaluator(objective)
        self.dimension = objective.dimension
        self.step = float(step)
        self.evaluations = 0
        self._cache: dict[bytes, tuple[float, np.ndarray | None]] = {}
        self.best: tuple[np.ndarray, float] | None = None
        # The box every variable but the rotations (which are periodic) must keep for a
        # candidate to become :attr:`best`: gradient neighbours may step just outside it.
        lo, hi = np.array(objective.bounds, dtype=float).T
        rot = np.arange(self.dimension) % VARIABLES_PER_ROBOT == 2
        self._lo = np.where(rot, -np.inf, lo)[:, None]
        self._hi = np.where(rot, np.inf, hi)[:, None]
        self._jac = _Jacobian(self)
        self.function = _Value(self)

    def reset(self, x: np.ndarray) -> float:
        """Forget :attr:`best` and score ``x`` (with η) as the new one; returns its f."""
        m = self.fast.metrics(np.asarray(x, dtype=float)[:, None])
        self.evaluations += 1
        f = float(m["f"][0])
        self.best = (np.array(x, dtype=float), f)
        return f

    def smooth_values(self, xs: np.ndarray) -> np.ndarray:
        """f − η of a population (D, S) -> (S,)."""
        self.evaluations += xs.shape[1]
        m = self.fast.metrics(xs)
        ok = ((m["eta"] == 0) & np.isfinite(m["f"])
              & np.all((xs >= self._lo) & (xs <= self._hi), axis=0))
        if ok.any():
            k = int(np.flatnonzero(ok)[np.argmin(m["f"][ok])])
            if self.best is None or m["f"][k] < self.best[1]:
                self.best = (xs[:, k].copy(), float(m["f"][k]))
        return m["f"] - m["eta"]

    def value(self, x: np.ndarray) -> float:
        key = x.tobytes()
        hit = self._cache.get(key)
        if hit is not None:
            return hit[0]
        f = float(self.smooth_values(x[:, None])[0])
        self._remember(key, f, None)
        return f

    def gradient(self, x: np.ndarray) -> np.ndarray:
        key = x.tobytes()
        hit = self._cache.get(key)
        if hit is not None and hit[1] is not None:
            return hit[1]
        h = self.step * np.maximum(1.0, np.abs(x))
        eye = np.diag(h)
        pts = np.concatenate([x[:, None], x[:, None] + eye, x[:, None] - eye], axis=1)
        vals = self.smooth_values(pts)
        d = self.dimension
        grad = (vals[1:d + 1] - vals[d + 1:]) / (2.0 * h)
        self._remember(key, float(vals[0]), grad)
        return grad

    def _remember(self, key: bytes, f: float, grad: np.ndarray | None) -> None:
        if len(self._cache) > 64:  # IPOPT asks again only for recent points
            self._cache.clear()
        self._cache[key] = (f, grad)


class _Value(ca.Callback):
    """x -> f − η, with :class:`_Jacobian` as its derivative."""

    def __init__(self, owner: ExactObjective) -> None:
        ca.Callback.__init__(self)
        self.owner = owner
        self.construct("exact_f", {})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.owner.dimension, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1, 1)

    def eval(self, arg: list[Any]) -> list[Any]:
        x = np.asarray(arg[0], dtype=float).ravel()
        return [self.owner.value(x)]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: list[str], onames: list[str],
                     opts: dict[str, Any]) -> ca.Function:
        return self.owner._jac


class _Jacobian(ca.Callback):
    """(x, f) -> ∂f/∂x (1 × D) by central differences."""

    def __init__(self, owner: ExactObjective) -> None:
        ca.Callback.__init__(self)
        self.owner = owner
        self.construct("exact_f_jac", {})

    def get_n_in(self) -> int:
        return 2

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.owner.dimension, 1) if i == 0 else ca.Sparsity.dense(1, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1, self.owner.dimension)

    def eval(self, arg: list[Any]) -> list[Any]:
        x = np.asarray(arg[0], dtype=float).ravel()
        return [ca.DM(self.owner.gradient(x)).T]
