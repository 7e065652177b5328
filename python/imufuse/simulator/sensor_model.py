"""Error models of the board's three sensors, and the STM32F3 Discovery defaults.

One `TriaxialSensorModel` per sensor (gyroscope, accelerometer, magnetometer) turns the true
signal s (sensor frame) into readings, in this order:

    y = (I + diag(scale_factor_error) + misalignment) · s          scale and cross-axis errors
        + bias + c₁·(T - T_ref) + c₂·(T - T_ref)²                   constant and temperature bias
        + b_walk(t)                                                 bias instability (random walk)
        + n(t)                                                      white noise
    then rounded to the resolution (LSB) and clipped to ± full scale (saturation).

Units are SI: rad/s, m/s², µT. Noise conventions (stated once, used everywhere):
- `noise_density` is the one-sided amplitude spectral density of the white noise, unit/√Hz, as
  datasheets quote it. The simulated noise is white up to the Nyquist frequency, so each
  sample has standard deviation density·√(f/2) for a sampling rate f, its one-sided PSD
  (what scipy.signal.welch returns) is density², and its Allan deviation at averaging
  time τ is density/√(2τ). (Some texts call the Allan deviation at τ = 1 s the "noise
  density": that is √2 smaller than this one.)
- `bias_random_walk` K (unit/s/√Hz = unit/√s): the bias performs a random walk that starts at
  0 at the first sample; after a time t its standard deviation is K·√t. This is how the
  bias instability is modelled.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from .._scalars import STANDARD_GRAVITY  # m/s² per g, the unit the accelerometer datasheet uses
from .temperature import TemperatureProfile, TemperatureSensorModel

DEGREE = np.pi / 180.0
MICROTESLA_PER_GAUSS = 100.0


def _vector(value, name: str) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array}")
    return array


@dataclass(eq=False)
class TriaxialSensorModel:
    """The errors of one three-axis sensor (see the module docstring for the model and its units)."""

    name: str = "sensor"
    unit: str = ""
    noise_density: float = 0.0  # unit/√Hz, one-sided
    bias: np.ndarray = field(default_factory=lambda: np.zeros(3))  # unit, constant
    bias_random_walk: float = 0.0  # unit/√s
    bias_temperature_coefficient: np.ndarray = field(default_factory=lambda: np.zeros(3))  # unit/°C
    bias_temperature_quadratic: np.ndarray = field(default_factory=lambda: np.zeros(3))  # unit/°C²
    reference_temperature: float = 25.0  # °C at which the temperature bias is zero
    scale_factor_error: np.ndarray = field(default_factory=lambda: np.zeros(3))  # relative, 0.01 = +1 %
    misalignment: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # cross-axis terms, zero diagonal
    resolution: np.ndarray = field(default_factory=lambda: np.zeros(3))  # unit per digit (LSB); 0 = none
    full_scale: float = float("inf")  # unit; readings are clipped to ± this
    output_data_rate: Optional[float] = None  # Hz; None = a fresh conversion at every read

    def __post_init__(self) -> None:
        self.bias = _vector(self.bias, f"{self.name}.bias")
        self.bias_temperature_coefficient = _vector(self.bias_temperature_coefficient,
                                                    f"{self.name}.bias_temperature_coefficient")
        self.bias_temperature_quadratic = _vector(self.bias_temperature_quadratic,
                                                  f"{self.name}.bias_temperature_quadratic")
        self.scale_factor_error = _vector(self.scale_factor_error, f"{self.name}.scale_factor_error")
        self.resolution = _vector(self.resolution, f"{self.name}.resolution")
        self.misalignment = np.array(self.misalignment, dtype=np.float64)
        if self.misalignment.shape != (3, 3) or not np.all(np.isfinite(self.misalignment)):
            raise ValueError(f"{self.name}.misalignment must be a finite 3x3 matrix")
        if np.any(np.diag(self.misalignment) != 0):
            raise ValueError(f"{self.name}.misalignment must have a zero diagonal (use scale_factor_error)")
        for attribute in ("noise_density", "bias_random_walk", "reference_temperature"):
            if not np.isfinite(getattr(self, attribute)):
                raise ValueError(f"{self.name}.{attribute} must be finite")
        if self.noise_density < 0 or self.bias_random_walk < 0 or np.any(self.resolution < 0):
            raise ValueError(f"{self.name}: noise_density, bias_random_walk and resolution must be >= 0")
        if not (self.full_scale > 0):
            raise ValueError(f"{self.name}.full_scale must be positive (inf for no limit), got {self.full_scale}")
        if self.output_data_rate is not None and not (np.isfinite(self.output_data_rate) and self.output_data_rate > 0):
            raise ValueError(f"{self.name}.output_data_rate must be a positive number of Hz or None")

    def __eq__(self, other) -> bool:
        # Field by field (the numpy arrays make the generated __eq__ ambiguous).
        return isinstance(other, TriaxialSensorModel) and self.to_dict() == other.to_dict()

    @classmethod
    def ideal(cls, name: str = "sensor", unit: str = "") -> "TriaxialSensorModel":
        return cls(name=name, unit=unit)

    def transform(self) -> np.ndarray:
        """The 3x3 matrix (I + scale-factor errors + misalignment) applied to the true signal."""
        return np.eye(3) + np.diag(self.scale_factor_error) + self.misalignment

    def conversions(self, time: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """When the sensor converted what is read at `time`: (conversion times, index per read).

        With an output data rate, the sensor converts at k / output_data_rate on its own clock
        and a read returns the latest conversion (reads between two conversions repeat a value).
        """
        if self.output_data_rate is None:
            return time, np.arange(len(time))
        latest = np.floor(time * self.output_data_rate + 1e-9)
        unique, index = np.unique(latest, return_inverse=True)
        return unique / self.output_data_rate, index.reshape(-1)

    def measure(self, truth: np.ndarray, time: np.ndarray, temperature: np.ndarray,
                noise_generator: np.random.Generator, walk_generator: np.random.Generator
                ) -> Tuple[np.ndarray, int]:
        """Readings (N, 3) for true signals `truth` (N, 3) at conversion times `time` (N,).

        Returns the readings and how many samples hit the full scale on some axis.
        """
        readings = np.einsum("ij,nj->ni", self.transform(), truth)
        offset = temperature - self.reference_temperature
        readings += self.bias
        readings += np.outer(offset, self.bias_temperature_coefficient)
        readings += np.outer(offset * offset, self.bias_temperature_quadratic)
        readings += self.random_walk(time, walk_generator)
        readings += self.white_noise(time, noise_generator)
        return self.digitise(readings)

    def random_walk(self, time: np.ndarray, generator: np.random.Generator) -> np.ndarray:
        """The bias random walk at `time`: 0 at the first sample, independent N(0, K²·dt) steps."""
        steps = generator.standard_normal((len(time), 3))
        intervals = np.diff(time, prepend=time[:1])
        return np.cumsum(steps * (self.bias_random_walk * np.sqrt(intervals))[:, None], axis=0)

    def white_noise(self, time: np.ndarray, generator: np.random.Generator) -> np.ndarray:
        """White noise of the set density, for samples taken at the mean rate of `time`."""
        samples = generator.standard_normal((len(time), 3))
        if len(time) < 2:
            return samples * 0.0
        rate = (len(time) - 1) / (time[-1] - time[0])
        return samples * (self.noise_density * np.sqrt(rate / 2.0))

    def digitise(self, readings: np.ndarray) -> Tuple[np.ndarray, int]:
        """Round to the resolution, clip to the full scale; returns the readings and the saturated count."""
        quantised = self.resolution > 0
        if np.any(quantised):
            step = np.where(quantised, self.resolution, 1.0)
            readings = np.where(quantised, np.round(readings / step) * step, readings)
            # The largest reading is the last whole digit within the full scale.
            limit = np.where(quantised, np.floor(self.full_scale / step + 1e-9) * step, self.full_scale)
        else:
            limit = np.full(3, self.full_scale)
        saturated = np.abs(readings) >= limit
        return np.clip(readings, -limit, limit), int(np.count_nonzero(saturated.any(axis=1)))

    def to_dict(self) -> dict:
        """Plain numbers and lists (JSON-safe; an infinite full scale is None)."""
        return {
            "name": self.name,
            "unit": self.unit,
            "noise_density": self.noise_density,
            "bias": self.bias.tolist(),
            "bias_random_walk": self.bias_random_walk,
            "bias_temperature_coefficient": self.bias_temperature_coefficient.tolist(),
            "bias_temperature_quadratic": self.bias_temperature_quadratic.tolist(),
            "reference_temperature": self.reference_temperature,
            "scale_factor_error": self.scale_factor_error.tolist(),
            "misalignment": self.misalignment.tolist(),
            "resolution": self.resolution.tolist(),
            "full_scale": None if np.isinf(self.full_scale) else float(self.full_scale),
            "output_data_rate": self.output_data_rate,
        }


# ---- STM32F3 Discovery (board revisions B/C: L3GD20 + LSM303DLHC) --------------------------

# L3GD20 datasheet (ST DocID022116), table 3 "Mechanical characteristics": sensitivity per full
# scale, mdps/digit.
L3GD20_SENSITIVITY_MDPS = {250: 8.75, 500: 17.5, 2000: 70.0}
# LSM303DLHC datasheet (ST DocID018771), table 3: linear acceleration sensitivity in
# high-resolution (12-bit) mode, mg/digit, per full scale in g.
LSM303DLHC_ACCELERATION_SENSITIVITY_MG = {2: 1.0, 4: 2.0, 8: 4.0, 16: 12.0}
# LSM303DLHC datasheet, table 3 / register CRB_REG_M: magnetic gain, LSB/gauss (x and y, z).
LSM303DLHC_MAGNETIC_GAIN = {
    1.3: (1100.0, 980.0), 1.9: (855.0, 760.0), 2.5: (670.0, 600.0), 4.0: (450.0, 400.0),
    4.7: (400.0, 355.0), 5.6: (330.0, 295.0), 8.1: (230.0, 205.0),
}


def l3gd20(full_scale_dps: int = 500) -> TriaxialSensorModel:
    """The L3GD20 gyroscope (rad/s).

    From its datasheet: sensitivity (and hence the LSB) per full scale; rate noise density
    0.03 dps/√Hz; zero-rate level change with temperature up to ±0.03 dps/°C (the slopes below
    lie within it). Assumptions (not datasheet figures): the constant zero-rate offsets
    (about 1 dps: the datasheet allows ±15 dps at 500 dps), the bias random walk, the scale
    and cross-axis errors (fractions of a percent).
    """
    if full_scale_dps not in L3GD20_SENSITIVITY_MDPS:
        raise ValueError(f"L3GD20 full scales are {sorted(L3GD20_SENSITIVITY_MDPS)} dps, got {full_scale_dps}")
    lsb = L3GD20_SENSITIVITY_MDPS[full_scale_dps] * 1e-3 * DEGREE
    return TriaxialSensorModel(
        name="gyroscope (L3GD20)",
        unit="rad/s",
        noise_density=0.03 * DEGREE,
        bias=np.array([0.8, -1.2, 0.5]) * DEGREE,
        bias_random_walk=3e-4 * DEGREE,
        bias_temperature_coefficient=np.array([0.02, -0.015, 0.025]) * DEGREE,
        scale_factor_error=np.array([0.006, -0.004, 0.008]),
        misalignment=np.array([[0.0, 0.004, -0.003], [-0.002, 0.0, 0.005], [0.003, -0.004, 0.0]]),
        resolution=np.full(3, lsb),
        full_scale=full_scale_dps * DEGREE,
    )


def lsm303dlhc_accelerometer(full_scale_g: int = 2) -> TriaxialSensorModel:
    """The LSM303DLHC accelerometer (m/s²), high-resolution mode.

    From its datasheet: sensitivity per full scale (1 mg/digit at ±2 g); zero-g level change
    with temperature ±0.5 mg/°C (the slopes below lie within it); typical zero-g offset
    ±60 mg (the offsets below lie within it); noise density 220 µg/√Hz (specified at ±2 g in
    normal mode, ODR 1.344 kHz; used here for every range and mode). Assumptions: bias random
    walk, scale and cross-axis errors.
    """
    if full_scale_g not in LSM303DLHC_ACCELERATION_SENSITIVITY_MG:
        raise ValueError(
            f"LSM303DLHC accelerometer full scales are {sorted(LSM303DLHC_ACCELERATION_SENSITIVITY_MG)} g, "
            f"got {full_scale_g}"
        )
    milli_g = 1e-3 * STANDARD_GRAVITY
    return TriaxialSensorModel(
        name="accelerometer (LSM303DLHC)",
        unit="m/s^2",
        noise_density=220e-6 * STANDARD_GRAVITY,
        bias=np.array([20.0, -30.0, 40.0]) * milli_g,
        bias_random_walk=2e-5 * STANDARD_GRAVITY,
        bias_temperature_coefficient=np.array([0.2, -0.3, 0.4]) * milli_g,
        scale_factor_error=np.array([0.008, -0.005, 0.012]),
        misalignment=np.array([[0.0, 0.003, -0.002], [0.002, 0.0, 0.004], [-0.003, 0.002, 0.0]]),
        resolution=np.full(3, LSM303DLHC_ACCELERATION_SENSITIVITY_MG[full_scale_g] * milli_g),
        full_scale=full_scale_g * STANDARD_GRAVITY,
    )


def lsm303dlhc_magnetometer(full_scale_gauss: float = 1.3) -> TriaxialSensorModel:
    """The LSM303DLHC magnetometer (µT).

    From its datasheet: gain per full scale, 1100 LSB/gauss for x and y and 980 LSB/gauss for z
    at ±1.3 gauss (1 gauss = 100 µT). The datasheet gives no noise density that we know of:
    0.04 µT/√Hz (0.3 µT per sample at 100 Hz) is an assumption, as are the hard-iron offsets
    (constant bias, from the board's own parts; small, as after a rough calibration: an
    uncalibrated board can be off by tens of µT) and the soft-iron errors (scale and
    cross-axis). On overflow the real chip reports -4096 rather than clipping; here the
    reading is clipped. Users have reported that real parts have the x/y and z gains the
    other way round; we have not checked that, and follow the datasheet.
    """
    if full_scale_gauss not in LSM303DLHC_MAGNETIC_GAIN:
        raise ValueError(f"LSM303DLHC magnetometer full scales are {sorted(LSM303DLHC_MAGNETIC_GAIN)} gauss, "
                         f"got {full_scale_gauss}")
    gain_xy, gain_z = LSM303DLHC_MAGNETIC_GAIN[full_scale_gauss]
    return TriaxialSensorModel(
        name="magnetometer (LSM303DLHC)",
        unit="uT",
        noise_density=0.04,
        bias=np.array([1.0, -1.5, 0.8]),
        scale_factor_error=np.array([0.02, -0.015, 0.01]),
        misalignment=np.array([[0.0, 0.01, -0.005], [0.01, 0.0, 0.008], [-0.005, 0.008, 0.0]]),
        resolution=MICROTESLA_PER_GAUSS / np.array([gain_xy, gain_xy, gain_z]),
        full_scale=full_scale_gauss * MICROTESLA_PER_GAUSS,
    )


@dataclass
class SensorModel:
    """The board: its three sensors, its temperature, its thermometer and its sampling clock.

    `rate` is the board's read-out rate (the seed's 10 ms timer interrupt: 100 Hz), used
    when `simulate(rate=None)`. `timestamp_jitter` (s) is the largest deviation of a read's
    time from the regular grid (uniform in ± jitter; the first read is at t = 0); the
    recording's `time` holds the actual read times, so a filter using those dt stays exact.
    `magnetometer` None: the recording has no magnetometer.
    """

    gyroscope: TriaxialSensorModel = field(default_factory=lambda: TriaxialSensorModel.ideal("gyroscope", "rad/s"))
    accelerometer: TriaxialSensorModel = field(
        default_factory=lambda: TriaxialSensorModel.ideal("accelerometer", "m/s^2"))
    magnetometer: Optional[TriaxialSensorModel] = field(
        default_factory=lambda: TriaxialSensorModel.ideal("magnetometer", "uT"))
    temperature: TemperatureProfile = field(default_factory=lambda: TemperatureProfile.constant(25.0))
    temperature_sensor: TemperatureSensorModel = field(
        default_factory=lambda: TemperatureSensorModel(resolution=0.0))
    timestamp_jitter: float = 0.0  # s
    rate: float = 100.0  # Hz
    name: str = "ideal"

    def __post_init__(self) -> None:
        for attribute in ("gyroscope", "accelerometer"):
            if not isinstance(getattr(self, attribute), TriaxialSensorModel):
                raise TypeError(f"SensorModel.{attribute} must be a TriaxialSensorModel")
        if self.magnetometer is not None and not isinstance(self.magnetometer, TriaxialSensorModel):
            raise TypeError("SensorModel.magnetometer must be a TriaxialSensorModel or None")
        if not (np.isfinite(self.timestamp_jitter) and self.timestamp_jitter >= 0):
            raise ValueError(f"SensorModel.timestamp_jitter must be >= 0 s, got {self.timestamp_jitter}")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"SensorModel.rate must be a positive number of Hz, got {self.rate}")

    @classmethod
    def ideal(cls) -> "SensorModel":
        """No errors at all: readings equal the true signals, times are the regular grid, 25 °C."""
        return cls()

    @classmethod
    def stm32f3_discovery(cls, gyroscope_full_scale_dps: int = 500, accelerometer_full_scale_g: int = 2,
                          magnetometer_full_scale_gauss: float = 1.3) -> "SensorModel":
        """The STM32F3 Discovery: L3GD20 gyro (500 dps), LSM303DLHC accelerometer (±2 g) and magnetometer (±1.3 gauss).

        Read at 100 Hz by a timer interrupt; the reads' timestamps jitter by up to ±0.5 ms (an
        assumption: interrupt latency and the I2C/SPI transfers); warm-up 22 -> 30 °C; the
        temperature is the L3GD20's reading (1 °C steps).
        """
        return cls(
            gyroscope=l3gd20(gyroscope_full_scale_dps),
            accelerometer=lsm303dlhc_accelerometer(accelerometer_full_scale_g),
            magnetometer=lsm303dlhc_magnetometer(magnetometer_full_scale_gauss),
            temperature=TemperatureProfile(start=22.0, end=30.0, time_constant=300.0),
            temperature_sensor=TemperatureSensorModel(resolution=1.0),
            timestamp_jitter=0.5e-3,
            rate=100.0,
            name="stm32f3_discovery",
        )

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "rate": self.rate,
            "timestamp_jitter": self.timestamp_jitter,
            "gyroscope": self.gyroscope.to_dict(),
            "accelerometer": self.accelerometer.to_dict(),
            "magnetometer": None if self.magnetometer is None else self.magnetometer.to_dict(),
            "temperature": self.temperature.to_dict(),
            "temperature_sensor": self.temperature_sensor.to_dict(),
        }
