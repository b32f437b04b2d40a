"""The Optuna side of a tune study: its storage, its sampler, and trials whose process died.

Notes
-----
Storage
    Any Optuna storage URL (SQLAlchemy's: ``sqlite:///file.db``, ``postgresql://...``);
    by default an SQLite file in the output folder.  The study is named
    :data:`~studies.tune.spec.STUDY_NAME` and carries :meth:`TuneSpec.header` as its user
    attr ``header``: a storage whose study has another header (another problem, sampler,
    seed, or the code changed) or none at all is refused, so results never mix.
Sampler
    Multivariate TPE (with the constant liar, so that processes sharing a study do not
    crowd one point) or CMA-ES, wrapped by :class:`TrialSeededSampler`: a fresh sampler
    for each trial, seeded from ``(seed, trial number)``.  TPE keeps nothing between
    trials but its random state and CMA-ES keeps its search state in the storage, so the
    fresh sampler draws what a long-lived one would, only reproducibly and differently
    in each trial.
Stale trials
    Every trial a process runs carries its owner (host, pid, process start time).  A
    running trial whose owner is dead on this host, or whose heartbeat (recorded every
    :data:`HEARTBEAT_S`) is older than :data:`GRACE_S` (another host), is marked failed
    with the note ``stale`` and its weights are queued again, so the task that was cut
    short runs again and no finished one does.
"""

from __future__ import annotations

import importlib.util
import json
import os
import socket
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import optuna
from optuna.distributions import BaseDistribution, FloatDistribution
from optuna.samplers import BaseSampler
from optuna.storages import RDBStorage
from optuna.study import Study, StudyDirection
from optuna.trial import FrozenTrial, TrialState

from geometry.errors import InputError, describe

from ..runner.store import first_difference
from .spec import DB_NAME, PARAMS, SEARCH_RANGE, STUDY_NAME, TuneSpec

__all__ = ["DISTRIBUTIONS", "GRACE_S", "HEARTBEAT_S", "TrialSeededSampler", "fail_stale",
           "make_sampler", "open_storage", "open_tune_study", "process_owner",
           "queue_again", "storage_url"]

#: The search space as Optuna distributions.
DISTRIBUTIONS: dict[str, BaseDistribution] = {
    n: FloatDistribution(*SEARCH_RANGE) for n in PARAMS}
#: Seconds between heartbeats of a running trial, and after which a silent one is stale.
HEARTBEAT_S = 30
GRACE_S = 600
#: How long an SQLite connection waits for another process's write lock, seconds.
SQLITE_TIMEOUT_S = 120
#: Tries at opening a storage that another process may be creating.
OPEN_ATTEMPTS = 5
#: Trials TPE draws at random before it models the history.
TPE_STARTUP = 10

optuna.logging.set_verbosity(optuna.logging.WARNING)


# --------------------------------------------------------------------------- sampler


def trial_seed(seed: int, number: int) -> int:
    """The sampler seed of trial ``number`` of a study seeded ``seed`` (32 bits).

    Examples
    --------
    >>> trial_seed(0, 3) == trial_seed(0, 3) != trial_seed(0, 4)
    True
    """
    import numpy as np  # noqa: PLC0415 - numpy is loaded already; only this helper needs it

    return int(np.random.SeedSequence([seed, number]).generate_state(1)[0])


def _inner_sampler(kind: str, seed: int) -> BaseSampler:
    with warnings.catch_warnings():
        # multivariate TPE and the constant liar are "experimental" options in Optuna.
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        if kind == "tpe":
            return optuna.samplers.TPESampler(seed=seed, multivariate=True, constant_liar=True,
                                              n_startup_trials=TPE_STARTUP)
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)


