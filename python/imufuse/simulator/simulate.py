"""simulate() and simulate_trajectory(): a trajectory through a sensor model into a Recording."""
from __future__ import annotations

import numbers
from typing import Callable, Optional, Union

import numpy as np

from .._scalars import is_finite_real
from ..recording import Recording
from .. import numpy_quaternion as quat
from .earth import EarthModel
from .motions import MOTIONS
from .sensor_model import SensorModel, TriaxialSensorModel
from .temperature import TemperatureProfile
from .trajectory import Trajectory, TrajectoryState, as_trajectory

TemperatureArgument = Union[None, float, TemperatureProfile, Callable[[np.ndarray], np.ndarray]]

# Independent random streams, one per purpose, so that changing one setting (say, turning the
# gyro noise off) leaves every other random signal of the same seed unchanged.
_STREAMS = ("jitter", "gyroscope noise", "gyroscope walk", "accelerometer noise", "accelerometer walk",
            "magnetometer noise", "magnetometer walk", "thermometer")


def simulate(motion: Union[str, Trajectory, Callable] = "robot", seconds: float = 30.0,
             rate: Optional[float] = 100.0, seed: int = 0, sensor: Optional[SensorModel] = None,
             temperature: TemperatureArgument = None, earth: Optional[EarthModel] = None) -> Recording:
    """Simulate the board through a built-in motion (a name in MOTIONS) for `seconds` at `rate` Hz.

    sensor None: SensorModel.stm32f3_discovery(); rate None: the sensor model's rate.
    temperature None: the sensor model's profile; a number: constant °C; a TemperatureProfile;
    or a function t -> °C. earth None: EarthModel() (central Europe, declination 0).
    A Trajectory or a function t -> (q, p) may be given as `motion` (see simulate_trajectory).
    """
    if isinstance(motion, str):
        if motion not in MOTIONS:
            raise ValueError(f"unknown motion {motion!r}; the built-in motions are {', '.join(MOTIONS)}")
        seconds = _check_seconds(seconds)
        trajectory = MOTIONS[motion](seconds)
        name = motion
    else:
        trajectory = as_trajectory(motion)
        name = "custom"
    return _simulate(trajectory, name, seconds, rate, seed, sensor, temperature, earth)


def simulate_trajectory(trajectory: Union[Trajectory, Callable], seconds: float = 30.0,
                        rate: Optional[float] = 100.0, seed: int = 0, sensor: Optional[SensorModel] = None,
                        temperature: TemperatureArgument = None, earth: Optional[EarthModel] = None,
                        name: str = "custom") -> Recording:
    """Simulate the board through a user's trajectory.

    `trajectory` is a Trajectory, or a function t (array, s) -> (quaternions (N, 4) [w x y z]
    sensor -> ENU, positions (N, 3) m ENU); a function's angular velocity and acceleration are
    found by 8th-order finite differences (see FunctionTrajectory for their accuracy).
    """
    return _simulate(as_trajectory(trajectory), name, seconds, rate, seed, sensor, temperature, earth)


def _check_seconds(seconds) -> float:
    if not is_finite_real(seconds) or seconds <= 0:
        raise ValueError(f"seconds must be a positive, finite duration, got {seconds!r}")
    return float(seconds)


def _check_rate(rate, sensor: SensorModel) -> float:
    if rate is None:
        return sensor.rate
    if not is_finite_real(rate) or rate <= 0:
        raise ValueError(f"rate must be a positive, finite number of Hz, got {rate!r}")
    return float(rate)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def _temperature_profile(temperature: TemperatureArgument, sensor: SensorModel) -> Callable:
    if temperature is None:
        return sensor.temperature
    if isinstance(temperature, numbers.Real) and not isinstance(temperature, bool):
        return TemperatureProfile.constant(float(temperature))
    if callable(temperature):
        return temperature
    raise TypeError("temperature must be None, a number (°C), a TemperatureProfile or a function t -> °C")


def _sample_times(count: int, rate: float, jitter: float, generator: np.random.Generator) -> np.ndarray:
    """Regular reads at i / rate, displaced by uniform jitter in ±jitter (the first read stays at 0)."""
    if jitter >= 0.5 / rate:
        raise ValueError(
            f"timestamp jitter {jitter} s must be below half the sample period ({0.5 / rate} s) "
            "so that the times stay strictly increasing"
        )
    offsets = generator.uniform(-jitter, jitter, count) if jitter > 0 else np.zeros(count)
    offsets[0] = 0.0
    return np.arange(count) / rate + offsets


