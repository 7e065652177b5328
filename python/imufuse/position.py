"""Position of a foot-mounted IMU: the seed's "integrate the acceleration twice", with the corrections
that make it work on a foot (docs/position.md).

    from imufuse.position import track
    result = track(recording)                     # or track((gyr, acc, rate))
    result.position[-1], result.distance, result.stationary

The pipeline, in order:

1. The sensor's own gravity norm: the median accelerometer norm over the samples whose gyro norm is
   below the stance threshold (absorbs the accelerometer's scale error, which would otherwise leave
   a constant vertical acceleration).
2. Stance (foot-flat) detection: the core's one-sample test ``imufuse.is_stationary`` (|gyr| small and
   | |acc| - g | small), made steady by two durations (hysteresis in time): moving runs shorter than
   ``max_stance_gap`` inside a stance are bridged, and still runs shorter than
   ``min_stance_duration`` are dropped.
3. Orientation from one of the filters of :func:`imufuse.estimate` (default "complementary", 6D), fed
   the recording's real time steps and the gyro minus its bias (the median gyro over the stance
   samples, where the foot is still).
4. Gravity removed in the earth frame and the acceleration integrated twice by the C core's
   dead reckoning (``imufuse.DeadReckoning``: trapezoidal rule), with a zero-velocity update (ZUPT) at
   every stance sample (Foxlin 2005, see below).
5. Linear velocity drift removal over each swing: at the first stance sample after a swing the true
   velocity is zero, so the integrated velocity there, ``v_end``, is the error accumulated during the
   swing. Most of it comes from an acceleration error that is nearly constant over the 0.4-0.7 s of
   a swing (the gravity left by a small tilt error, an accelerometer bias), whose velocity error grows
   linearly from zero at the swing's start ``t0`` to ``v_end`` at its end ``t1``. It is removed as
   ``v(t) -= v_end (t - t0) / (t1 - t0)``, and from the position its integral
   ``p(t) -= v_end (t - t0)^2 / (2 (t1 - t0))`` (exact for the trapezoidal integration of a velocity
   linear in time).

ZUPT: E. Foxlin, "Pedestrian tracking with shoe-mounted inertial sensors", IEEE Computer Graphics
and Applications 25(6), 38-46, 2005: during each stance phase the foot is at rest, so the velocity
is known to be zero; the velocity error is reset there and the position error grows only during the
swings, linearly in the number of steps instead of with the cube of time. The linear drift removal
over the swing is the same knowledge used backwards in time (smoothing the swing the measurement
ends), as also done in x-io's Gait-Tracking example.

Limits: with a 6D filter the heading is the gyro's integral and drifts with the gyro bias (a bias
of 0.1 deg/s turns the path 4 deg in 40 s); the vertical position drifts by the small error left per
swing, which nothing corrects (no barometer, no floor constraint).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np

from ._scalars import STANDARD_GRAVITY, is_finite_real
from .estimate import METHODS
from .recording import Recording

__all__ = ["track", "TrackResult", "find_stance", "align_heading", "DEFAULT_STANCE"]

#: The stance detector's settings, chosen from the physics of walking and MEMS sensors (docs/position.md):
#: - max_gyro_norm 0.5 rad/s (29 deg/s): a flat foot turns at well under it (tremor, the rolling of the
#:   heel-strike and push-off are above it), a swinging foot at 5-10 rad/s; a MEMS gyro's noise
#:   (~0.01 rad/s per sample) and its uncompensated bias (< 0.05 rad/s) are far below it.
#: - max_accelerometer_deviation 1.0 m/s^2 (0.1 g): a foot at rest measures g to its noise (~0.02
#:   m/s^2); a swing has several m/s^2 of linear acceleration for most of its duration.
#: - min_stance_duration 0.1 s: foot-flat lasts 0.2-0.6 s in walking; a shorter still moment is a
#:   zero crossing of the swing's acceleration and rotation, not a rest.
#: - max_stance_gap 0.05 s: a moving run shorter than this inside a stance is a tap or a noise spike
#:   (a swing lasts 0.3 s or more).
#: - swing_margin 0 s: how much each swing is widened at both ends (the stance shrinks), for feet
#:   whose swing starts so gently that the detector sees it late (the velocity gained before would be
#:   zeroed); on the simulator it changes nothing, so it is off by default.
DEFAULT_STANCE: dict[str, float] = {
    "max_gyro_norm": 0.5,
    "max_accelerometer_deviation": 1.0,
    "min_stance_duration": 0.1,
    "max_stance_gap": 0.05,
    "swing_margin": 0.0,
}

#: The shortest recording tracked: a stance, a step and a stance need more than this, s.
MIN_DURATION = 0.5


@dataclass
class TrackResult:
    """The output of :func:`track`; row i is the state after sample i.

    Attributes:
        time: (N,) s.
        position: (N, 3) m, ENU, from the first sample.
        velocity: (N, 3) m/s, ENU (zero at stance, drift removed over the swings).
        stationary: (N,) bool, the stance samples (zero-velocity updates).
        orientation: (N, 4) [w, x, y, z] sensor -> ENU from the filter.
        gravity_norm: m/s^2, the sensor's own, subtracted along up.
        swing_end_velocity: (S, 3) m/s, the velocity error removed at the end of each swing.
        swings: (S, 2) int, the first and last sample index of each swing (the last is the first
            stance sample after it).
        rejected_samples: samples the dead reckoning did not use (non-finite acc, bad dt).
        open_swing: True when the recording ends in motion (that last swing is not corrected).
        method, params: the filter and its settings; stance: the detector's settings.
        gyro_bias: (3,) rad/s, subtracted from the gyro before the filter.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    stationary: np.ndarray
    orientation: np.ndarray
    gravity_norm: float
    swing_end_velocity: np.ndarray
    swings: np.ndarray
    rejected_samples: int
    open_swing: bool
    method: str
    params: dict[str, Any] = field(default_factory=dict)
    stance: dict[str, float] = field(default_factory=dict)
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def final_displacement(self) -> np.ndarray:
        """(3,) m, the last position minus the first: the loop-closure error of a walk that ends where it began."""
        return self.position[-1] - self.position[0]

    @property
    def final_horizontal_displacement(self) -> float:
        """m, the horizontal norm of final_displacement."""
        return float(np.hypot(*self.final_displacement[:2]))

    @property
    def distance(self) -> float:
        """m, the horizontal length of the path travelled."""
        return float(np.sum(np.hypot(*np.diff(self.position[:, :2], axis=0).T)))

    @property
    def steps(self) -> int:
        """The number of swings (strides of this foot)."""
        return int(len(self.swings))

    def summary(self) -> dict[str, Any]:
        """The figures as plain numbers (JSON-ready)."""
        return {
            "method": self.method, "params": dict(self.params), "stance": dict(self.stance),
            "samples": int(len(self.time)), "duration_s": float(self.time[-1] - self.time[0]),
            "gravity_norm": self.gravity_norm, "gyro_bias": [float(x) for x in self.gyro_bias],
            "stationary_fraction": float(np.mean(self.stationary)),
            "swings": self.steps, "distance_m": self.distance,
            "final_displacement_m": [float(x) for x in self.final_displacement],
            "final_horizontal_displacement_m": self.final_horizontal_displacement,
            "rejected_samples": self.rejected_samples, "open_swing": self.open_swing,
        }


