"""Where the shared real recordings live.

The project never copies real data into the repository (DEVELOPERS.md). The recordings are found at
``$IMUFUSE_DATA``, or by default at ``../shared/data`` beside the checkout; its README.md lists the files,
their fields and units.
"""
from __future__ import annotations

import os
from pathlib import Path

#: The environment variable that points at the shared recordings.
DATA_VARIABLE = "IMUFUSE_DATA"


def _checkout_root() -> Path:
    # python/imufuse/datasets.py -> the checkout is three levels up. When the package is installed
    # (site-packages), this guess is wrong, so the current directory's ../shared/data is tried too.
    return Path(__file__).resolve().parents[2]


def data_dir() -> Path:
    """The folder of shared recordings: $IMUFUSE_DATA, else ../shared/data beside the checkout.

    The folder is not required to exist; callers that need it use :func:`require`.
    """
    configured = os.environ.get(DATA_VARIABLE)
    if configured:
        return Path(configured).expanduser()
    for root in (_checkout_root(), Path.cwd()):
        candidate = root.parent / "shared" / "data"
        if candidate.is_dir():
            return candidate
    return _checkout_root().parent / "shared" / "data"


def require(relative: str = "") -> Path:
    """A path inside the data folder that must exist, or a FileNotFoundError that says how to fix it."""
    path = data_dir() / relative
    if not path.exists():
        raise FileNotFoundError(
            f"{path} not found: set {DATA_VARIABLE} to the folder of shared recordings "
            f"(the one holding broad/ and gait/)")
    return path


def broad_dir() -> Path:
    """The BROAD trials (HDF5 and .mat files, trials.json)."""
    return require("broad")


def gait_walk_csv() -> Path:
    """The x-io foot-mounted walk (NGIMU, 400 Hz, deg/s and g)."""
    return require("gait/short_walk.csv")


def broad_excerpt(count: int, start: int = 3000):
    """`count` samples from `start` of a BROAD trial with fast motion (one whose name says "fast"), as a
    Recording with its optical reference; None when no BROAD trial is there. The QEMU test and the MCU
    benchmark replay it, so that every filter has work to do."""
    from imufuse.io import load
    from imufuse.recording import Recording

    folder = data_dir() / "broad"
    files = sorted(folder.glob("*.hdf5")) if folder.is_dir() else []
    if not files:
        return None
    chosen = next((f for f in files if "fast" in f.name), files[0])
    trial = load(chosen)
    start = min(start, max(0, len(trial) - count))
    part = slice(start, start + count)
    return Recording(trial.gyr[part], trial.acc[part], trial.rate, mag=trial.mag[part],
                     reference_quaternion=trial.reference_quaternion[part],
                     name=f"BROAD {chosen.name} [{start}:{start + len(trial.gyr[part])}]")
