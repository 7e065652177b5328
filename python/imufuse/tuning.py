"""Finding the one parameter setting of a filter that is best over a set of trials (the seed's "optimal
weight M"; BROAD's TAGP, "trial-agnostic general parameters": one setting for all trials, scored by the mean
error over them).

The search: a coarse grid over the given bounds (log-spaced where the lower bound is positive and the bounds
span a factor of 10 or more), then a bounded local search from the best grid point (Brent's bounded method for
one parameter, after a finer grid around the best point; Nelder-Mead with bounds for more; scipy.optimize), in log coordinates where the grid is
log-spaced. Objective values are computed in parallel over trials and grid points (multiprocessing).

Note on the classic filter: its weight M is applied once per sample, so the optimum depends on the sample rate
(time constant about dt / M); an M tuned on BROAD (285.714 Hz) is not the M for a 100 Hz board.
"""
from __future__ import annotations

import math
import multiprocessing
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from imufuse.evaluation import Estimator, evaluate, evaluate_trial, imufuse_estimator, sensor_data
from imufuse.recording import Recording

# An estimator factory: (method, params) -> Estimator. The default runs imufuse.estimate.
EstimatorFactory = Callable[[str, Mapping[str, Any]], Estimator]

LOG_SPAN = 10.0  # bounds spanning at least this factor (with a positive lower bound) are searched in log scale
REFINE = 4  # one parameter: the fine grid has 2·REFINE + 1 points over the two coarse cells around the best


@dataclass
class ParameterRange:
    name: str
    low: float
    high: float
    log: Optional[bool] = None  # None: decide from the bounds

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"parameter {self.name}: need finite bounds LO < HI, got {self.low}:{self.high}")
        if self.log is None:
            self.log = self.low > 0 and self.high / self.low >= LOG_SPAN
        elif self.log and self.low <= 0:
            raise ValueError(f"parameter {self.name}: log scale needs a positive lower bound")

    def to_unit(self, value: float) -> float:
        """The value's position in [0, 1] between the bounds (in log scale if the range is)."""
        if self.log:
            return math.log(value / self.low) / math.log(self.high / self.low)
        return (value - self.low) / (self.high - self.low)

    def from_unit(self, unit: float) -> float:
        unit = min(max(unit, 0.0), 1.0)
        if self.log:
            return float(self.low * (self.high / self.low) ** unit)
        return float(self.low + unit * (self.high - self.low))

    def grid(self, count: int) -> np.ndarray:
        return np.array([self.from_unit(u) for u in np.linspace(0.0, 1.0, count)])


def parse_range(text: str) -> ParameterRange:
    """'NAME=LO:HI' (append ':log' or ':lin' to force the scale) -> ParameterRange."""
    name, sep, bounds = text.partition("=")
    parts = bounds.split(":")
    if not sep or not name.strip() or len(parts) not in (2, 3):
        raise ValueError(f"expected NAME=LO:HI, got {text!r}")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise ValueError(f"bounds of {name!r} are not numbers: {bounds!r}") from None
    log = None
    if len(parts) == 3:
        if parts[2] not in ("log", "lin"):
            raise ValueError(f"scale of {name!r} must be 'log' or 'lin', got {parts[2]!r}")
        log = parts[2] == "log"
    return ParameterRange(name.strip(), low, high, log)


@dataclass
class TuningResult:
    method: str
    mag: bool
    names: list[str]
    optimum: dict[str, float]
    error: float  # the mean `metric` over the trials at the optimum, degrees
    metric: str
    fixed: dict[str, Any]
    log_scaled: list[bool]
    grid_points: list[list[float]] = field(default_factory=list)
    grid_values: list[float] = field(default_factory=list)
    evaluations: int = 0  # objective evaluations (each over all trials)
    refused: int = 0  # of them, settings the filter refused (counted as infinitely bad)
    refusal: str = ""  # why the first one was refused
    trials: list[dict[str, Any]] = field(default_factory=list)  # per-trial errors at the optimum
    mean: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"method": self.method, "mag": self.mag, "metric": self.metric, "fixed": self.fixed,
                "optimum": self.optimum, "error": self.error, "mean": self.mean, "trials": self.trials,
                "evaluations": self.evaluations, "refused": self.refused,
                "grid": [{"params": dict(zip(self.names, p)), "error": v}
                         for p, v in zip(self.grid_points, self.grid_values)]}


# --- the objective, shared with worker processes ---------------------------------------------------------

_WORKER_STATE: dict[str, Any] = {}