def track(data: Union[Recording, tuple], *, method: str = "complementary",
          gravity_norm: Optional[float] = None, max_gyro_norm: float = DEFAULT_STANCE["max_gyro_norm"],
          max_accelerometer_deviation: float = DEFAULT_STANCE["max_accelerometer_deviation"],
          min_stance_duration: float = DEFAULT_STANCE["min_stance_duration"],
          max_stance_gap: float = DEFAULT_STANCE["max_stance_gap"],
          swing_margin: float = DEFAULT_STANCE["swing_margin"], gyro_bias: Any = "stance",
          **params: Any) -> TrackResult:
    """Position, velocity and stance of a foot-mounted IMU recording (see the module docstring).

    Args:
        data: a Recording (its time stamps give the steps), or (gyr, acc, rate) with (N, 3) arrays
            in rad/s and m/s^2 and rate in Hz (steps 1 / rate).
        method: an :func:`imufuse.estimate` method (6D: the magnetometer is not used; indoors near
            steel it would disturb the heading more than help).
        gravity_norm: m/s^2; None: the sensor's own (median |acc| where |gyr| < max_gyro_norm).
        max_gyro_norm, max_accelerometer_deviation, min_stance_duration, max_stance_gap,
            swing_margin: the stance detector (see DEFAULT_STANCE for why these values).
        gyro_bias: rad/s subtracted from the gyro before the filter: "stance" (default): the median
            gyro over the stance samples (the foot is still there, so the gyro reads its bias; this
            slows the 6D heading drift), None: none, or a (3,) vector.
        **params: the filter's settings (e.g. ``tau_accelerometer=5.0``). For "complementary",
            accelerometer_rejection defaults to max_accelerometer_deviation / gravity_norm.

    Bad samples follow the core's policy: a non-finite gyro row holds the orientation, a non-finite
    accelerometer row is not integrated (the position is held) and is never a stance sample; the
    next usable row is integrated over the time since the last usable one, so a short run of bad
    rows in a swing is bridged (the acceleration taken as linear across it) instead of lost.

    Raises:
        ValueError: unknown method, bad shapes, a recording shorter than MIN_DURATION, no usable
            sample, no stance detected (the velocity could never be reset), a bad threshold.
    """
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"unknown method {method!r}; the methods are: {', '.join(METHODS)}")
    gyr, acc, time, rate = _inputs(data)
    stance = _check_stance_settings(max_gyro_norm, max_accelerometer_deviation, min_stance_duration,
                                    max_stance_gap, swing_margin)
    if len(time) < 2 or time[-1] - time[0] < MIN_DURATION:
        if len(time) < 2:
            raise ValueError(f"the recording has {len(time)} samples; tracking needs at least {MIN_DURATION} s")
        raise ValueError(f"the recording lasts {time[-1] - time[0]:.3f} s; tracking needs at least "
                         f"{MIN_DURATION} s (a stance, a step and a stance)")
    usable = np.all(np.isfinite(gyr), axis=1) & np.all(np.isfinite(acc), axis=1)
    if not usable.any():
        raise ValueError("no usable sample: every row has a NaN or Inf in gyr or acc")
    gravity = _gravity_norm(gyr, acc, usable, gravity_norm, max_gyro_norm)
    steps = _time_steps(time, rate)
    stationary = find_stance(gyr, acc, time, gravity_norm=gravity, **stance)
    if not stationary.any():
        raise ValueError("no stance detected: the foot is never still (|gyr| <= "
                         f"{max_gyro_norm} rad/s and ||acc| - {gravity:.3f}| <= {max_accelerometer_deviation} m/s^2 "
                         f"for {min_stance_duration} s); zero-velocity updates are impossible")
    bias = _gyro_bias(gyr, stationary & usable, gyro_bias)
    filter_settings = dict(params)
    if method == "complementary":
        # A swinging foot's accelerometer measures its motion, not gravity: the same bound as the
        # stance test keeps the swing's accelerations out of the inclination.
        filter_settings.setdefault("accelerometer_rejection", max_accelerometer_deviation / gravity)
    orientation = METHODS[method](rate, **filter_settings).update(gyr - bias, acc, None, steps)
    position, velocity, swings, swing_end, rejected, open_swing = _integrate(
        orientation, acc, time, steps, stationary, gravity)
    return TrackResult(time=time, position=position, velocity=velocity, stationary=stationary,
                       orientation=orientation, gravity_norm=gravity, swing_end_velocity=swing_end,
                       swings=swings, rejected_samples=rejected, open_swing=open_swing, method=method,
                       params=filter_settings, stance=stance, gyro_bias=bias)


