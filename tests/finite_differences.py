"""Central finite differences: the independent value the tests hold every Jacobian against."""

from __future__ import annotations

import numpy as np


def central_jacobian(fun, x, h: float = 1e-6) -> np.ndarray:
    """``d fun / d x`` at ``x`` by central differences, one column per entry of ``x`` (the
    gradient vector when ``fun`` is scalar); error O(h^2)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        cols.append((np.asarray(fun(x + e)) - np.asarray(fun(x - e))) / (2 * h))
    return np.array(cols).T