class TrialSeededSampler(BaseSampler):
    """A sampler made afresh for each trial, seeded from the study seed and trial number.

    Parameters
    ----------
    make
        ``make(seed)``: the sampler to use for one trial.
    seed
        The study seed.
    """

    def __init__(self, make: Callable[[int], BaseSampler], seed: int) -> None:
        self._make = make
        self._seed = seed
        self._number: int | None = None
        self._inner: BaseSampler | None = None

    def _for(self, trial: FrozenTrial) -> BaseSampler:
        if self._inner is None or self._number != trial.number:
            self._inner = self._make(trial_seed(self._seed, trial.number))
            self._number = trial.number
        return self._inner

    def infer_relative_search_space(self, study: Study, trial: FrozenTrial
                                    ) -> dict[str, BaseDistribution]:
        return self._for(trial).infer_relative_search_space(study, trial)

    def sample_relative(self, study: Study, trial: FrozenTrial,
                        search_space: dict[str, BaseDistribution]) -> dict[str, Any]:
        return self._for(trial).sample_relative(study, trial, search_space)

    def sample_independent(self, study: Study, trial: FrozenTrial, param_name: str,
                           param_distribution: BaseDistribution) -> Any:
        return self._for(trial).sample_independent(study, trial, param_name,
                                                    param_distribution)

    def before_trial(self, study: Study, trial: FrozenTrial) -> None:
        self._for(trial).before_trial(study, trial)

    def after_trial(self, study: Study, trial: FrozenTrial, state: TrialState,
                    values: Sequence[float] | None) -> None:
        self._for(trial).after_trial(study, trial, state, values)

    def reseed_rng(self) -> None:
        """Nothing: every trial's sampler is seeded from the trial itself."""


def make_sampler(kind: str, seed: int) -> TrialSeededSampler:
    """The study's sampler: ``"tpe"`` or ``"cmaes"``, seeded per trial from ``seed``.

    Raises
    ------
    InputError
        ``kind`` is unknown, or ``"cmaes"`` without the ``cmaes`` package.
    """
    if kind not in ("tpe", "cmaes"):
        raise InputError("make_sampler", "kind", "tpe or cmaes", describe(kind))
    if kind == "cmaes":
        if importlib.util.find_spec("cmaes") is None:  # Optuna's CMA-ES needs it
            raise InputError("make_sampler", "kind", "tpe, or cmaes with the Python package "
                             "'cmaes' installed", "cmaes without it")
    return TrialSeededSampler(lambda s: _inner_sampler(kind, s), seed)


# --------------------------------------------------------------------------- storage


def storage_url(storage: str | None, out: str | Path) -> str:
    """``storage``, or the default: the SQLite file :data:`DB_NAME` in ``out``."""
    if storage is not None:
        return storage
    return f"sqlite:///{(Path(out) / DB_NAME).resolve()}"


def open_storage(url: str) -> RDBStorage:
    """The Optuna RDB storage at ``url``, with heartbeats (created when missing).

    Raises
    ------
    InputError
        Naming ``open_storage.url``: the URL is malformed, its database driver is not
        installed, or the database cannot be reached or created.
    """
    import sqlalchemy.exc  # noqa: PLC0415 - loaded by optuna's RDB storage anyway

    sqlite = url.startswith("sqlite")
    kwargs: dict[str, Any] = {"connect_args": {"timeout": SQLITE_TIMEOUT_S}} if sqlite else {}
    errors = (ImportError, ValueError, OSError, RuntimeError, sqlalchemy.exc.SQLAlchemyError,
              optuna.exceptions.StorageInternalError)
    attempt = 0
    while True:
        attempt += 1
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                storage = RDBStorage(url, engine_kwargs=kwargs, heartbeat_interval=HEARTBEAT_S,
                                     grace_period=GRACE_S)
            if sqlite:
                _write_ahead(storage)
            return storage
        except errors as exc:
            if attempt < OPEN_ATTEMPTS and _creation_race(exc):
                time.sleep(0.2 * attempt)
                continue
            reason = " ".join(str(exc).split("\n")[0].split()) or type(exc).__name__
            raise InputError("open_storage", "url", "an Optuna storage URL that can be "
                             "opened, e.g. sqlite:///tune.db", describe(reason, 120)) from None


def _creation_race(exc: BaseException) -> bool:
    """Whether ``exc`` is what a process gets when another creates the same new database
    at the same moment (a table or the schema version written twice): the tables are
    there on the next try."""
    import sqlalchemy.exc  # noqa: PLC0415 - loaded by optuna's RDB storage anyway

    if isinstance(exc, sqlalchemy.exc.IntegrityError):
        return True
    return isinstance(exc, sqlalchemy.exc.OperationalError) and "already exists" in str(exc)


