"""The command-line flags every study shares: where its tasks run."""

from __future__ import annotations

import argparse
import os

from geometry.commandline import parse_int

__all__ = ["add_pool_flags", "parse_workers"]


def add_pool_flags(p: argparse.ArgumentParser, unit: str = "tasks") -> None:
    """``--workers`` (local processes, the CPU count by default) and ``--scheduler`` (a Dask
    cluster's address); ``unit`` names what the study runs in the help."""
    p.add_argument("--workers", default=None,
                   help=f"local processes (default: CPU count, {os.cpu_count()}); unused "
                        "with --scheduler")
    p.add_argument("--scheduler", default=None,
                   help=f"run the {unit} on an existing Dask cluster, e.g. tcp://host:8786")


def parse_workers(text: str | None) -> int:
    """``--workers``: the CPU count when not given, else an integer >= 1."""
    return (os.cpu_count() or 1) if text is None else parse_int("--workers", text, minimum=1)
