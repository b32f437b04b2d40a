"""The paper study's statistics: success and error, and the logistic regression of success.

:func:`summarize` gives success and error statistics per scenario and variant;
:func:`fit_logit` regresses success on the emitter's power and frequency.
"""

from __future__ import annotations

import math
import statistics
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .spec import TrialRow

__all__ = ["TERMS", "LogitFit", "Summary", "fit_logit", "select", "summarize"]


@dataclass(frozen=True)
class Summary:
    """One scenario and variant: success and error statistics.

    ``under_2m_pct`` is the share of *all* trials with a fix closer than 2 m (failures
    count against it), as the protocol asks; the error statistics are over successes."""

    scenario: str
    sensing: str
    shapes: str
    planner: str
    estimator: str
    trials: int
    successes: int
    success_pct: float
    mean_error_m: float | None
    median_error_m: float | None
    iqr_m: float | None
    under_2m_pct: float


def select(rows: Sequence[TrialRow], **match: Any) -> list[TrialRow]:
    """The rows whose attributes equal ``match`` (``sensing="omni"`` and so on)."""
    return [r for r in rows if all(getattr(r, k) == v for k, v in match.items())]


def summarize(rows: Sequence[TrialRow]) -> list[Summary]:
    """A :class:`Summary` per (scenario, planner, estimator), in the rows' order."""
    groups: dict[tuple[str, str, str], list[TrialRow]] = {}
    for r in rows:
        groups.setdefault((r.scenario, r.planner, r.estimator), []).append(r)
    out = []
    for (scenario, planner, estimator), g in groups.items():
        errs = [float(r.error_m) for r in g if r.success and r.error_m is not None]
        n = len(g)
        q1, q3 = (np.percentile(errs, [25, 75]) if errs else (math.nan, math.nan))
        out.append(Summary(
            scenario, g[0].sensing, g[0].shapes, planner, estimator, n, len(errs),
            100.0 * len(errs) / n, statistics.fmean(errs) if errs else None,
            statistics.median(errs) if errs else None,
            float(q3 - q1) if errs else None,
            100.0 * sum(e < 2.0 for e in errs) / n))
    return out


# --------------------------------------------------------------------------- logistic fit


@dataclass(frozen=True)
class LogitFit:
    """Logistic regression of success on const + power (dBm) + frequency (GHz).

    ``reason`` says why the fit is not estimable (then the dicts are empty)."""

    sensing: str
    planner: str
    estimator: str
    n: int
    successes: int
    coef: Mapping[str, float]
    se: Mapping[str, float]
    p: Mapping[str, float]
    reason: str | None = None

    @property
    def estimable(self) -> bool:
        """Whether the fit has coefficients (no ``reason``)."""
        return self.reason is None


#: The fit's terms, in the order of its design matrix.
TERMS = ("const", "pt_dbm", "f_ghz")


def fit_logit(rows: Sequence[TrialRow], sensing: str, planner: str,
              estimator: str) -> LogitFit:
    """Fit ``success ~ const + pt_dbm + f_ghz`` (statsmodels ``Logit``) on one sensing
    mode's trials (all configurations pooled) of one variant.

    Never raises for a degenerate sample: all successes (or failures), perfect separation,
    a singular information matrix or a fit that does not converge give a
    :class:`LogitFit` with ``reason`` set.

    Examples
    --------
    >>> from studies.paper.spec import TrialRow
    >>> rows = [TrialRow("s", "omni", "sq,sq,sq,sq", "de", "paper", j, 0.0, 0.0, 25.0, 1e9,
    ...                  True, 0.0, 0.0, 0.1) for j in range(5)]
    >>> fit_logit(rows, "omni", "de", "paper").reason
    'all 5 trials succeeded'
    """
    sel = select(rows, sensing=sensing, planner=planner, estimator=estimator)
    n = len(sel)
    y = np.array([float(r.success) for r in sel])
    k = int(y.sum())

    def nope(reason: str) -> LogitFit:
        return LogitFit(sensing, planner, estimator, n, k, {}, {}, {}, reason)

    if n < len(TERMS) + 1:
        return nope(f"only {n} trials")
    if k in (0, n):
        return nope(f"all {n} trials {'succeeded' if k == n else 'failed'}")
    # statsmodels is heavy (seconds to import) and only the report and Fig. 3 fit; a
    # degenerate sample is told apart without it.
    import statsmodels.api as sm  # noqa: PLC0415
    from statsmodels.tools import sm_exceptions as sme  # noqa: PLC0415

    x = np.column_stack([np.ones(n), [r.pt_dbm for r in sel],
                         [r.f_hz / 1e9 for r in sel]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            res = sm.Logit(y, x).fit(disp=0, maxiter=200)
        except (sme.PerfectSeparationError, sme.PerfectSeparationWarning):
            return nope("perfect separation: power and frequency predict success exactly")
        except sme.ConvergenceWarning:
            return nope("the maximum-likelihood fit did not converge (too few failures, "
                        "or (quasi-)separation)")
        except (np.linalg.LinAlgError, sme.HessianInversionWarning):
            return nope("singular information matrix")
        except (RuntimeWarning, Warning) as exc:
            return nope(f"numerical trouble in the fit ({type(exc).__name__})")
    params, bse, pvalues = (np.asarray(v, dtype=float) for v in (res.params, res.bse,
                                                                  res.pvalues))
    if not (np.all(np.isfinite(params)) and np.all(np.isfinite(bse))
            and np.all(np.isfinite(pvalues))):
        return nope("standard errors are not finite (singular information matrix)")
    return LogitFit(sensing, planner, estimator, n, k, dict(zip(TERMS, params.tolist())),
                    dict(zip(TERMS, bse.tolist())), dict(zip(TERMS, pvalues.tolist())))
