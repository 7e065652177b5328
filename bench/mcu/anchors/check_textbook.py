#!/usr/bin/env python3
"""Host check of the textbook anchors against the papers' formulas, written again in numpy.

Compiles textbook_madgwick.c and textbook_mahony.c for the host (gcc, into a temporary
folder), calls them through ctypes on random orientations, rates and accelerations, and
compares each updated quaternion with the same step computed here the plain way:
Madgwick's gradient as the product J^T f (not the hand-expanded polynomials of the C code),
Mahony's correction as a cross product. The C code normalises with an approximate inverse
square root, so the comparison is of directions (each quaternion scaled to unit length), and
the inverse square root itself is checked against Lomont's bound over a wide range.

Usage: check_textbook.py [--trials 500]; exit status 1 when a difference is too large.
"""
from __future__ import annotations

import argparse
import ctypes
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
DIRECTION_TOLERANCE = 1e-4   # the approximate normalisations of a and of the gradient
INVERSE_SQRT_TOLERANCE = 2e-3  # Lomont 2003: below 0.18 % after one Newton step


class Vec3(ctypes.Structure):
    _fields_ = [("x", ctypes.c_float), ("y", ctypes.c_float), ("z", ctypes.c_float)]


class Quat(ctypes.Structure):
    _fields_ = [("w", ctypes.c_float), ("x", ctypes.c_float), ("y", ctypes.c_float), ("z", ctypes.c_float)]


class Filter(ctypes.Structure):
    """textbook_madgwick and textbook_mahony: a quaternion and one gain."""
    _fields_ = [("quaternion", Quat), ("gain", ctypes.c_float)]


def build(folder: Path) -> ctypes.CDLL:
    library = folder / "libtextbook.so"
    wrapper = folder / "inverse_sqrt.c"
    wrapper.write_text('#include "textbook.h"\nfloat inverse_sqrt(float x) { return textbook_inverse_sqrt(x); }\n')
    subprocess.run(["gcc", "-O2", "-std=c99", "-shared", "-fPIC", "-I", str(REPO / "core" / "include"),
                    "-I", str(HERE), str(HERE / "textbook_madgwick.c"), str(HERE / "textbook_mahony.c"),
                    str(wrapper), "-o", str(library)], check=True)
    lib = ctypes.CDLL(str(library))
    for name in ("textbook_madgwick_update", "textbook_madgwick_unit_norm_update", "textbook_mahony_update"):
        function = getattr(lib, name)
        function.argtypes = [ctypes.POINTER(Filter), Vec3, Vec3, ctypes.c_void_p, ctypes.c_float]
        function.restype = ctypes.c_uint32
    lib.inverse_sqrt.argtypes = [ctypes.c_float]
    lib.inverse_sqrt.restype = ctypes.c_float
    return lib


def multiply(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def madgwick_reference(q, gyr, acc, dt, beta):
    """Madgwick 2010, IMU case: q += (1/2 q (x) gyr - beta J^T f / |J^T f|) dt, normalised."""
    w, x, y, z = q
    rate = 0.5 * multiply(q, [0.0, *gyr])
    if np.any(acc != 0):
        a = acc / np.linalg.norm(acc)
        f = np.array([2 * (x * z - w * y) - a[0], 2 * (w * x + y * z) - a[1], 2 * (0.5 - x * x - y * y) - a[2]])
        jacobian = np.array([[-2 * y, 2 * z, -2 * w, 2 * x], [2 * x, 2 * w, 2 * z, 2 * y], [0, -4 * x, -4 * y, 0]])
        gradient = jacobian.T @ f
        rate = rate - beta * gradient / np.linalg.norm(gradient)
    out = q + rate * dt
    return out / np.linalg.norm(out)


def mahony_reference(q, gyr, acc, dt, kp):
    """Mahony et al. 2008, explicit complementary filter, kp only."""
    w, x, y, z = q
    a = acc / np.linalg.norm(acc)
    v = np.array([2 * (x * z - w * y), 2 * (w * x + y * z), w * w - x * x - y * y + z * z])
    omega = gyr + kp * np.cross(a, v)
    out = q + 0.5 * multiply(q, [0.0, *omega]) * dt
    return out / np.linalg.norm(out)


def run_c(function, q, gyr, acc, dt, gain):
    state = Filter(Quat(*q), gain)
    function(ctypes.byref(state), Vec3(*gyr), Vec3(*acc), None, dt)
    out = np.array([state.quaternion.w, state.quaternion.x, state.quaternion.y, state.quaternion.z])
    return out / np.linalg.norm(out)


def worst_differences(lib, trials: int) -> dict[str, float]:
    rng = np.random.default_rng(2026)
    worst = {"madgwick": 0.0, "madgwick |q|=1 form": 0.0, "mahony": 0.0, "madgwick, a = 0": 0.0}
    for trial in range(trials):
        q = rng.normal(size=4)
        q = (q / np.linalg.norm(q)).astype(np.float32).astype(float)
        gyr = rng.normal(0, 2, 3).astype(np.float32).astype(float)
        acc = rng.normal(0, 6, 3).astype(np.float32).astype(float)
        dt, beta, kp = 0.0035, 0.3, 2.0
        cases = [("madgwick", lib.textbook_madgwick_update, madgwick_reference, acc, beta),
                 ("madgwick |q|=1 form", lib.textbook_madgwick_unit_norm_update, madgwick_reference, acc, beta),
                 ("mahony", lib.textbook_mahony_update, mahony_reference, acc, kp)]
        if trial % 10 == 0:
            cases.append(("madgwick, a = 0", lib.textbook_madgwick_update, madgwick_reference, np.zeros(3), beta))
        for name, function, reference, a, gain in cases:
            difference = np.abs(run_c(function, q, gyr, a, dt, gain) - reference(q, gyr, a, dt, gain)).max()
            worst[name] = max(worst[name], float(difference))
    return worst


def worst_inverse_sqrt_error(lib) -> float:
    values = np.geomspace(1e-6, 1e6, 4001).astype(np.float32)
    return max(abs(lib.inverse_sqrt(float(v)) * np.sqrt(float(v)) - 1.0) for v in values)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=500)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="imufuse-textbook-") as tmp:
        lib = build(Path(tmp))
        worst = worst_differences(lib, args.trials)
        inverse_sqrt_error = worst_inverse_sqrt_error(lib)
    failed = [name for name, d in worst.items() if not d <= DIRECTION_TOLERANCE]
    for name, d in worst.items():
        print(f"{name:<22} largest difference from the numpy step: {d:.2e} (tolerance {DIRECTION_TOLERANCE:g})")
    print(f"approximate inverse square root: largest relative error {inverse_sqrt_error:.2e} over 1e-6..1e6 "
          f"(tolerance {INVERSE_SQRT_TOLERANCE:g})")
    if inverse_sqrt_error > INVERSE_SQRT_TOLERANCE:
        failed.append("inverse square root")
    print("all agree" if not failed else f"FAILED: {failed}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
