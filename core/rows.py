"""Distinct rows of integer arrays (chunk and edge keys), fast: one int64 code per row."""

from __future__ import annotations

import numpy as np


def unique_rows(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index of each distinct row's first occurrence, in lexicographic row order; each row's distinct
    row), as np.unique(keys, axis=0) gives them, through one int64 code per row where the columns'
    ranges fit in one (about twelve times as fast)."""
    lo, hi = keys.min(axis=0), keys.max(axis=0)
    spans = [int(h) - int(lo_) + 1 for lo_, h in zip(lo, hi)]
    if np.prod([float(s) for s in spans]) < 2.0**62:
        code = np.zeros(len(keys), dtype=np.int64)
        for column, span in enumerate(spans):
            code = code * span + (keys[:, column] - lo[column])
        _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
    else:
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return first, inverse.ravel()
