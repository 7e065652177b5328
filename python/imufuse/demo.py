"""`imufuse demo`: the whole job in under a minute, with no data and no network.

It simulates the STM32F3 Discovery board through a scripted motion (imufuse.simulator), runs every filter of
imufuse.estimate with its default settings in 9D and 6D, and the installed peers beside them, prints their
errors against the simulated truth (BROAD's metrics: imufuse.evaluation) and writes figures into a folder
(default ./out/demo). `--data PATH` does the same on real recordings (e.g. $IMUFUSE_DATA/broad).

Also `imufuse simulate --motion NAME --seconds S [--rate R] [--seed N] --out FILE`: a simulated recording,
written with imufuse.io.save (.hdf5 or .csv).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from imufuse.cli import CommandError

DEFAULT_METHODS = ("classic", "complementary", "mahony", "madgwick")
# Pure-Python peers are slow (tens of µs a sample): the demo leaves them out (imufuse eval --compare runs them).
SLOW_PEERS = ("ahrs Madgwick", "ahrs Mahony")
# The filter whose error and angles the demo plots: imufuse's own default design.
FEATURED = "complementary"


def add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", nargs="+", metavar="PATH", help="real recordings (files or folders) instead")
    parser.add_argument("--out", type=Path, metavar="DIR", help="folder for the figures (default ./out/demo)")
    parser.add_argument("--motion", default="robot", help="the simulated motion (default robot)")
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds (default 60)")
    parser.add_argument("--rate", type=float, default=100.0, help="simulated sample rate, Hz (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the simulated sensor noise (default 0)")
    parser.add_argument("--no-peers", action="store_true", help="run imufuse's filters only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and notes on stderr")


def add_simulate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--motion", required=True, help="a scripted motion (imufuse.simulator.MOTIONS)")
    parser.add_argument("--seconds", type=float, required=True, help="length, s")
    parser.add_argument("--rate", type=float, default=100.0, help="sample rate, Hz (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (default 0)")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE", help=".hdf5 or .csv")


def simulate(motion: str, seconds: float, rate: float, seed: int) -> Any:
    from imufuse import simulator

    if motion not in simulator.MOTIONS:
        raise CommandError(f"unknown motion {motion!r}; the motions are: {', '.join(simulator.MOTIONS)}")
    if not (seconds > 0 and rate > 0):
        raise CommandError("--seconds and --rate must be positive")
    return simulator.simulate(motion=motion, seconds=seconds, rate=rate, seed=seed)


def run_simulate(args: argparse.Namespace) -> int:
    from imufuse import io

    recording = simulate(args.motion, args.seconds, args.rate, args.seed)
    if not recording.name:
        recording.name = args.out.stem
    args.out.parent.mkdir(parents=True, exist_ok=True)
    io.save(recording, args.out)
    print(f"wrote {args.out}: {len(recording)} samples, {recording.duration:.1f} s at {recording.rate:g} Hz "
          f"({args.motion}, seed {args.seed})")
    return 0


def output_folder(requested: Path | None) -> Path:
    """The folder for figures: as asked, else ./out/demo, else (read-only working folder) a temporary one."""
    folder = requested or Path("out") / "demo"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return folder
    except OSError:
        if requested:
            raise CommandError(f"cannot create {folder}") from None
    return Path(tempfile.mkdtemp(prefix="imufuse-demo-"))


def method_names() -> Sequence[str]:
    try:
        from imufuse.estimate import METHODS

        return tuple(METHODS)
    except ImportError:
        return DEFAULT_METHODS


def run_all(trials: Sequence[Any], peers: dict[str, Any], quiet: bool) -> list[Any]:
    """Every imufuse method in 9D (where the trials have a magnetometer) and 6D, then the peers."""
    from imufuse import evaluation
    from imufuse.progress import Progress

    mags = [True, False] if all(t.mag is not None for t in trials) else [False]
    runs = [(name, None, mag) for name in method_names() for mag in mags]
    runs += [(name, estimator, mag) for name, estimator in peers.items() for mag in mags]
    results = []
    with Progress(len(runs) * len(trials), "demo", enabled=not quiet) as progress:
        for name, estimator, mag in runs:
            label = f"{name if estimator else 'imufuse ' + name} {'9D' if mag else '6D'}"
            results.append(evaluation.evaluate(trials, name, {}, mag, estimator=estimator, keep=True,
                                               progress=progress, label=label))
    return results


def format_summary(results: Sequence[Any]) -> str:
    width = max(len(r.label) for r in results)
    lines = [f"{'method':<{width}}  {'total':>7}  {'heading':>7}  {'incl.':>7}   (mean RMSE over trials, degrees)"]
    for result in results:
        mean = result.mean
        lines.append(f"{result.label:<{width}}  {mean['total_rmse_deg']:7.2f}  {mean['heading_rmse_deg']:7.2f}  "
                     f"{mean['inclination_rmse_deg']:7.2f}")
    return "\n".join(lines)


def write_figures(folder: Path, trials: Sequence[Any], results: Sequence[Any]) -> int:
    """For the first trial: the total error of every method over time (9D, 6D), and error and angles of
    imufuse's own default filter; for all trials: the mean error per group and method."""
    from imufuse import plots

    first = trials[0]
    count = 0
    for dimensions in ("9D", "6D"):
        chosen = [r for r in results if r.label.endswith(dimensions)]
        if chosen:
            plots.methods_over_time(first, chosen, folder / f"methods_{dimensions}.png",
                                    title=f"total error, {dimensions}: {first.name}")
            count += 1
    main = next(r for r in results if r.label.startswith(f"imufuse {FEATURED}"))
    trial = main.trials[0]
    plots.error_over_time(first, trial.series, folder / f"{FEATURED}_error.png", f"{main.label}: {first.name}")
    plots.euler_angles(first, trial.estimate, folder / f"{FEATURED}_euler.png", trial.series.heading_offset,
                       f"{main.label}: {first.name}")
    plots.group_bars(results, getattr(trials, "groups", []), folder / "methods_mean.png")
    return count + 3


