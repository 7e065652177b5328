#!/usr/bin/env python3
"""Host speed benchmark: imufuse's filters against VQF, x-io Fusion (imufusion) and ahrs, on the
same BROAD trial in one run. Prints ns/sample and the ratio to VQF's batch update.

    python bench/run.py [--trial NAME] [--repeats 5] [--ahrs-samples 2000] [--json out.json]

What is measured (best of --repeats, process CPU time, one thread):
  * batch: a whole trial in one call (imufuse ``Filter.update(N x 3 arrays)``, VQF ``updateBatch``);
  * streaming: one call per sample from a Python loop over pre-extracted rows (imufuse
    ``update(row, row)``, VQF ``update``, imufusion ``update``/``update_no_magnetometer``, ahrs
    ``updateIMU``/``updateMARG``); ns per call, including the loop's own ~30-60 ns.
ahrs is pure Python and slow: it runs on the first --ahrs-samples samples only.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np

DEFAULT_TRIAL = "06_undisturbed_fast_rotation_A"


def read_trial(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """gyr (rad/s), acc (m/s^2), mag (uT), rate (Hz) of a BROAD trial ($IMUFUSE_DATA/broad), C-contiguous
    float64, read by imufuse's own reader."""
    from imufuse import datasets, io

    folder = datasets.broad_dir()
    path = next((folder / f"{name}{suffix}" for suffix in (".hdf5", ".mat") if (folder / f"{name}{suffix}").exists()),
                None)
    if path is None:
        sys.exit(f"BROAD trial {name!r} not found in {folder} (set {datasets.DATA_VARIABLE})")
    recording = io.load(path)
    gyr, acc, mag = (np.ascontiguousarray(x, dtype=np.float64) for x in (recording.gyr, recording.acc, recording.mag))
    return gyr, acc, mag, recording.rate


def best_time(run: Callable[[], object], repeats: int) -> float:
    """CPU seconds of the fastest of `repeats` runs. CPU time of this process, not wall clock:
    on a shared machine the time spent waiting for a core is not the code's."""
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


class Table:
    def __init__(self, vqf_batch_ns: dict[str, float]) -> None:
        self.rows: list[dict[str, object]] = []
        self.vqf = vqf_batch_ns

    def add(self, library: str, method: str, mode: str, kind: str, ns: float, samples: int) -> None:
        ratio = ns / self.vqf[mode] if mode in self.vqf else float("nan")
        self.rows.append(dict(library=library, method=method, mode=mode, kind=kind,
                              ns_per_sample=ns, ratio_to_vqf_batch=ratio, samples=samples))
        print(f"{library:10s} {method:14s} {mode:3s} {kind:10s} {ns:10.1f} ns/sample "
              f"{ratio:8.3f} x VQF   ({samples} samples)", flush=True)


def bench_imufuse(table: Table, gyr, acc, mag, rate, repeats, stream_samples) -> None:
    import imufuse

    for method, cls in imufuse.METHODS.items():
        for mode, m in (("6D", None), ("9D", mag)):
            for precision in ("float64", "float32"):
                def run(precision=precision, m=m):
                    cls(rate, precision=precision).update(gyr, acc, m)
                ns = best_time(run, repeats) / len(gyr) * 1e9
                table.add("imufuse", f"{method}/{precision[-2:]}", mode, "batch", ns, len(gyr))
    # streaming: one compiled call per sample
    rows_g = list(gyr[:stream_samples])
    rows_a = list(acc[:stream_samples])
    rows_m = list(mag[:stream_samples])
    lists_g = [r.tolist() for r in rows_g]
    lists_a = [r.tolist() for r in rows_a]
    for method in ("madgwick", "complementary"):
        cls = imufuse.METHODS[method]

        def stream6(cls=cls):
            update = cls(rate).update
            for g, a in zip(rows_g, rows_a):
                update(g, a)

        def stream9(cls=cls):
            update = cls(rate).update
            for g, a, m in zip(rows_g, rows_a, rows_m):
                update(g, a, m)

        def stream_lists(cls=cls):
            update = cls(rate).update
            for g, a in zip(lists_g, lists_a):
                update(g, a)

        table.add("imufuse", method, "6D", "stream", best_time(stream6, repeats) / stream_samples * 1e9,
                  stream_samples)
        table.add("imufuse", method, "9D", "stream", best_time(stream9, repeats) / stream_samples * 1e9,
                  stream_samples)
        table.add("imufuse", method, "6D", "stream/list", best_time(stream_lists, repeats) / stream_samples * 1e9,
                  stream_samples)