def find_stance(gyr: Any, acc: Any, time: Any, *, gravity_norm: float = STANDARD_GRAVITY,
                max_gyro_norm: float = DEFAULT_STANCE["max_gyro_norm"],
                max_accelerometer_deviation: float = DEFAULT_STANCE["max_accelerometer_deviation"],
                min_stance_duration: float = DEFAULT_STANCE["min_stance_duration"],
                max_stance_gap: float = DEFAULT_STANCE["max_stance_gap"],
                swing_margin: float = DEFAULT_STANCE["swing_margin"]) -> np.ndarray:
    """(N,) bool: the samples where the foot is still.

    The core's one-sample test, then: moving runs inside a stance shorter than max_stance_gap (s)
    are bridged, and still runs shorter than min_stance_duration (s) are dropped. A non-finite
    sample is never still (the core's test), but a short run of them inside a stance is bridged.
    """
    from . import _core

    gyr = np.asarray(gyr, dtype=np.float64)
    acc = np.asarray(acc, dtype=np.float64)
    time = np.asarray(time, dtype=np.float64).reshape(-1)
    still = np.asarray(_core.is_stationary(gyr, acc, gravity_norm=gravity_norm, max_gyro_norm=max_gyro_norm,
                                           max_accelerometer_deviation=max_accelerometer_deviation), dtype=bool)
    still = _fill_short_runs(still, time, value=False, shorter_than=max_stance_gap, inner_only=True)
    still = _fill_short_runs(still, time, value=True, shorter_than=min_stance_duration, inner_only=False)
    return _widen_swings(still, time, swing_margin)


