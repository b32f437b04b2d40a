"""Patrol design: the global search, the optional casadi refinement, and the resulting plan."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import shapely

from geometry import Map, Sensing
from geometry.errors import InputError, describe
from geometry.sensing import MIN_EDGE_LENGTH, SHAPE_SIDES
from geometry.shapes import circumradius
from objectives import PatrolObjective

from .plan import Plan
from .search import Progress, SearchResult, search_de

__all__ = ["DEFAULT_WEIGHTS", "DesignOptions", "DesignResult", "check_fits", "default_init",
           "default_maxiter", "design",
           "fits_map"]


#: plan-routes' default weights w1..w4 of ``f = −w1·α + w2·β − w3·γ − w4·δ + η``.
DEFAULT_WEIGHTS = (2.0, 1.0, 1.0, 0.25)


def default_maxiter(sensing: Sensing) -> int:
    """Generations that keep a 4-robot plan within about a minute on 2 cores.

    Omni candidates are scored by the fast exact evaluator (~0.15-0.3 ms each), so 2000
    generations of 64 fit; directional ones still go through the GEOS reference
    (~150 ms each), so only a handful of generations do.
    """
    return 2000 if sensing.antenna == "omni" else 3


def default_init(sensing: Sensing) -> str:
    """The search's start population: inside the map for directional plans, whose few
    generations cannot walk a start from outside it back in (at 3 generations the
    directional tri×4 protocol plan stayed infeasible, η ≈ 100); scipy's Latin hypercube
    for omni, whose 2000 generations do."""
    return "latinhypercube" if sensing.antenna == "omni" else "feasible"


@dataclass(frozen=True)
class DesignOptions:
    """Search knobs (scipy-style names)."""

    seed: int = 0
    maxiter: int | None = None
    popsize: int = 64
    #: Start population (:data:`planner.search.INITS`); None: :func:`default_init`.
    init: str | None = None
    workers: int = 1
    refine: str = "casadi"
    #: Sobol points and IPOPT iterations of the casadi refinement (refine_casadi's
    #: defaults); studies lower them to keep their tests cheap.
    refine_points: int = 1500
    refine_maxiter: int = 60

    def __post_init__(self) -> None:
        if self.refine not in ("none", "casadi"):
            raise InputError("--refine", "", "none or casadi", describe(self.refine))
        for name, low in (("refine_points", 1), ("refine_maxiter", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InputError(name, "", f"an integer >= {low}", describe(v))


@dataclass(frozen=True)
class DesignResult:
    """The plan and what produced it.

    ``search_plan`` is the plan of the global search alone (before any refinement), as
    ``design`` with ``refine="none"`` would give it; with ``refine="none"`` it is ``plan``.
    It lets a study compare DE against DE + casadi from one search instead of two.
    """

    plan: Plan
    search: SearchResult
    f_search: float
    f_final: float
    refine_status: str
    refine_improved: bool
    search_plan: Plan | None = None

    def summary(self) -> str:
        text = (f"search: {self.search.nit} generations, {self.search.nfev} candidates; "
                f"{self.search.message}; exact f after search {self.f_search:.6f}")
        if self.refine_status != "not run":
            text += (f"; casadi: {self.refine_status}, exact f {self.f_final:.6f} "
                     f"({'kept' if self.refine_improved else 'not better, search result kept'})")
        return text


def fits_map(shape: str, world: Map, sensing: Sensing, clearance: float) -> tuple[bool, float]:
    """Whether a patrol of this shape at the minimum edge length fits in free space.

    Sufficient test: the free space, eroded by the patrol's circumradius plus the
    clearance, is not empty (rotation is free, so a patrol fits wherever its
    circumscribed disc does).  Returns (fits, radius needed).
    """
    need = float(circumradius(SHAPE_SIDES[shape], MIN_EDGE_LENGTH)) + clearance
    core = shapely.buffer(world.free, -need, quad_segs=8)
    return (not core.is_empty), need


def check_fits(shapes: Sequence[str], world: Map, sensing: Sensing, clearance: float, *,
               map_name: str) -> None:
    """Raise unless every shape fits the map at the minimum edge length (:func:`fits_map`).

    Raises
    ------
    InputError
        Naming ``--shapes``, the item, the free disc it needs and ``map_name``.
    """
    for k, shape in enumerate(shapes):
        ok, need = fits_map(shape, world, sensing, clearance)
        if not ok:
            raise InputError("--shapes", f"item {k + 1} ({shape})",
                             f"a shape that fits the map at the minimum edge length "
                             f"(it needs a free disc of radius {need:.2f} m)",
                             f"none in {map_name}")


def design(world: Map, shapes: Sequence[str], sensing: Sensing,
           weights: Sequence[float], *, clearance: float = 0.5,
           options: DesignOptions = DesignOptions(),
           callback: Callable[[Progress], bool | None] | None = None) -> DesignResult:
    """Design the patrols of a swarm.

    Differential evolution searches the whole box; with ``options.refine == "casadi"``
    a smooth local problem is solved from its result, and the refined plan is kept only
    if the exact objective improves.

    Returns
    -------
    DesignResult
        The plan (with exact metrics) and the search record.
    """
    objective = PatrolObjective(world, tuple(shapes), sensing, tuple(weights), clearance)
    maxiter = options.maxiter if options.maxiter is not None else default_maxiter(sensing)
    init = options.init if options.init is not None else default_init(sensing)
    found = search_de(objective, seed=options.seed, maxiter=maxiter, popsize=options.popsize,
                      workers=options.workers, init=init, callback=callback)
    x = found.x
    m_search = objective.metrics(x)
    status, improved, m_final = "not run", False, m_search
    if options.refine == "casadi":
        from .refine import refine_casadi  # noqa: PLC0415 - casadi only when asked for

        refined = refine_casadi(objective, x, seed=options.seed, n_points=options.refine_points,
                                max_iter=options.refine_maxiter)
        status, improved = refined.status, bool(refined.improved)
        if improved:
            x = refined.x
            m_final = objective.metrics(x)
    if not (m_final.f <= m_search.f):
        raise RuntimeError("refinement returned a worse exact objective")
    record = {
        "method": "de",
        "popsize": options.popsize,
        "maxiter": maxiter,
        "init": init,
        "generations": found.nit,
        "candidates": found.nfev,
        "stop": found.message,
        "f_search": round(m_search.f, 9),
        "refine_status": "not run",
        "refine_improved": False,
        "f_final": round(m_search.f, 9),
    }
    weights = tuple(float(w) for w in weights)
    search_plan = Plan.from_patrols(world, sensing, weights, m_search,
                                    objective.decode(found.x), seed=options.seed,
                                    search=record)
    plan = search_plan
    if options.refine == "casadi":
        record = {**record, "method": "de+casadi", "refine_status": status,
                  "refine_improved": improved, "f_final": round(m_final.f, 9),
                  "refine_points": options.refine_points,
                  "refine_maxiter": options.refine_maxiter}
        plan = Plan.from_patrols(world, sensing, weights, m_final, objective.decode(x),
                                 seed=options.seed, search=record)
    return DesignResult(plan, found, m_search.f, m_final.f, status, improved, search_plan)