def bench_vqf_batch(gyr, acc, mag, rate, repeats) -> dict[str, float]:
    from vqf import VQF

    result = {}
    for mode, m in (("6D", None), ("9D", mag)):
        def run(m=m):
            VQF(1.0 / rate).updateBatch(gyr, acc, m)
        result[mode] = best_time(run, repeats) / len(gyr) * 1e9
    return result


def bench_vqf_stream(table: Table, gyr, acc, mag, rate, repeats, n) -> None:
    from vqf import VQF

    rows = [(gyr[i].copy(), acc[i].copy(), mag[i].copy()) for i in range(n)]

    def stream6():
        v = VQF(1.0 / rate)
        for g, a, _ in rows:
            v.update(g, a)

    def stream9():
        v = VQF(1.0 / rate)
        for g, a, m in rows:
            v.update(g, a, m)

    table.add("vqf", "VQF", "6D", "stream", best_time(stream6, repeats) / n * 1e9, n)
    table.add("vqf", "VQF", "9D", "stream", best_time(stream9, repeats) / n * 1e9, n)


def bench_imufusion(table: Table, gyr, acc, mag, rate, repeats, n) -> Optional[str]:
    try:
        import imufusion
    except ImportError as e:
        return str(e)
    # Fusion takes deg/s and g
    g_deg = np.degrees(gyr[:n])
    a_g = acc[:n] / 9.81
    rows = [(g_deg[i].copy(), a_g[i].copy(), mag[i].copy()) for i in range(n)]
    dt = 1.0 / rate

    def make():
        f = imufusion.Ahrs()
        f.set_sample_period(dt)
        return f

    def stream6():
        f = make()
        for g, a, _ in rows:
            f.update_no_magnetometer(g, a)

    def stream9():
        f = make()
        for g, a, m in rows:
            f.update(g, a, m)

    table.add("imufusion", "Fusion", "6D", "stream", best_time(stream6, repeats) / n * 1e9, n)
    table.add("imufusion", "Fusion", "9D", "stream", best_time(stream9, repeats) / n * 1e9, n)
    return None


def bench_ahrs(table: Table, gyr, acc, mag, rate, repeats, n) -> Optional[str]:
    try:
        from ahrs.filters import Madgwick, Mahony
    except ImportError as e:
        return str(e)
    dt = 1.0 / rate
    q_start = np.array([1.0, 0.0, 0.0, 0.0])
    for name, cls in (("madgwick", Madgwick), ("mahony", Mahony)):
        def stream6(cls=cls):
            f, q = cls(frequency=rate), q_start
            for i in range(n):
                q = f.updateIMU(q, gyr[i], acc[i], dt=dt)

        def stream9(cls=cls):
            f, q = cls(frequency=rate), q_start
            for i in range(n):
                q = f.updateMARG(q, gyr[i], acc[i], mag[i], dt=dt)

        table.add("ahrs", name, "6D", "stream", best_time(stream6, max(1, repeats // 2)) / n * 1e9, n)
        table.add("ahrs", name, "9D", "stream", best_time(stream9, max(1, repeats // 2)) / n * 1e9, n)
    return None


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trial", default=DEFAULT_TRIAL, help="BROAD trial name (default %(default)s)")
    parser.add_argument("--repeats", type=int, default=5, help="runs per case, best is kept (default %(default)s)")
    parser.add_argument("--stream-samples", type=int, default=20000, help="samples for streaming (default %(default)s)")
    parser.add_argument("--ahrs-samples", type=int, default=2000, help="samples for ahrs (default %(default)s)")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON here")
    args = parser.parse_args(argv)

    gyr, acc, mag, rate = read_trial(args.trial)
    stream_samples = min(args.stream_samples, len(gyr))
    ahrs_samples = min(args.ahrs_samples, len(gyr))
    print(f"trial {args.trial}: {len(gyr)} samples at {rate:.3f} Hz; python {platform.python_version()}, "
          f"{platform.machine()}, {os.cpu_count()} cpus")
    vqf_batch = bench_vqf_batch(gyr, acc, mag, rate, args.repeats)
    table = Table(vqf_batch)
    print(f"{'library':10s} {'method':14s} {'':3s} {'kind':10s} {'time':>10s}")
    for mode, ns in vqf_batch.items():
        table.add("vqf", "VQF", mode, "batch", ns, len(gyr))
    bench_imufuse(table, gyr, acc, mag, rate, args.repeats, stream_samples)
    bench_vqf_stream(table, gyr, acc, mag, rate, args.repeats, stream_samples)
    for problem in (bench_imufusion(table, gyr, acc, mag, rate, args.repeats, stream_samples),
                    bench_ahrs(table, gyr, acc, mag, rate, args.repeats, ahrs_samples)):
        if problem:
            print(f"skipped: {problem}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(dict(trial=args.trial, rate=rate, rows=table.rows), indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
