"""The peers that `imufuse eval --compare` runs beside imufuse on the same data, each as an Estimator of
imufuse.evaluation: (gyr rad/s, acc m/s², mag or None, rate Hz) -> (N, 4) [w x y z] sensor -> ENU.

Each peer runs with its own defaults; only units and frames are converted here. Peers that are not installed
are left out with a note. Frames (checked against BROAD's reference in tests/python/test_evaluation.py):
  - vqf (D. Laidig, T. Seel, Information Fusion 91, 2023): sensor -> ENU already.
  - imufusion (x-io Fusion): set to its ENU convention; it takes deg/s and g.
  - ahrs Madgwick: sensor -> NWU earth (x north, z up, as in Madgwick's report: gravity along z, the field
    in the x-z plane); ENU is a +90° turn about the vertical: q_ENU = q_z(90°) ⊗ q.
  - ahrs Mahony (ahrs 0.4): sensor -> ENU already (its field reference lies in the y-z plane); measured on
    BROAD trial 10: heading error 0.5° as is, 89.5° after the turn above.
"""
from __future__ import annotations

import importlib.util
import math
from typing import Optional

import numpy as np

from imufuse._scalars import STANDARD_GRAVITY
from imufuse.evaluation import Estimator, heading_rotation, quaternion_multiply


def _vqf_offline(gyr: np.ndarray, acc: np.ndarray, mag: Optional[np.ndarray], rate: float) -> np.ndarray:
    import vqf

    result = vqf.offlineVQF(np.ascontiguousarray(gyr), np.ascontiguousarray(acc),
                            None if mag is None else np.ascontiguousarray(mag), 1.0 / rate)
    return result["quat6D" if mag is None else "quat9D"]


def _vqf_online(gyr: np.ndarray, acc: np.ndarray, mag: Optional[np.ndarray], rate: float) -> np.ndarray:
    import vqf

    filter_ = vqf.VQF(1.0 / rate)
    if mag is None:
        return filter_.updateBatch(np.ascontiguousarray(gyr), np.ascontiguousarray(acc))["quat6D"]
    return filter_.updateBatch(np.ascontiguousarray(gyr), np.ascontiguousarray(acc),
                               np.ascontiguousarray(mag))["quat9D"]


def _imufusion(gyr: np.ndarray, acc: np.ndarray, mag: Optional[np.ndarray], rate: float) -> np.ndarray:
    import imufusion

    settings = imufusion.AhrsSettings()
    settings.convention = imufusion.CONVENTION_ENU
    settings.sample_rate = float(rate)
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(settings)
    ahrs.set_sample_period(1.0 / rate)
    gyr_deg = np.degrees(gyr)
    acc_g = acc / STANDARD_GRAVITY
    out = np.empty((len(gyr), 4))
    for i in range(len(gyr)):
        if mag is None:
            ahrs.update_no_magnetometer(gyr_deg[i], acc_g[i])
        else:
            ahrs.update(gyr_deg[i], acc_g[i], mag[i])
        out[i] = ahrs.get_quaternion()
    return out


def _ahrs_filter(name: str, heading_turn: float) -> Estimator:
    def run(gyr: np.ndarray, acc: np.ndarray, mag: Optional[np.ndarray], rate: float) -> np.ndarray:
        import ahrs.filters

        cls = getattr(ahrs.filters, name)
        kwargs = {"gyr": np.asarray(gyr), "acc": np.asarray(acc), "frequency": float(rate)}
        if mag is not None:
            kwargs["mag"] = np.asarray(mag)
        with np.errstate(all="ignore"):
            q = np.asarray(cls(**kwargs).Q, dtype=np.float64)
        return quaternion_multiply(heading_rotation(heading_turn), q) if heading_turn else q

    return run


# name -> (the Python module it needs, the estimator)
PEERS: dict[str, tuple[str, Estimator]] = {
    "VQF offline": ("vqf", _vqf_offline),
    "VQF": ("vqf", _vqf_online),
    "imufusion Ahrs": ("imufusion", _imufusion),
    "ahrs Madgwick": ("ahrs", _ahrs_filter("Madgwick", math.pi / 2)),
    "ahrs Mahony": ("ahrs", _ahrs_filter("Mahony", 0.0)),
}


def installed_peers() -> tuple[dict[str, Estimator], list[str]]:
    """The peers whose packages are installed, and a note for each one that is not."""
    found: dict[str, Estimator] = {}
    notes: list[str] = []
    for name, (module, estimator) in PEERS.items():
        if importlib.util.find_spec(module) is None:
            notes.append(f"{name}: package {module!r} not installed, left out")
        else:
            found[name] = estimator
    return found, notes