def _true_signal(kind: str, state: TrajectoryState, earth: EarthModel) -> np.ndarray:
    """The ideal reading of a sensor: body angular velocity, specific force or field, sensor frame."""
    if kind == "gyroscope":
        return state.angular_velocity
    if kind == "accelerometer":
        return quat.rotate_inverse(state.quaternion, state.acceleration + earth.specific_force_at_rest())
    return quat.rotate_inverse(state.quaternion, earth.magnetic_field_at(state.time))


def _read_sensor(kind: str, model: TriaxialSensorModel, trajectory: Trajectory, read_state: TrajectoryState,
                 temperature_of: Callable, earth: EarthModel, streams: dict):
    """Readings at the read times; with an output data rate, from the sensor's own conversions."""
    conversion_times, index = model.conversions(read_state.time)
    state = read_state if conversion_times is read_state.time else trajectory.state(conversion_times)
    temperature = np.asarray(temperature_of(conversion_times), dtype=np.float64).reshape(-1)
    if temperature.shape != conversion_times.shape or not np.all(np.isfinite(temperature)):
        raise ValueError("the temperature function must return one finite value (°C) per time")
    readings, saturated = model.measure(_true_signal(kind, state, earth), conversion_times, temperature,
                                        streams[f"{kind} noise"], streams[f"{kind} walk"])
    return readings[index], saturated


def _simulate(trajectory: Trajectory, name: str, seconds, rate, seed, sensor, temperature, earth) -> Recording:
    seconds = _check_seconds(seconds)
    seed = _check_seed(seed)
    sensor = SensorModel.stm32f3_discovery() if sensor is None else sensor
    if not isinstance(sensor, SensorModel):
        raise TypeError(f"sensor must be a SensorModel or None, got {type(sensor).__name__}")
    earth = EarthModel() if earth is None else earth
    rate = _check_rate(rate, sensor)
    count = int(round(seconds * rate))
    if count < 2:
        raise ValueError(f"{seconds} s at {rate} Hz is fewer than 2 samples")
    streams = dict(zip(_STREAMS, (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(len(_STREAMS)))))
    temperature_of = _temperature_profile(temperature, sensor)

    time = _sample_times(count, rate, sensor.timestamp_jitter, streams["jitter"])
    state = trajectory.state(time)
    gyr, gyr_saturated = _read_sensor("gyroscope", sensor.gyroscope, trajectory, state, temperature_of, earth, streams)
    acc, acc_saturated = _read_sensor("accelerometer", sensor.accelerometer, trajectory, state, temperature_of,
                                      earth, streams)
    mag, mag_saturated = None, 0
    if sensor.magnetometer is not None:
        mag, mag_saturated = _read_sensor("magnetometer", sensor.magnetometer, trajectory, state, temperature_of,
                                          earth, streams)
    true_temperature = np.asarray(temperature_of(time), dtype=np.float64).reshape(-1)
    metadata = {
        "source": "imufuse.simulator",
        "motion": name,
        "seed": seed,
        "seconds": seconds,
        "rate": rate,
        "units": {"gyr": "rad/s", "acc": "m/s^2", "mag": "uT", "temperature": "degC", "position": "m"},
        "sensor": sensor.to_dict(),
        "earth": earth.to_dict(),
        "temperature_profile": temperature_of.to_dict() if hasattr(temperature_of, "to_dict") else "custom function",
        "magnetically_disturbed_samples": int(np.count_nonzero(earth.disturbed(time))),
        "saturated_samples": {"gyroscope": gyr_saturated, "accelerometer": acc_saturated,
                              "magnetometer": mag_saturated},
    }
    return Recording(
        gyr=gyr, acc=acc, rate=rate, time=time, mag=mag,
        temperature=sensor.temperature_sensor.read(true_temperature, streams["thermometer"]),
        reference_quaternion=state.quaternion, reference_position=state.position, movement=state.moving,
        name=f"simulated_{name}_seed{seed}", metadata=metadata,
    )