def _write_ahead(storage: RDBStorage) -> None:
    """SQLite in write-ahead mode, synced at checkpoints: a kill loses no committed write
    (only a power cut may lose the last ones), each commit costs no fsync, and readers do
    not wait for the other process's writes."""
    from sqlalchemy import event  # noqa: PLC0415 - loaded by optuna's RDB storage anyway

    def pragmas(connection: Any, _record: Any) -> None:
        cursor = connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    event.listen(storage.engine, "connect", pragmas)
    storage.engine.dispose()  # connections opened before the listener reconnect with it


def open_tune_study(spec: TuneSpec, storage: RDBStorage) -> Study:
    """The tune study in ``storage``: created, or joined when it holds the same study.

    Raises
    ------
    InputError
        Naming ``open_tune_study.storage``: the storage's study :data:`STUDY_NAME` was made
        for another problem, sampler or seed, by other code, or not by ``run-study tune``.
    """
    study = optuna.create_study(storage=storage, study_name=STUDY_NAME, direction="minimize",
                                sampler=make_sampler(spec.sampler, spec.seed),
                                load_if_exists=True)
    want = json.loads(json.dumps(spec.header()))
    have = study.user_attrs.get("header")
    if have is None and (study.get_trials(deepcopy=False) or study.user_attrs
                         or study.direction != StudyDirection.MINIMIZE):
        raise InputError("open_tune_study", "storage", f"a study '{STUDY_NAME}' made by "
                         "run-study tune", "a study of that name without its header")
    if have is None:
        # Two processes starting together may both get here: they write the same header.
        study.set_user_attr("header", want)
    elif have != want:
        raise InputError("open_tune_study", "storage", "the same tune study (same problem, "
                         "budgets, sampler, seed and code)", first_difference(want, have))
    return study


# --------------------------------------------------------------------------- stale trials


def _start_ticks(pid: int) -> str:
    """A process's start time in clock ticks since boot ('' where /proc cannot say)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    return stat.rsplit(")", 1)[-1].split()[19]  # field 22, counted after "(comm)"


def process_owner() -> str:
    """This process as a trial's owner: ``host/pid/start ticks``."""
    pid = os.getpid()
    return f"{socket.gethostname()}/{pid}/{_start_ticks(pid)}"


def _owner_dead(owner: str) -> bool:
    """Whether ``owner`` (:func:`process_owner`) is a process of this host that has ended."""
    host, _, rest = owner.partition("/")
    pid_text, _, ticks = rest.partition("/")
    if host != socket.gethostname() or not pid_text.isdigit():
        return False  # another host's process: its heartbeat tells
    pid = int(pid_text)
    if ticks:
        return _start_ticks(pid) != ticks  # gone, or the pid now names another process
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


def queue_again(study: Study, trial: FrozenTrial) -> None:
    """Queue ``trial``'s weights as a new trial (the cut-short task runs again)."""
    if all(n in trial.params for n in PARAMS):
        study.enqueue_trial({n: trial.params[n] for n in PARAMS},
                            user_attrs={"retry_of": trial.number})


def fail_stale(study: Study) -> list[int]:
    """Mark the study's stale running trials failed and queue their weights again.

    A trial is stale when its owner process on this host is dead, or its heartbeat is
    older than :data:`GRACE_S`.  Two processes finding the same trial stale queue it once:
    only the one whose state change succeeds queues it.

    Returns
    -------
    list of int
        The numbers of the trials this call failed.
    """
    storage = study._storage  # Optuna exposes no public handle to a study's storage
    stale = {t._trial_id: t for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
             if _owner_dead(str(t.user_attrs.get("owner", "")))}
    if isinstance(storage, RDBStorage) and storage.get_heartbeat_interval() is not None:
        # Trials without a heartbeat row are never listed: a trial only just asked is safe.
        for trial_id in storage._get_stale_trial_ids(study._study_id):
            stale.setdefault(trial_id, storage.get_trial(trial_id))
    failed = []
    for trial_id, trial in sorted(stale.items()):
        try:
            storage.set_trial_user_attr(trial_id, "note", "stale")
            if not storage.set_trial_state_values(trial_id, state=TrialState.FAIL):
                continue
        except optuna.exceptions.UpdateFinishedTrialError:
            continue  # another process failed it first, and queues it
        queue_again(study, trial)
        failed.append(trial.number)
    return failed
