"""Patrol design: the global search, the optional casadi refinement, and the resulting plan.

:func:`design` is the planner's facade; :class:`DesignOptions` holds its knobs and
:class:`DesignResult` what it found.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from geometry import InputError, Map, Sensing
from geometry.errors import describe
from geometry.sensing import MIN_EDGE_LENGTH, SHAPE_SIDES
from geometry.shapes import circumradius
from objectives import PatrolObjective

from .plan import Plan
from .search import Progress, SearchResult, search_de

__all__ = ["DEFAULT_WEIGHTS", "REFINEMENTS", "DesignOptions", "DesignResult", "check_fits",
           "constraints_record", "default_init", "default_maxiter", "design", "fits_map",
           "separation_for"]


#: The default weights w1..w4 of ``f = −w1·α + w2·β − w3·γ − w4·δ + η`` (plan-routes'
#: ``--weights``).  α counts twice: a robot that triangulates alone does not depend on
#: the others being heard; δ only breaks ties between layouts of similar coverage.
DEFAULT_WEIGHTS: tuple[float, float, float, float] = (2.0, 1.0, 1.0, 0.25)


def default_maxiter(sensing: Sensing) -> int:
    """Generations of DE by default: 2000 for omni sensing, 3 for directional.

    The budget keeps a 4-robot plan within about a minute on two cores: omni candidates
    are scored by the fast exact evaluator (:class:`objectives.FastEvaluator`), so 2000
    generations of 64 fit; directional ones go through the GEOS reference, which is some
    hundreds of times slower, so only a handful of generations do.

    Examples
    --------
    >>> default_maxiter(Sensing.default("omni")), default_maxiter(Sensing.default("directional"))
    (2000, 3)
    """
    return 2000 if sensing.antenna == "omni" else 3


def default_init(sensing: Sensing) -> str:
    """The search's start population by default (:data:`planner.search.INITS`).

    Inside the map (``"feasible"``) for directional plans, whose few generations cannot
    walk a start from outside the map back in; scipy's Latin hypercube for omni plans,
    whose 2000 generations do.
    """
    return "latinhypercube" if sensing.antenna == "omni" else "feasible"


#: The refinements :class:`DesignOptions` knows: none, IPOPT on a smooth surrogate of f
#: (``casadi``, any sensing), IPOPT on the exact f from DE's elites (``exact``, omni).
REFINEMENTS = ("none", "casadi", "exact")


@dataclass(frozen=True)
class DesignOptions:
    """The knobs of :func:`design` (scipy-style names).

    Attributes
    ----------
    seed
        Seed of the search (and of the refinement's Sobol points).
    maxiter
        Most generations of DE; None: :func:`default_maxiter`.
    popsize
        Candidates per generation (rounded up to a multiple of the dimension).
    init
        Start population (:data:`planner.search.INITS`); None: :func:`default_init`.
    workers
        Processes that score each generation; the plan does not depend on it.
    refine
        ``"casadi"`` (polish the search result with IPOPT on a smooth surrogate of f),
        ``"exact"`` (IPOPT on the exact f, omni only:
        :func:`~planner.refine.refine_exact`) or ``"none"``.
    refine_points, refine_maxiter
        Sobol points and IPOPT iterations of the casadi refinement (refine_casadi's
        defaults); studies lower them to keep their tests cheap.  The exact refinement
        uses ``refine_maxiter`` as its iterations per trust-box round.
    refine_elites
        Starts of the exact refinement: DE's best and up to this many minus one distinct
        feasible members of its last population.
    refine_polish
        Candidates the exact refinement's Nelder-Mead polish may score (0: none).
    record_seconds
        Whether the plan's ``search`` record carries ``seconds``, the search's wall time.
        Off by default: wall time is not reproducible, and the plans of studies (the
        paper study's are committed and compared byte for byte) must be.  ``plan-routes``
        turns it on.

    Raises
    ------
    InputError
        Naming ``DesignOptions`` and the keyword, for an unknown ``refine`` or a bad
        refinement budget.

    Examples
    --------
    >>> DesignOptions(seed=3, refine="none").popsize
    64
    >>> DesignOptions(refine="x")
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: DesignOptions: refine: expected none or casadi or exact, found 'x'
    """

    seed: int = 0
    maxiter: int | None = None
    popsize: int = 64
    init: str | None = None
    workers: int = 1
    refine: str = "casadi"
    refine_points: int = 1500
    refine_maxiter: int = 60
    refine_elites: int = 4
    refine_polish: int = 0
    record_seconds: bool = False

    def __post_init__(self) -> None:
        if self.refine not in REFINEMENTS:
            raise InputError("DesignOptions", "refine", " or ".join(REFINEMENTS),
                             describe(self.refine))
        for name, low in (("refine_points", 1), ("refine_maxiter", 0), ("refine_elites", 1),
                          ("refine_polish", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InputError("DesignOptions", name, f"an integer >= {low}", describe(v))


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
        """What the design did, in words: one line for the search, one for the refinement.

        ``plan.yaml`` keeps the solvers' own status words (``search.stop``,
        ``search.refine_status``); this summary says what they mean for the plan.
        """
        lines = [f"search: {self.search.reason or self.search.message} "
                 f"({self.search.nfev} candidates scored), exact f {self.f_search:.6f}"]
        if self.refine_status != "not run":
            if self.refine_improved:
                lines.append(f"refinement: improved f from {self.f_search:.6f} "
                             f"to {self.f_final:.6f}")
            else:
                lines.append("refinement: no better plan found, search result kept")
        return "\n".join(lines)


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
        Naming ``check_fits`` and ``shapes``, the item, the free disc it needs and
        ``map_name``.
    """
    for k, shape in enumerate(shapes):
        ok, need = fits_map(shape, world, sensing, clearance)
        if not ok:
            raise InputError("check_fits", "shapes",
                             f"shapes that fit the map at the minimum edge length (item "
                             f"{k + 1}, {shape}, needs a free disc of radius {need:.2f} m)",
                             f"none in {map_name}")


def separation_for(clearance: float, separation: float | None) -> float:
    """The separation between robots' routes: ``separation``, or 2 × clearance for None.

    Examples
    --------
    >>> separation_for(0.5, None), separation_for(0.5, 0.0)
    (1.0, 0.0)
    """
    return 2.0 * float(clearance) if separation is None else float(separation)


def constraints_record(clearance: float, separation: float, clearance_rule: str
                       ) -> dict[str, object] | None:
    """``plan.yaml``'s ``constraints`` block; None (no block) for the paper's rule, the
    polygonal buffer without separation, so that the paper study's files stay as they were."""
    if clearance_rule == "buffer" and separation == 0:
        return None
    return {"clearance_m": round(float(clearance), 6), "separation_m": round(float(separation), 6),
            "clearance_rule": clearance_rule}


def design(world: Map, shapes: Sequence[str], sensing: Sensing,
           weights: Sequence[float], *, clearance: float = 0.5,
           separation: float | None = None, clearance_rule: str = "exact",
           options: DesignOptions = DesignOptions(),
           callback: Callable[[Progress], bool | None] | None = None) -> DesignResult:
    """Design the patrols of a swarm.

    Parameters
    ----------
    world
        The map.
    shapes
        One patrol shape per robot: ``"tri"``, ``"sq"`` or ``"hex"``.
    sensing
        The receiver model.
    weights
        w1..w4 of f (:data:`DEFAULT_WEIGHTS` is plan-routes' default).
    clearance
        Robot clearance from walls and obstacles, metres.
    separation
        Distance the routes of different robots keep from each other, metres; None:
        2 × clearance; 0 lets them cross (the paper's rule, ``--allow-crossing``).
    clearance_rule
        ``"exact"`` (every route's distance to ∂M at least the clearance) or
        ``"buffer"`` (the paper's: the route grown by a polygonal buffer lies in M); see
        :func:`objectives.metrics.route_penalty`.  The paper study passes ``"buffer"``
        and ``separation=0``.
    options
        Search and refinement knobs.
    callback
        Called after each generation with a :class:`~planner.search.Progress`; return
        True to stop the search.

    Returns
    -------
    DesignResult
        The plan (with exact metrics), the search-only plan and the search record.

    Notes
    -----
    Minimises ``f = −w1·α + w2·β − w3·γ − w4·δ + η`` (:class:`objectives.PatrolObjective`)
    over each robot's centroid, rotation and edge length.  Differential evolution
    (:func:`~planner.search.search_de`) searches the whole box; with
    ``options.refine == "casadi"`` a smooth local problem is solved from its result
    (:func:`~planner.refine.refine_casadi`), with ``"exact"`` IPOPT descends the exact f
    from DE's best and distinct elites (:func:`~planner.refine.refine_exact`, omni); the
    refined plan is kept only if the exact objective improves.  The same inputs and seed
    give the same plan, whatever ``options.workers`` is.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]])
    >>> result = design(world, ["sq"], Sensing.default("omni"), DEFAULT_WEIGHTS,
    ...                 options=DesignOptions(maxiter=2, popsize=8, refine="none"))
    >>> [robot.patrol.shape for robot in result.plan.robots], result.search.nit
    (['sq'], 2)
    >>> print(result.summary())  # doctest: +ELLIPSIS
    search: DE ran its 2 generations (24 candidates scored), exact f ...
    """
    if options.refine == "exact" and sensing.antenna != "omni":
        raise InputError("DesignOptions", "refine", "casadi or none with directional "
                         "sensing (exact needs the fast evaluator, omni)", "exact")
    separation = separation_for(clearance, separation)
    objective = PatrolObjective(world, tuple(shapes), sensing, tuple(weights), clearance,
                                separation, clearance_rule)
    maxiter = options.maxiter if options.maxiter is not None else default_maxiter(sensing)
    init = options.init if options.init is not None else default_init(sensing)
    found = search_de(objective, seed=options.seed, maxiter=maxiter, popsize=options.popsize,
                      workers=options.workers, init=init, callback=callback)
    m_search = objective.metrics(found.x)
    x, status, improved = _refine(objective, found, options)
    m_final = objective.metrics(x) if improved else m_search
    if not (m_final.f <= m_search.f):
        raise RuntimeError("refinement returned a worse exact objective")
    record = search_record(options, maxiter, init, found, m_search.f)
    weights = tuple(float(w) for w in weights)
    rules = constraints_record(clearance, separation, clearance_rule)
    search_plan = Plan.from_patrols(world, sensing, weights, m_search,
                                    objective.decode(found.x), seed=options.seed,
                                    search=record, constraints=rules)
    plan = search_plan
    if options.refine != "none":
        budget = ({"refine_points": options.refine_points} if options.refine == "casadi"
                  else {"refine_elites": options.refine_elites,
                        "refine_polish": options.refine_polish})
        record = {**record, "method": f"de+{options.refine}", "refine_status": status,
                  "refine_improved": improved, "f_final": round(m_final.f, 9),
                  **budget, "refine_maxiter": options.refine_maxiter}
        plan = Plan.from_patrols(world, sensing, weights, m_final, objective.decode(x),
                                 seed=options.seed, search=record, constraints=rules)
    return DesignResult(plan, found, m_search.f, m_final.f, status, improved, search_plan)


def _refine(objective: PatrolObjective, found: SearchResult, options: DesignOptions
            ) -> tuple[np.ndarray, str, bool]:
    """The refinement step of :func:`design`: (x, IPOPT's status, improved)."""
    if options.refine == "none":
        return found.x, "not run", False
    if options.refine == "exact":
        from .refine import refine_exact  # noqa: PLC0415 - casadi only when asked for

        ex = refine_exact(objective, found.x, population=found.population,
                          population_energies=found.population_energies,
                          elites=options.refine_elites, max_iter=options.refine_maxiter,
                          polish_fev=options.refine_polish)
        return (ex.x if ex.improved else found.x), ex.status, bool(ex.improved)
    from .refine import refine_casadi  # noqa: PLC0415 - casadi only when asked for

    refined = refine_casadi(objective, found.x, seed=options.seed,
                            n_points=options.refine_points, max_iter=options.refine_maxiter)
    return (refined.x if refined.improved else found.x), refined.status, bool(refined.improved)


def search_record(options: DesignOptions, maxiter: int, init: str, found: SearchResult,
                  f_search: float) -> dict[str, object]:
    """``plan.yaml``'s ``search`` record of the search alone, keys in file order
    (``seconds``, the search's wall time, only with ``options.record_seconds``)."""
    timing = {"seconds": round(found.seconds, 3)} if options.record_seconds else {}
    return {
        "method": "de",
        "popsize": options.popsize,
        "maxiter": maxiter,
        "init": init,
        "generations": found.nit,
        "candidates": found.nfev,
        **timing,
        "stop": found.message,
        "f_search": round(f_search, 9),
        "refine_status": "not run",
        "refine_improved": False,
        "f_final": round(f_search, 9),
    }
