"""The replay file of the QEMU board (firmware/board/qemu_mps2/replay.h).

The firmware's mps2-an386 twin reads its "sensors" from this file by semihosting: a header (magic
"IMUFRPL1", sample count and flags, little-endian uint32) and one record of 11 float32 per sample: gyro
(rad/s), accelerometer (m/s^2), magnetometer (any unit, NaN without), temperature (deg C, NaN without), dt (s).
Used by the QEMU end-to-end test and the MCU benchmark; any recording can be replayed through the board.
"""
from __future__ import annotations

import struct
from pathlib import Path
from typing import Optional, Union

import numpy as np

MAGIC = b"IMUFRPL1"
HAS_MAGNETOMETER = 1
HAS_TEMPERATURE = 2
FLOATS_PER_SAMPLE = 11


def write_replay(path: Union[str, Path], gyr: np.ndarray, acc: np.ndarray, dt: np.ndarray,
                 mag: Optional[np.ndarray] = None, temperature: Optional[np.ndarray] = None) -> Path:
    """Write the samples as a replay file (values rounded to float32, as the board reads them), as they are:
    NaN samples and dt <= 0 included, so that the board's handling of bad input can be tested."""
    path = Path(path)
    n = len(gyr)
    records = np.full((n, FLOATS_PER_SAMPLE), np.nan, dtype="<f4")
    records[:, 0:3] = gyr
    records[:, 3:6] = acc
    flags = 0
    if mag is not None:
        records[:, 6:9] = mag
        flags |= HAS_MAGNETOMETER
    if temperature is not None:
        records[:, 9] = temperature
        flags |= HAS_TEMPERATURE
    records[:, 10] = dt
    path.write_bytes(MAGIC + struct.pack("<II", n, flags) + records.tobytes())
    return path