def _init_worker(state: dict[str, Any]) -> None:
    _WORKER_STATE.clear()
    _WORKER_STATE.update(state)


def _trial_error(task: tuple[dict[str, Any], int]) -> tuple[float, Optional[str]]:
    """The metric of one trial with one parameter setting (runs in a worker), or (inf, why) for a setting the
    filter refuses (e.g. Madgwick's beta · max_dt must stay below 1)."""
    params, index = task
    state = _WORKER_STATE
    recording: Recording = state["recordings"][index]
    gyr, acc, mag = sensor_data(recording, state["mag"])
    try:
        estimator = state["factory"](state["method"], {**state["fixed"], **params})
        q_est = np.asarray(estimator(gyr, acc, mag, recording.rate), dtype=np.float64)
    except ValueError as error:
        return math.inf, str(error)
    return evaluate_trial(recording, q_est, state["mag"]).errors[state["metric"]], None


class _Objective:
    """Mean error over the trials for batches of settings, in a pool of processes (or here if workers=1)."""

    def __init__(self, state: dict[str, Any], workers: int) -> None:
        self.state = state
        self.trials = len(state["recordings"])
        self.cache: dict[tuple, float] = {}
        self.refused: dict[tuple, str] = {}  # settings the filter refused, and why
        self.pool = None
        if workers > 1:
            methods = multiprocessing.get_all_start_methods()
            context = multiprocessing.get_context("fork" if "fork" in methods else None)
            self.pool = context.Pool(workers, initializer=_init_worker, initargs=(state,))
        else:
            _init_worker(state)

    def __call__(self, batch: Sequence[dict[str, float]]) -> list[float]:
        keys = [tuple(sorted(p.items())) for p in batch]
        todo = [(k, p) for p, k in zip(batch, keys) if k not in self.cache]
        tasks = [(p, i) for _, p in todo for i in range(self.trials)]
        values = (self.pool.map(_trial_error, tasks, chunksize=1) if self.pool else list(map(_trial_error, tasks)))
        for j, (key, _) in enumerate(todo):
            results = values[j * self.trials:(j + 1) * self.trials]
            errors = [error for error, _ in results]
            reasons = [reason for _, reason in results if reason]
            if reasons:
                self.refused[key] = reasons[0]
            self.cache[key] = float(np.mean(errors)) if all(map(np.isfinite, errors)) else math.inf
        return [self.cache[k] for k in keys]

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool.join()


def default_grid_size(dimensions: int) -> int:
    """Points per parameter: 13 for one, 7 for two, 4 for more (keeps the grid under ~100 settings)."""
    return {1: 13, 2: 7}.get(dimensions, 4)


def _local_search(objective: _Objective, setting: Callable[[Sequence[float]], dict[str, float]],
                  start: np.ndarray, cell: float, tolerance: float) -> list[float]:
    """From the best grid point `start` (unit coordinates, grid spacing `cell`), the unit coordinates of a
    better setting found nearby."""
    from scipy import optimize

    dimensions = len(start)
    if dimensions == 1:
        # Real objectives are flat and a little rough near their optimum: a finer grid around the best
        # point first (evaluated in parallel), then Brent's bounded search within one fine cell of its best.
        u0 = start[0]
        fine = np.clip(np.linspace(u0 - cell, u0 + cell, 2 * REFINE + 1), 0.0, 1.0)
        fine_values = objective([setting([u]) for u in fine])
        u1 = float(fine[int(np.argmin(fine_values))])
        fine_cell = cell / REFINE
        found = optimize.minimize_scalar(
            lambda u: objective([setting([u])])[0], bounds=(max(0.0, u1 - fine_cell), min(1.0, u1 + fine_cell)),
            method="bounded", options={"xatol": tolerance})
        units = [float(found.x)]
        if objective([setting(units)])[0] > min(fine_values):
            units = [u1]
        return units
    simplex = [start] + [np.clip(start + cell / 2 * np.eye(dimensions)[k] * (1 if start[k] < 0.5 else -1), 0, 1)
                         for k in range(dimensions)]
    found = optimize.minimize(lambda u: objective([setting(u)])[0], start, method="Nelder-Mead",
                              bounds=[(0.0, 1.0)] * dimensions,
                              options={"xatol": tolerance, "fatol": 1e-4, "initial_simplex": np.array(simplex),
                                       "maxfev": 60 * dimensions})
    return list(map(float, found.x))