def _widen_swings(still: np.ndarray, time: np.ndarray, margin: float) -> np.ndarray:
    """Every moving run grows by `margin` seconds at both ends (the stance shrinks)."""
    if margin <= 0:
        return still
    out = still.copy()
    for start, stop, run_value in _runs(still):
        if run_value:
            continue
        first = np.searchsorted(time, time[start] - margin, side="left")
        last = np.searchsorted(time, time[stop - 1] + margin, side="right")
        out[first:last] = False
    return out


def _runs(mask: np.ndarray) -> np.ndarray:
    """(R, 3) int: start, stop (exclusive) and value of every run of equal values in a bool mask."""
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    starts = np.concatenate(([0], edges))
    stops = np.concatenate((edges, [len(mask)]))
    return np.column_stack((starts, stops, mask[starts].astype(np.int64)))


def _fill_short_runs(mask: np.ndarray, time: np.ndarray, *, value: bool, shorter_than: float,
                     inner_only: bool) -> np.ndarray:
    """Runs of `value` lasting less than shorter_than seconds take the other value. A run's duration
    counts its samples' time steps (from the sample before it to its last). inner_only: leave runs
    that touch either end of the recording (a gap there is not between two stances)."""
    out = mask.copy()
    for start, stop, run_value in _runs(mask):
        if bool(run_value) != value or (inner_only and (start == 0 or stop == len(mask))):
            continue
        duration = time[stop - 1] - time[start - 1] if start > 0 else time[stop - 1] - time[0]
        if duration < shorter_than:
            out[start:stop] = not value
    return out


