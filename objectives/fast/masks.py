"""Sets of observation rectangles as bit masks of W int64 words: (W, N) arrays.

Rectangle j is bit ``j % 63`` of word ``j // 63``; bit 62 of the last word marks "on ∂M"
(:data:`ONMAP_BIT`).  The sign bit is never a member, so a word is a non-negative
integer and shifts need no care.  ``W = ceil((n_rects + 1) / 63)``: a swarm of up to 62
edges has one word, laid out exactly as a single int64 mask, and its masks are (1, N).

The layout is word-major, (W, N) with the N masks contiguous per word, so that every
operation on a set of masks (XOR prefix along N, gathers along N, table look-ups) is one
numpy call per word on contiguous data: for one word it costs what a flat (N,) array
costs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BITS_PER_WORD", "ONMAP_BIT", "RectMasks"]

#: Member bits per int64 word (the sign bit is left unused).
BITS_PER_WORD = 63
#: Bit of the last word that marks a piece lying on ∂M.
ONMAP_BIT = 62
# Every member bit of a word.
_FULL = np.int64((1 << BITS_PER_WORD) - 1)


class RectMasks:
    """The word layout of a swarm's rectangle masks.

    Parameters
    ----------
    n_rects
        Rectangles (patrol edges of the whole swarm).

    Attributes
    ----------
    words
        W, int64 words per mask.
    rect_bits
        (W, n_rects) the one-rectangle mask of each rectangle.
    onmap
        (W, 1) the "on ∂M" mask.

    Examples
    --------
    >>> RectMasks(16).words, RectMasks(62).words, RectMasks(64).words
    (1, 1, 2)
    >>> m = RectMasks(64)
    >>> m.rect_bits[:, 63].tolist(), m.onmap[:, 0].tolist() == [0, 1 << 62]
    ([0, 1], True)
    """

    def __init__(self, n_rects: int) -> None:
        self.n_rects = int(n_rects)
        self.words = -(-(self.n_rects + 1) // BITS_PER_WORD)
        j = np.arange(self.n_rects)
        bits = np.zeros((self.words, self.n_rects), dtype=np.int64)
        bits[j // BITS_PER_WORD, j] = np.int64(1) << (j % BITS_PER_WORD).astype(np.int64)
        self.rect_bits = bits
        onmap = np.zeros((self.words, 1), dtype=np.int64)
        onmap[-1, 0] = np.int64(1) << ONMAP_BIT
        self.onmap = onmap

    def below(self, rect: int) -> np.ndarray:
        """(W,) mask of the rectangles with an index below ``rect``."""
        out = np.zeros(self.words, dtype=np.int64)
        word, bit = divmod(int(rect), BITS_PER_WORD)
        out[:word] = _FULL
        if word < self.words:
            out[word] = (np.int64(1) << bit) - 1
        return out

    def zeros(self, n: int) -> np.ndarray:
        """(W, n) empty masks."""
        return np.zeros((self.words, n), dtype=np.int64)

    def repeat(self, mask: np.ndarray, n: int) -> np.ndarray:
        """(W, n) copies of one (W, 1) mask."""
        return np.repeat(mask, n, axis=1)

    def take(self, masks: np.ndarray, index: np.ndarray) -> np.ndarray:
        """(W, len(index)) the masks at ``index`` (integers, or a boolean selection)."""
        # One word: plain indexing of the row, which beats np.take along an axis on the
        # evaluator's array sizes.
        if self.words == 1:
            return masks[0][index][None]
        if index.dtype == bool:
            return np.compress(index, masks, axis=1)
        return np.take(masks, index, axis=1)

    def empty(self, masks: np.ndarray) -> np.ndarray:
        """(N,) bool: whether each of the (W, N) masks has no bit set."""
        if self.words == 1:
            return masks[0] == 0
        return (masks == 0).all(axis=0)

    def nonempty(self, masks: np.ndarray) -> np.ndarray:
        """(N,) bool: whether each of the (W, N) masks has a bit set."""
        if self.words == 1:
            return masks[0] != 0
        return (masks != 0).any(axis=0)