def tune(recordings: Sequence[Recording], method: str, ranges: Sequence[ParameterRange],
         fixed: Optional[Mapping[str, Any]] = None, use_mag: bool = True, *, grid_size: Optional[int] = None,
         workers: Optional[int] = None, metric: str = "total_rmse_deg",
         factory: EstimatorFactory = imufuse_estimator, progress: Optional[Any] = None,
         tolerance: float = 1e-3) -> TuningResult:
    """The setting of `ranges` (others `fixed`) that minimises the mean `metric` over `recordings`.

    Args:
        grid_size: points per parameter of the coarse grid (default: default_grid_size).
        workers: processes (default: the CPU count, at most 2 here: the machine is shared).
        factory: builds the estimator of a setting (default: imufuse.estimate); tests plug in known problems.
        tolerance: the local search stops when the setting moves less than this fraction of the range.
    """
    if not recordings:
        raise ValueError("no trials to tune on")
    if not ranges:
        raise ValueError("no parameter to tune: give at least one NAME=LO:HI")
    names = [r.name for r in ranges]
    fixed = dict(fixed or {})
    overlap = set(names) & set(fixed)
    if overlap:
        raise ValueError(f"parameters both tuned and fixed: {', '.join(sorted(overlap))}")
    for recording in recordings:
        sensor_data(recording, use_mag)  # fail now, not in a worker
    workers = workers or min(os.cpu_count() or 1, 2)
    grid_size = grid_size or default_grid_size(len(ranges))
    state = {"recordings": list(recordings), "method": method, "fixed": fixed, "mag": use_mag,
             "metric": metric, "factory": factory}

    def setting(units: Sequence[float]) -> dict[str, float]:
        return {r.name: r.from_unit(u) for r, u in zip(ranges, units)}

    objective = _Objective(state, workers)
    try:
        axes = np.linspace(0.0, 1.0, grid_size)
        unit_grid = np.array(np.meshgrid(*([axes] * len(ranges)), indexing="ij")).reshape(len(ranges), -1).T
        grid_settings = [setting(u) for u in unit_grid]
        grid_values = []
        for start in range(0, len(grid_settings), max(workers, 1) * 2):
            chunk = grid_settings[start:start + max(workers, 1) * 2]
            grid_values += objective(chunk)
            if progress is not None:
                for p in chunk:
                    progress.step(", ".join(f"{k}={v:.4g}" for k, v in p.items()))
        best = int(np.argmin(grid_values))
        if not math.isfinite(grid_values[best]):
            why = next(iter(objective.refused.values()), "non-finite errors")
            raise ValueError(f"{method}: no grid setting could be evaluated ({why})")
        units = _local_search(objective, setting, unit_grid[best], 1.0 / (grid_size - 1), tolerance)
        optimum = setting(units)
        error = objective([optimum])[0]
        if error > grid_values[best]:  # the local search cannot do worse than its start
            optimum, error = grid_settings[best], grid_values[best]
        evaluations = len(objective.cache)
        refused = len(objective.refused)
        first_refusal = next(iter(objective.refused.values()), "")
    finally:
        objective.close()
    if progress is not None:
        progress.close()
    at_optimum = evaluate(recordings, method, {**fixed, **optimum}, use_mag,
                          estimator=factory(method, {**fixed, **optimum}))
    return TuningResult(
        method=method, mag=use_mag, names=names, optimum=optimum, error=error, metric=metric, fixed=fixed,
        log_scaled=[bool(r.log) for r in ranges],
        grid_points=[[p[n] for n in names] for p in grid_settings], grid_values=list(map(float, grid_values)),
        evaluations=evaluations, refused=refused, refusal=first_refusal,
        trials=at_optimum.to_json()["trials"], mean=at_optimum.mean)


def format_result(result: TuningResult) -> str:
    optimum = ", ".join(f"{k}={v:.5g}" for k, v in result.optimum.items())
    fixed = (" with " + ", ".join(f"{k}={v}" for k, v in result.fixed.items())) if result.fixed else ""
    return (f"{result.method} ({'9D' if result.mag else '6D'}{fixed}) over {len(result.trials)} trials, "
            f"{result.evaluations} settings tried"
            + (f" ({result.refused} refused by the filter, e.g. {result.refusal})" if result.refused else "") + "\n"
            f"optimum: {optimum}\n"
            f"mean RMSE at the optimum: total {result.mean['total_rmse_deg']:.3f}°, heading "
            f"{result.mean['heading_rmse_deg']:.3f}°, inclination {result.mean['inclination_rmse_deg']:.3f}°")