def magnetometer_note(recording: Any) -> str:
    """Why 9D can be worse than 6D on the simulated board: its magnetometer is simulated uncalibrated."""
    try:
        bias = np.asarray(recording.metadata["sensor"]["magnetometer"]["bias"], dtype=float)
        earth = recording.metadata["earth"]
        horizontal = float(earth["magnetic_intensity"]) * np.cos(np.radians(float(earth["magnetic_dip"])))
    except (KeyError, TypeError, ValueError):
        return ""
    if not np.any(bias):
        return ""
    # A constant offset b on a horizontal field H turns the measured north by up to asin(|b| / H).
    worst = float(np.degrees(np.arcsin(min(1.0, float(np.linalg.norm(bias)) / horizontal))))
    return (f"note: the simulated magnetometer is uncalibrated (hard-iron bias {np.round(bias, 2).tolist()} uT against a "
            f"{horizontal:.1f} uT horizontal field: up to {worst:.0f} deg of heading error in 9D until it is calibrated)")


def run_demo(args: argparse.Namespace) -> int:
    started = time.monotonic()
    if args.data:
        from imufuse.evaluation_command import load

        trials = load(args.data, args.quiet)
        source = f"{len(trials)} recorded trial(s) from {', '.join(args.data)}"
    else:
        recording = simulate(args.motion, args.seconds, args.rate, args.seed)
        recording.name = recording.name or f"simulated_{args.motion}"
        trials = [recording]
        source = (f"the simulated board: motion {args.motion!r}, {args.seconds:g} s at {args.rate:g} Hz, "
                  f"seed {args.seed}")
    peers: dict[str, Any] = {}
    if not args.no_peers:
        from imufuse.comparison import installed_peers

        peers, notes = installed_peers()
        slow = [name for name in SLOW_PEERS if name in peers]
        peers = {k: v for k, v in peers.items() if k not in SLOW_PEERS}
        if slow:
            notes.append(f"{', '.join(slow)} left out (pure Python, slow): imufuse eval --compare runs them")
        if not args.quiet:
            for note in notes:
                print(f"note: {note}", file=sys.stderr)
    print(f"imufuse demo on {source}")
    results = run_all(trials, peers, args.quiet)
    print(format_summary(results))
    note = magnetometer_note(trials[0])
    if note:
        print(note)
    folder = output_folder(args.out)
    count = write_figures(folder, trials, results)
    print(f"wrote {count} figures into {folder.resolve()} ({time.monotonic() - started:.1f} s in all)")
    return 0
