"""Small array helpers shared by the dataclasses."""

from __future__ import annotations

from typing import Optional

import numpy as np


def readonly(arr) -> Optional[np.ndarray]:
    """A read-only float copy of ``arr`` (``None`` stays ``None``): results hand out frozen arrays."""
    if arr is None:
        return None
    out = np.array(arr, dtype=float)
    out.setflags(write=False)
    return out
