"""The command-line flags studies share: where their tasks run, and the weight studies'
problem and per-task budgets (``run-study sweep`` and ``tune``)."""

from __future__ import annotations

import argparse
import os

from geometry import Sensing, load_map
from geometry.commandline import parse_int
from geometry.maps import PAPER_MAP
from geometry.sensing import parse_shapes
from planner.design import check_fits, default_maxiter

from .sweep import SweepSpec, Weights

__all__ = ["CLEARANCE_M", "add_pool_flags", "add_problem_flags", "add_scheduler_flag",
           "parse_budgets", "parse_workers", "weight_study"]

#: plan-routes' default clearance, metres: the weight studies plan with it.
CLEARANCE_M = 0.5


def add_pool_flags(p: argparse.ArgumentParser, unit: str = "tasks") -> None:
    """``--workers`` (local processes, the CPU count by default) and ``--scheduler`` (a Dask
    cluster's address); ``unit`` names what the study runs in the help."""
    p.add_argument("--workers", default=None,
                   help=f"local processes (default: CPU count, {os.cpu_count()}); unused "
                        "with --scheduler")
    add_scheduler_flag(p, unit)


def add_scheduler_flag(p: argparse.ArgumentParser, unit: str = "tasks") -> None:
    """``--scheduler``: a Dask cluster's address."""
    p.add_argument("--scheduler", default=None,
                   help=f"run the {unit} on an existing Dask cluster, e.g. tcp://host:8786")


def parse_workers(text: str | None) -> int:
    """``--workers``: the CPU count when not given, else an integer >= 1."""
    return (os.cpu_count() or 1) if text is None else parse_int("--workers", text, minimum=1)


def add_problem_flags(p: argparse.ArgumentParser) -> None:
    """A weight study's problem and task budgets: ``--map``, ``--shapes``, ``--antenna``,
    ``--seeds``, ``--trials``, ``--maxiter``, ``--popsize`` and ``--refine``."""
    p.add_argument("--map", default=None,
                   help="map file: native YAML, ROS map_server YAML or GeoJSON "
                        "(default: the paper's map)")
    p.add_argument("--shapes", default="tri,tri,sq,hex",
                   help="one patrol shape per robot: tri, sq or hex (default tri,tri,sq,hex)")
    p.add_argument("--antenna", default="omni", choices=("omni", "directional"))
    p.add_argument("--seeds", default="1",
                   help="seeds 0..K-1 per weight vector; each seeds the design and the "
                        "emitters (default 1)")
    p.add_argument("--trials", default="20", help="simulated emitters per task (default 20)")
    p.add_argument("--maxiter", default=None,
                   help="DE generations per plan (default: plan-routes' default for the "
                        "antenna)")
    p.add_argument("--popsize", default="64", help="DE candidates per generation (default 64)")
    p.add_argument("--refine", default="casadi", choices=("casadi", "none"),
                   help="refinement of each plan after DE (default casadi, as plan-routes; "
                        "none: DE's placement, several times faster)")


def parse_budgets(a: argparse.Namespace) -> tuple[int, int, int, int | None]:
    """``--seeds``, ``--trials``, ``--popsize`` and ``--maxiter`` (None: the default), in
    the order they are checked."""
    seeds = parse_int("--seeds", a.seeds, minimum=1)
    trials = parse_int("--trials", a.trials, minimum=1)
    popsize = parse_int("--popsize", a.popsize, minimum=5)
    maxiter = None if a.maxiter is None else parse_int("--maxiter", a.maxiter, minimum=1)
    return seeds, trials, popsize, maxiter


def weight_study(a: argparse.Namespace, weights: tuple[Weights, ...],
                 budgets: tuple[int, int, int, int | None]) -> SweepSpec:
    """The weight study of ``--map``, ``--shapes`` and ``--antenna`` (checked that every
    shape fits the map) with ``budgets`` (:func:`parse_budgets`)."""
    seeds, trials, popsize, maxiter = budgets
    shapes = parse_shapes(a.shapes)
    map_path = PAPER_MAP if a.map is None else a.map
    world = load_map(map_path)
    sensing = Sensing.default(a.antenna)
    check_fits(shapes, world, sensing, CLEARANCE_M, map_name=str(map_path))
    return SweepSpec(world=world, shapes=shapes, sensing=sensing, weights=weights,
                     seeds=tuple(range(seeds)), trials=trials,
                     maxiter=default_maxiter(sensing) if maxiter is None else maxiter,
                     popsize=popsize, clearance=CLEARANCE_M, refine=a.refine)
