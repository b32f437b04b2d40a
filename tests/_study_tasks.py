"""Task functions for the study-runner tests (importable by spawned worker processes)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def square_noise(key):
    """A result that depends on the key alone: a seeded draw."""
    kind, n = key
    rng = np.random.default_rng([7, int(n)])
    return {"n": int(n), "value": float(rng.normal()), "kind": kind}


def die_once(marker_dir, key):
    """Kill the worker process the first time key 3 runs; otherwise like square_noise."""
    marker = Path(marker_dir) / "died"
    if key[1] == 3 and not marker.exists():
        marker.write_text("x")
        os._exit(1)
    return square_noise(key)


def slow_marked(marker_dir, key):
    """Write a marker naming this worker's pid, then sleep far longer than any test waits."""
    import time  # noqa: PLC0415

    (Path(marker_dir) / f"started-{os.getpid()}").write_text(str(key))
    time.sleep(120.0)
    return square_noise(key)


def tune_result(weights, seed=0):
    """A sweep task result (the fields :func:`studies.tune.evaluate` reads) that depends on
    the weights alone: success falls with the distance from (3, 1, 4, 1)."""
    w = np.asarray(weights, dtype=float)
    d = float(np.linalg.norm(w - np.array([3.0, 1.0, 4.0, 1.0])))
    successes = int(max(0, 20 - round(d)))
    return {"f": -d, "alpha": 0.1, "beta": 0.2, "gamma": 0.3, "delta": 0.4, "eta": 0.0,
            "tau": 1.0 / (1.0 + d), "trials": 20, "successes": successes,
            "success_rate": successes / 20, "mean_error_m": 0.1 + 0.01 * d if successes
            else None, "plan_seconds": 0.0, "trial_seconds": 0.0, "refine_status": "ok",
            "plan_yaml": "", "seed": seed}


class LoggedTuneTask:
    """A tune trial's task without planning: appends "start w" and "end w" lines to
    ``log`` (one write each, so processes sharing the file do not mix lines) and sleeps
    ``seconds`` in between."""

    def __init__(self, log, seconds=0.0):
        self.log, self.seconds = str(log), float(seconds)

    def _write(self, word, weights):
        line = f"{word} " + ",".join(f"{v:.6f}" for v in weights) + f" {os.getpid()}\n"
        fd = os.open(self.log, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        try:
            os.write(fd, line.encode())
        finally:
            os.close(fd)

    def __call__(self, weights):
        import time  # noqa: PLC0415

        self._write("start", weights)
        time.sleep(self.seconds)
        self._write("end", weights)
        return [tune_result(weights)]
