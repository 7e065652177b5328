"""The one in-memory recording type that readers produce and everything else consumes.

Units and frames follow docs/conventions.md: gyroscope rad/s, accelerometer m/s²,
magnetometer any unit, quaternions [w, x, y, z] sensor -> ENU earth, time in seconds.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np


@dataclass
class Recording:
    """IMU samples with optional reference data.

    Attributes:
        gyr: (N, 3) float64, rad/s, sensor frame.
        acc: (N, 3) float64, m/s², sensor frame.
        rate: sampling rate in Hz (nominal; `time` holds the actual timestamps).
        time: (N,) float64 seconds, strictly increasing. Defaults to i / rate.
        mag: (N, 3) float64 or None, any unit.
        temperature: (N,) float64 °C or None.
        reference_quaternion: (N, 4) float64 [w x y z] sensor -> ENU, NaN where unknown, or None.
        reference_position: (N, 3) float64 m, earth frame, or None.
        movement: (N,) bool, the samples that count for error metrics, or None (all count).
        name: short name (for files: the file name without extension).
        metadata: free-form facts about the source (file, device, units read, notes).
    """

    gyr: np.ndarray
    acc: np.ndarray
    rate: float
    time: Optional[np.ndarray] = None
    mag: Optional[np.ndarray] = None
    temperature: Optional[np.ndarray] = None
    reference_quaternion: Optional[np.ndarray] = None
    reference_position: Optional[np.ndarray] = None
    movement: Optional[np.ndarray] = None
    name: str = ""
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.gyr = _as_rows(self.gyr, 3, "gyr")
        self.acc = _as_rows(self.acc, 3, "acc")
        n = len(self.gyr)
        if len(self.acc) != n:
            raise ValueError(f"recording {self.name!r}: acc has {len(self.acc)} rows, gyr has {n}")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"recording {self.name!r}: rate must be a positive number of Hz, got {self.rate}")
        self.rate = float(self.rate)
        if self.time is None:
            self.time = np.arange(n, dtype=np.float64) / self.rate
        else:
            self.time = self._per_sample(np.asarray(self.time, dtype=np.float64), "time")
        if self.mag is not None:
            self.mag = _as_rows(self.mag, 3, "mag", n)
        if self.reference_quaternion is not None:
            self.reference_quaternion = _as_rows(self.reference_quaternion, 4, "reference_quaternion", n)
        if self.reference_position is not None:
            self.reference_position = _as_rows(self.reference_position, 3, "reference_position", n)
        if self.temperature is not None:
            self.temperature = self._per_sample(np.asarray(self.temperature, dtype=np.float64), "temperature")
        if self.movement is not None:
            self.movement = self._per_sample(np.asarray(self.movement), "movement").astype(bool)

    def _per_sample(self, values: np.ndarray, what: str) -> np.ndarray:
        """`values` as one entry per sample, (N,)."""
        column = values.reshape(-1)
        if len(column) != len(self.gyr):
            raise ValueError(f"recording {self.name!r}: {what} has {len(column)} entries, gyr has {len(self.gyr)}")
        return column

    def __len__(self) -> int:
        return len(self.gyr)

    @property
    def duration(self) -> float:
        """Seconds from the first to the last sample."""
        return float(self.time[-1] - self.time[0]) if len(self) else 0.0


def _as_rows(a: Any, width: int, what: str, n: Optional[int] = None) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{what} must have shape (N, {width}), got {arr.shape}")
    if n is not None and len(arr) != n:
        raise ValueError(f"{what} has {len(arr)} rows, expected {n}")
    return np.ascontiguousarray(arr)
