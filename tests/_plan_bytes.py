"""Comparing plan.yaml files byte for byte, but for ``search.seconds``."""

from __future__ import annotations

import re


def without_search_seconds(raw: bytes) -> tuple[bytes, float]:
    """The plan's bytes without its one ``search.seconds`` entry, and that value.

    ``plan-routes`` writes the search's wall time, the one field that is not the same for
    the same seed (docs/contracts.md).  The search record is a flow mapping, and the width
    of the number moves its line breaks, so runs of white space are folded too (the only
    change folding can hide).
    """
    hits = re.findall(rb"\bseconds: ([0-9.]+),\s", raw)
    if len(hits) != 1:
        raise AssertionError(f"expected one search.seconds, found {len(hits)}")
    rest = re.sub(rb"\bseconds: [0-9.]+,\s", b"", raw)
    return re.sub(rb"\s+", b" ", rest), float(hits[0])
