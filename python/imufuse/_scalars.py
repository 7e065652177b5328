"""Scalars shared by the pure-Python modules (readers, simulator, position, comparison), which work
without the compiled core: one value of standard gravity, one test of a numeric setting."""
from __future__ import annotations

import numbers
from typing import Any

import numpy as np

#: m/s², the value that defines the unit g (3rd CGPM, 1901); the C core's IMUFUSE_STANDARD_GRAVITY.
STANDARD_GRAVITY = 9.80665


def is_finite_real(value: Any) -> bool:
    """A finite real number (numpy scalars included), but not a bool: True is an int to Python,
    never a rate, a duration or a threshold to a caller."""
    return not isinstance(value, bool) and isinstance(value, numbers.Real) and bool(np.isfinite(value))
