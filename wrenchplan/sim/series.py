"""The recorder of a simulation's time series: one list per quantity, stacked at the end."""

from __future__ import annotations

from typing import Dict, Iterable

import numpy as np


class TimeSeries:
    """Samples of named quantities; :meth:`arrays` stacks each into ``(N, ...)``.

    Arrays are stored as given, so pass copies of buffers the loop overwrites (``q.copy()``).
    """

    def __init__(self, keys: Iterable[str]) -> None:
        self.samples: Dict[str, list] = {k: [] for k in keys}

    def add(self, **values) -> None:
        for key, value in values.items():
            self.samples[key].append(value)

    def __len__(self) -> int:
        return len(next(iter(self.samples.values()), []))

    def arrays(self) -> Dict[str, np.ndarray]:
        return {k: np.array(v) for k, v in self.samples.items()}