def _inputs(data: Union[Recording, tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    if isinstance(data, Recording):
        return data.gyr, data.acc, np.asarray(data.time, dtype=np.float64), data.rate
    if not (isinstance(data, tuple) and len(data) == 3):
        raise ValueError("track() takes a Recording or a tuple (gyr, acc, rate)")
    gyr, acc, rate = data
    if not is_finite_real(rate) or rate <= 0:
        raise ValueError(f"rate must be a positive, finite number of Hz, got {rate!r}")
    recording = Recording(gyr=gyr, acc=acc, rate=float(rate))  # checks the shapes and row counts
    return recording.gyr, recording.acc, np.asarray(recording.time), recording.rate


def _check_stance_settings(*values: float) -> dict[str, float]:
    names = ("max_gyro_norm", "max_accelerometer_deviation", "min_stance_duration", "max_stance_gap", "swing_margin")
    settings = {}
    for name, value in zip(names, values):
        if not is_finite_real(value) or value < 0:
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        settings[name] = float(value)
    return settings


def _gravity_norm(gyr: np.ndarray, acc: np.ndarray, usable: np.ndarray, given: Optional[float],
                  max_gyro_norm: float) -> float:
    """The given norm, or the median |acc| over the samples that are still by the gyro alone (the
    accelerometer test needs the norm, so it cannot be used to find it); the standard gravity if
    the gyro is never still."""
    if given is not None:
        if not is_finite_real(given) or given <= 0:
            raise ValueError(f"gravity_norm must be a positive, finite number of m/s^2, got {given!r}")
        return float(given)
    still = usable.copy()
    still[usable] = np.linalg.norm(gyr[usable], axis=1) <= max_gyro_norm
    if not still.any():
        return STANDARD_GRAVITY
    return float(np.median(np.linalg.norm(acc[still], axis=1)))


def _gyro_bias(gyr: np.ndarray, still: np.ndarray, given: Any) -> np.ndarray:
    if given is None or (isinstance(given, str) and given.lower() == "none"):
        return np.zeros(3)
    if isinstance(given, str):
        if given != "stance":
            raise ValueError(f"gyro_bias must be 'stance', None or a (3,) vector, got {given!r}")
        # The median, not the mean: the heel-strike and push-off edges of a stance still turn a little.
        return np.median(gyr[still], axis=0) if still.any() else np.zeros(3)
    bias = np.asarray(given, dtype=np.float64)
    if bias.shape != (3,) or not np.all(np.isfinite(bias)):
        raise ValueError(f"gyro_bias must be a finite (3,) vector, got {given!r}")
    return bias


def _time_steps(time: np.ndarray, rate: float) -> np.ndarray:
    """Per-sample dt: the first sample gets 1 / rate (it has no predecessor)."""
    return np.concatenate(([1.0 / rate], np.diff(time)))


def _integrate(orientation: np.ndarray, acc: np.ndarray, time: np.ndarray, steps: np.ndarray,
               stationary: np.ndarray, gravity: float):
    """The C dead reckoning over alternating chunks: a swing through the first stance sample after
    it (where the swing's velocity error is read, then removed), and the rest of the stance (a ZUPT
    after every sample). A recording that starts in motion starts from velocity zero."""
    from . import _core

    n = len(time)
    steps = _bridging_steps(acc, time, steps)
    reckoning = _core.DeadReckoning(None, gravity_norm=gravity)
    position = np.zeros((n, 3))
    velocity = np.zeros((n, 3))
    swings: list[tuple[int, int]] = []
    swing_end: list[np.ndarray] = []
    open_swing = False
    done = 0  # samples before this one are integrated
    for start, stop, still in _runs(stationary):
        if still:
            if done < stop:
                chunk = slice(done, stop)
                position[chunk], velocity[chunk] = reckoning.update(
                    orientation[chunk], acc[chunk], steps[chunk], zero_velocity=np.ones(stop - done, dtype=bool),
                    return_velocity=True)
                done = stop
            continue
        last = min(stop, n - 1)  # the first stance sample after the swing (or the recording's end)
        chunk = slice(start, last + 1)
        position[chunk], velocity[chunk] = reckoning.update(orientation[chunk], acc[chunk], steps[chunk],
                                                            return_velocity=True)
        done = last + 1
        if stop >= n:
            open_swing = True  # no stance after it: its velocity error is unknown
            break
        begin = start - 1 if start > 0 else 0  # the velocity is zero after this sample
        removed = velocity[last].copy()
        _remove_linear_drift(position, velocity, time, begin, last, removed)
        swings.append((start, last))
        swing_end.append(removed)
        reckoning.velocity = np.zeros(3)
        reckoning.position = position[last]
    return (position, velocity, np.array(swings, dtype=np.int64).reshape(-1, 2),
            np.array(swing_end, dtype=np.float64).reshape(-1, 3), _count_rejected(acc, steps), open_swing)


def _bridging_steps(acc: np.ndarray, time: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """The dead reckoning skips a non-finite accelerometer row (the core's policy) and would then
    integrate the next row over its own dt only, losing the skipped time from the swing; give each
    usable row instead the time since the previous usable one, so the trapezoid bridges the gap
    (the acceleration is taken as linear across it). Rejected rows keep their dt (unused)."""
    usable = np.flatnonzero(np.all(np.isfinite(acc), axis=1))
    bridged = steps.copy()
    if len(usable) > 1:
        bridged[usable[1:]] = time[usable[1:]] - time[usable[:-1]]
    return bridged


def _remove_linear_drift(position: np.ndarray, velocity: np.ndarray, time: np.ndarray, begin: int, last: int,
                         error: np.ndarray) -> None:
    """The velocity error grows linearly from 0 at time[begin] to `error` at time[last]: subtract it,
    and its integral (a parabola) from the position; in place, rows begin+1 .. last."""
    rows = slice(begin + 1, last + 1)
    duration = time[last] - time[begin]
    if duration <= 0:
        return
    elapsed = (time[rows] - time[begin])[:, None]
    velocity[rows] -= error * elapsed / duration
    position[rows] -= error * elapsed ** 2 / (2.0 * duration)
    velocity[last] = 0.0  # exactly zero, not to rounding: the foot is at rest


def _count_rejected(acc: np.ndarray, steps: np.ndarray) -> int:
    """The samples the dead reckoning does not use (its policy): non-finite acc, dt <= 0 or non-finite."""
    bad = ~np.all(np.isfinite(acc), axis=1) | ~np.isfinite(steps) | (steps <= 0)
    return int(np.count_nonzero(bad))


def align_heading(position: Any, reference: Any) -> tuple[np.ndarray, float]:
    """A 6D path compared with a reference: its heading is unobservable (one constant offset), so
    rotate `position` about up (through the origin, where both start) by the angle that best fits
    `reference` in least squares. Returns (the rotated (N, 3) path, the angle in rad)."""
    p = np.asarray(position, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    # The 2-D Procrustes rotation: the angle of sum(r_i * conj(p_i)) with points as complex numbers.
    angle = float(np.angle(np.sum((r[:, 0] + 1j * r[:, 1]) * (p[:, 0] - 1j * p[:, 1]))))
    c, s = np.cos(angle), np.sin(angle)
    rotated = p.copy()
    rotated[:, 0] = c * p[:, 0] - s * p[:, 1]
    rotated[:, 1] = s * p[:, 0] + c * p[:, 1]
    return rotated, angle
