"""The level check: an edge fit whose level lies far below the log's strongest of its
antenna kind heard a sidelobe or a shadowing bump, not the emitter's peak."""

from __future__ import annotations

import math
from dataclasses import replace

from .groups import is_omni
from .lines import PeakFit
from .options import PeakOptions

__all__ = ["LEVEL_MARK", "level_check"]

#: Marks the reason of a fit rejected by the level check.
LEVEL_MARK = "dB below the log's strongest"


def level_check(fits: list[PeakFit], st: PeakOptions) -> list[PeakFit]:
    """Reject edge fits whose level P0 lies more than ``level_drop_db`` below the highest
    level of the log's accepted edge fits of the same antenna kind (omni or directional).

    Returns
    -------
    list of PeakFit
        ``fits``, in order, with the rejected ones' line removed and their reason
        holding :data:`LEVEL_MARK`.

    Notes
    -----
    Every edge fit of one log sees the same emitter, so all fits of one antenna kind
    share one level P0 (the RSS at 1 m on the boresight, parameter 0), up to shadowing.
    A directional fit that took a sidelobe for the main lobe reports a level at least the
    first sidelobe's 13.3 dB lower; an omni fit whose fitted distance is far too short (a
    shadowing bump on the flat profile of a far emitter, taken for the peak) reports a
    level lower by 20·log10 of the ratio.  Turns are not checked: their level depends on
    the unknown range.  The check needs two accepted edge fits of a kind, and is off
    with ``level_drop_db = inf``.
    """
    if not math.isfinite(st.level_drop_db):
        return fits
    out = list(fits)
    for omni, why in ((False, "a sidelobe taken for the main lobe"),
                      (True, "a fitted distance far too short (a shadowing bump taken for "
                             "the peak)")):
        idx = [i for i, f in enumerate(fits) if f.line is not None and f.kind == "edge"
               and is_omni(f.antenna) == omni and len(f.params) == 3]
        if len(idx) < 2:
            continue
        top = max(float(fits[i].params[0]) for i in idx)
        kind = "omni" if omni else "directional"
        for i in idx:
            drop = top - float(fits[i].params[0])
            if drop > st.level_drop_db:
                out[i] = replace(fits[i], line=None, reason=(
                    f"level {drop:.1f} {LEVEL_MARK} {kind} edge fit: {why}"))
    return out
