/*
 * lsm303dlhc.c - LSM303DLHC accelerometer + magnetometer driver (register
 * map, identity check and the reasons for the defaults: lsm303dlhc.h).
 */
#include "lsm303dlhc.h"

#include <string.h>

/* Accelerometer bits (its registers are the shared block of st_mems.h). */
#define CTRL_REG4_HIGH_RESOLUTION 0x08u
#define FIFO_CTRL_STREAM_MODE 0x80u        /* FM[1:0] = 10 */
/* Sub-address bit 7: auto-increment (datasheet 5.1.1). */
#define ACCELEROMETER_AUTO_INCREMENT 0x80u

/* Magnetometer registers (datasheet Table 17). */
#define MAGNETOMETER_CRA_REG 0x00u
#define MAGNETOMETER_CRB_REG 0x01u
#define MAGNETOMETER_MR_REG 0x02u
#define MAGNETOMETER_SR_REG 0x09u
#define MAGNETOMETER_IRA_REG 0x0Au
#define MAGNETOMETER_TEMP_OUT_H 0x31u
#define MAGNETOMETER_TEMP_OUT_L 0x32u
#define CRA_TEMPERATURE_ENABLE 0x80u
#define MR_CONTINUOUS 0x00u
#define SR_DATA_READY 0x01u
/* An overflowed axis reads F000h. */
#define MAGNETOMETER_OVERFLOW (-4096)


/* ---- rates and scales ---- */

imufuse_real lsm303dlhc_accelerometer_rate_hz(lsm303dlhc_accelerometer_rate rate) {
    switch (rate) {
    case LSM303DLHC_ACCELEROMETER_1_HZ: return IMUFUSE_R(1.0);
    case LSM303DLHC_ACCELEROMETER_10_HZ: return IMUFUSE_R(10.0);
    case LSM303DLHC_ACCELEROMETER_25_HZ: return IMUFUSE_R(25.0);
    case LSM303DLHC_ACCELEROMETER_50_HZ: return IMUFUSE_R(50.0);
    case LSM303DLHC_ACCELEROMETER_100_HZ: return IMUFUSE_R(100.0);
    case LSM303DLHC_ACCELEROMETER_200_HZ: return IMUFUSE_R(200.0);
    case LSM303DLHC_ACCELEROMETER_400_HZ: return IMUFUSE_R(400.0);
    case LSM303DLHC_ACCELEROMETER_1344_HZ: return IMUFUSE_R(1344.0);
    }
    return IMUFUSE_R(0.0);
}

imufuse_real lsm303dlhc_magnetometer_rate_hz(lsm303dlhc_magnetometer_rate rate) {
    switch (rate) {
    case LSM303DLHC_MAGNETOMETER_0_75_HZ: return IMUFUSE_R(0.75);
    case LSM303DLHC_MAGNETOMETER_1_5_HZ: return IMUFUSE_R(1.5);
    case LSM303DLHC_MAGNETOMETER_3_HZ: return IMUFUSE_R(3.0);
    case LSM303DLHC_MAGNETOMETER_7_5_HZ: return IMUFUSE_R(7.5);
    case LSM303DLHC_MAGNETOMETER_15_HZ: return IMUFUSE_R(15.0);
    case LSM303DLHC_MAGNETOMETER_30_HZ: return IMUFUSE_R(30.0);
    case LSM303DLHC_MAGNETOMETER_75_HZ: return IMUFUSE_R(75.0);
    case LSM303DLHC_MAGNETOMETER_220_HZ: return IMUFUSE_R(220.0);
    }
    return IMUFUSE_R(0.0);
}

/* mg per LSB of the 12-bit value (datasheet Table 3, LA_So); 0 if unknown. */
static imufuse_real accelerometer_milli_g_per_lsb(lsm303dlhc_accelerometer_range range) {
    switch (range) {
    case LSM303DLHC_ACCELEROMETER_2_G: return IMUFUSE_R(1.0);
    case LSM303DLHC_ACCELEROMETER_4_G: return IMUFUSE_R(2.0);
    case LSM303DLHC_ACCELEROMETER_8_G: return IMUFUSE_R(4.0);
    case LSM303DLHC_ACCELEROMETER_16_G: return IMUFUSE_R(12.0);
    }
    return IMUFUSE_R(0.0);
}

/* Gain in LSB/gauss (datasheet Table 75); 0 if unknown. */
static imufuse_real magnetometer_gain_xy(lsm303dlhc_magnetometer_range range) {
    static const imufuse_real gain[8] = {0, 1100, 855, 670, 450, 400, 330, 230};
    return (unsigned)range < 8u ? gain[range] : IMUFUSE_R(0.0);
}

static imufuse_real magnetometer_gain_z(lsm303dlhc_magnetometer_range range) {
    static const imufuse_real gain[8] = {0, 980, 760, 600, 400, 355, 295, 205};
    return (unsigned)range < 8u ? gain[range] : IMUFUSE_R(0.0);
}

/*
 * m/s^2 per count of the 16-bit output word. The data are left-justified:
 * the 12-bit value is word / 16, so one count of the word is 1/16 of the
 * datasheet's mg/LSB. Scaling the whole word (instead of shifting it right)
 * keeps the sign right without an implementation-defined shift of a
 * negative number, and is exact whatever the low bits hold.
 */
static imufuse_real acceleration_per_count(lsm303dlhc_accelerometer_range range) {
    return accelerometer_milli_g_per_lsb(range) * IMUFUSE_R(0.001) * IMUFUSE_STANDARD_GRAVITY /
           IMUFUSE_R(16.0);
}

/* ---- settings ---- */

static lsm303dlhc_accelerometer_rate accelerometer_rate_at_least(imufuse_real hz) {
    static const lsm303dlhc_accelerometer_rate rates[] = {
        LSM303DLHC_ACCELEROMETER_1_HZ,   LSM303DLHC_ACCELEROMETER_10_HZ,
        LSM303DLHC_ACCELEROMETER_25_HZ,  LSM303DLHC_ACCELEROMETER_50_HZ,
        LSM303DLHC_ACCELEROMETER_100_HZ, LSM303DLHC_ACCELEROMETER_200_HZ,
        LSM303DLHC_ACCELEROMETER_400_HZ, LSM303DLHC_ACCELEROMETER_1344_HZ};
    size_t index;
    for (index = 0; index < sizeof rates / sizeof rates[0]; index++) {
        if (lsm303dlhc_accelerometer_rate_hz(rates[index]) >= hz) {
            return rates[index];
        }
    }
    return LSM303DLHC_ACCELEROMETER_1344_HZ;
}

static lsm303dlhc_magnetometer_rate magnetometer_rate_at_most(imufuse_real hz) {
    int code;
    for (code = (int)LSM303DLHC_MAGNETOMETER_220_HZ; code > 0; code--) {
        if (lsm303dlhc_magnetometer_rate_hz((lsm303dlhc_magnetometer_rate)code) <= hz) {
            break;
        }
    }
    return (lsm303dlhc_magnetometer_rate)code;
}

lsm303dlhc_settings lsm303dlhc_default_settings(uint32_t loop_rate_hz) {
    lsm303dlhc_settings settings;
    uint32_t loop = loop_rate_hz ? loop_rate_hz : 100u;
    imufuse_real loop_hz = (imufuse_real)loop;
    settings.accelerometer_rate = accelerometer_rate_at_least(IMUFUSE_R(4.0) * loop_hz);
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_4_G;
    settings.high_resolution = 1;
    settings.block_data_update = 1;
    settings.accelerometer_fifo = 1;
    settings.accelerometer_fifo_watermark = st_mems_watermark(
        (uint32_t)lsm303dlhc_accelerometer_rate_hz(settings.accelerometer_rate), loop);
    settings.magnetometer_rate = magnetometer_rate_at_most(loop_hz);
    settings.magnetometer_range = LSM303DLHC_MAGNETOMETER_1_9_GAUSS;
    settings.temperature_sensor = 1;
    settings.temperature_offset_celsius = IMUFUSE_R(0.0);
    return settings;
}

static int settings_are_valid(const lsm303dlhc_settings *settings) {
    return lsm303dlhc_accelerometer_rate_hz(settings->accelerometer_rate) > IMUFUSE_R(0.0) &&
           accelerometer_milli_g_per_lsb(settings->accelerometer_range) > IMUFUSE_R(0.0) &&
           lsm303dlhc_magnetometer_rate_hz(settings->magnetometer_rate) > IMUFUSE_R(0.0) &&
           magnetometer_gain_xy(settings->magnetometer_range) > IMUFUSE_R(0.0) &&
           settings->accelerometer_fifo_watermark <= ST_MEMS_FIFO_SRC_LEVEL_MASK &&
           IMUFUSE_IS_FINITE(settings->temperature_offset_celsius);
}

/* ---- identity and configuration ---- */

static st_mems_port accelerometer_port(const imufuse_bus *bus) {
    st_mems_port port;
    port.bus = *bus;
    port.device = LSM303DLHC_ACCELEROMETER_ADDRESS;
    port.read_flag = 0;
    port.auto_increment_flag = ACCELEROMETER_AUTO_INCREMENT;
    return port;
}

/* The magnetometer increments by itself: no flag bits. */
static st_mems_port magnetometer_port(const imufuse_bus *bus) {
    st_mems_port port;
    port.bus = *bus;
    port.device = LSM303DLHC_MAGNETOMETER_ADDRESS;
    port.read_flag = 0;
    port.auto_increment_flag = 0;
    return port;
}

/* The identity check of lsm303dlhc.h through the two ports. */
static imufuse_sensor_status check_identity(const st_mems_port *magnetometer,
                                            const st_mems_port *accelerometer) {
    static const uint8_t expected[3] = {'H', '4', '3'};
    uint8_t identification[3];
    uint8_t control1;
    imufuse_sensor_status status =
        st_mems_read(magnetometer, MAGNETOMETER_IRA_REG, identification, 3);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (identification[0] != expected[0] || identification[1] != expected[1] ||
        identification[2] != expected[2]) {
        return IMUFUSE_SENSOR_WRONG_IDENTITY;
    }
    /* The accelerometer has no identification register: it must at least
     * acknowledge its address (a NACK is returned as such). */
    return st_mems_read(accelerometer, ST_MEMS_REGISTER_CTRL_REG1, &control1, 1);
}

imufuse_sensor_status lsm303dlhc_check_identity(const imufuse_bus *bus) {
    st_mems_port magnetometer, accelerometer;
    if (!st_mems_bus_is_usable(bus)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    magnetometer = magnetometer_port(bus);
    accelerometer = accelerometer_port(bus);
    return check_identity(&magnetometer, &accelerometer);
}

/* The shared control block (st_mems_configure), no interrupt routed
 * (CTRL_REG3_A = 0), the output rate last. */
static imufuse_sensor_status configure_accelerometer(lsm303dlhc *device) {
    uint8_t control1 = (uint8_t)(((unsigned)device->settings.accelerometer_rate << 4) |
                                 ST_MEMS_CTRL_REG1_ALL_AXES);
    return st_mems_configure(&device->accelerometer, control1, 0, &device->configuration);
}

static imufuse_sensor_status configure_magnetometer(lsm303dlhc *device) {
    const lsm303dlhc_settings *s = &device->settings;
    const st_mems_port *port = &device->magnetometer;
    uint8_t cra = (uint8_t)(((unsigned)s->magnetometer_rate << 2) |
                            (s->temperature_sensor ? CRA_TEMPERATURE_ENABLE : 0u));
    uint8_t crb = (uint8_t)((unsigned)s->magnetometer_range << 5);
    imufuse_sensor_status status = st_mems_write_verified(port, MAGNETOMETER_CRA_REG, cra);
    if (status == IMUFUSE_SENSOR_OK) {
        status = st_mems_write_verified(port, MAGNETOMETER_CRB_REG, crb);
    }
    if (status == IMUFUSE_SENSOR_OK) {
        status = st_mems_write_verified(port, MAGNETOMETER_MR_REG, device->mode_register);
    }
    return status;
}

static void compute_expected_registers(lsm303dlhc *device) {
    const lsm303dlhc_settings *s = &device->settings;
    st_mems_configuration *configuration = &device->configuration;
    uint8_t block_data_update = s->block_data_update ? ST_MEMS_CTRL_REG4_BLOCK_DATA_UPDATE : 0u;
    uint8_t high_resolution = s->high_resolution ? CTRL_REG4_HIGH_RESOLUTION : 0u;
    configuration->control4 =
        (uint8_t)(((unsigned)s->accelerometer_range << 4) | block_data_update | high_resolution);
    configuration->control5 = s->accelerometer_fifo ? ST_MEMS_CTRL_REG5_FIFO_ENABLE : 0u;
    configuration->fifo_control =
        s->accelerometer_fifo ? (uint8_t)(FIFO_CTRL_STREAM_MODE | s->accelerometer_fifo_watermark)
                              : 0u;
    device->mode_register = MR_CONTINUOUS;
}

static void compute_scales(lsm303dlhc *device) {
    const lsm303dlhc_settings *s = &device->settings;
    device->acceleration_per_count = acceleration_per_count(s->accelerometer_range);
    /* counts / (LSB/gauss) = gauss; x 100 = microtesla. */
    device->field_per_count_xy = IMUFUSE_R(100.0) / magnetometer_gain_xy(s->magnetometer_range);
    device->field_per_count_z = IMUFUSE_R(100.0) / magnetometer_gain_z(s->magnetometer_range);
}

imufuse_sensor_status lsm303dlhc_init(lsm303dlhc *device, const imufuse_bus *bus,
                                      const lsm303dlhc_settings *settings) {
    imufuse_sensor_status status;
    if (device == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    device->initialised = 0;
    device->magnetometer_delivered = 0;
    if (!st_mems_bus_is_usable(bus) || settings == NULL || !settings_are_valid(settings)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    device->settings = *settings;
    device->accelerometer = accelerometer_port(bus);
    device->magnetometer = magnetometer_port(bus);
    compute_expected_registers(device);
    compute_scales(device);
    status = check_identity(&device->magnetometer, &device->accelerometer);
    if (status == IMUFUSE_SENSOR_OK) {
        status = configure_accelerometer(device);
    }
    if (status == IMUFUSE_SENSOR_OK) {
        status = configure_magnetometer(device);
    }
    device->initialised = status == IMUFUSE_SENSOR_OK;
    return status;
}

/* ---- accelerometer ---- */

imufuse_sensor_status lsm303dlhc_read_acceleration(lsm303dlhc *device,
                                                   lsm303dlhc_acceleration *sample, int *overrun) {
    if (device == NULL || !device->initialised || sample == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    return st_mems_read_per_tick(&device->accelerometer, &device->configuration,
                                 device->acceleration_per_count, &sample->acceleration, sample->raw,
                                 overrun);
}

static int fifo_is_readable(const lsm303dlhc *device, const st_mems_fifo_report *report) {
    return device != NULL && device->initialised && report != NULL &&
           device->settings.accelerometer_fifo;
}

imufuse_sensor_status lsm303dlhc_read_acceleration_fifo(lsm303dlhc *device,
                                                        lsm303dlhc_acceleration *samples,
                                                        size_t capacity,
                                                        st_mems_fifo_report *report) {
    int16_t raw[ST_MEMS_FIFO_DEPTH][3];
    size_t index;
    imufuse_sensor_status status;
    if (!fifo_is_readable(device, report) || (samples == NULL && capacity > 0)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    if (capacity > ST_MEMS_FIFO_DEPTH) {
        capacity = ST_MEMS_FIFO_DEPTH;
    }
    status = st_mems_read_fifo(&device->accelerometer, device->configuration.fifo_control, raw,
                               capacity, report);
    for (index = 0; index < report->samples_read; index++) {
        samples[index].acceleration = st_mems_scaled(raw[index], device->acceleration_per_count);
        memcpy(samples[index].raw, raw[index], sizeof samples[index].raw);
    }
    return status;
}

imufuse_sensor_status lsm303dlhc_read_mean_acceleration(lsm303dlhc *device,
                                                        imufuse_vec3 *mean_acceleration,
                                                        st_mems_fifo_report *report) {
    int16_t newest[3];
    if (!fifo_is_readable(device, report) || mean_acceleration == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    return st_mems_read_fifo_mean(&device->accelerometer, device->configuration.fifo_control,
                                  device->acceleration_per_count, mean_acceleration, newest, report);
}

/* ---- magnetometer ---- */

/* bytes: OUT_X_H_M .. OUT_Y_L_M, i.e. X, Z, Y, each big-endian. */
static void decode_magnetic_field(const lsm303dlhc *device, const uint8_t bytes[6],
                                  lsm303dlhc_magnetic_field *sample) {
    int16_t x = st_mems_int16_from_big_endian(&bytes[0]);
    int16_t z = st_mems_int16_from_big_endian(&bytes[2]);
    int16_t y = st_mems_int16_from_big_endian(&bytes[4]);
    sample->raw[0] = x;
    sample->raw[1] = y;
    sample->raw[2] = z;
    sample->saturated = x == MAGNETOMETER_OVERFLOW || y == MAGNETOMETER_OVERFLOW ||
                        z == MAGNETOMETER_OVERFLOW;
    sample->field = imufuse_vec3_make((imufuse_real)x * device->field_per_count_xy,
                                      (imufuse_real)y * device->field_per_count_xy,
                                      (imufuse_real)z * device->field_per_count_z);
}

/*
 * SR_REG_M first (its DRDY says whether there is a new sample), then MR_REG_M
 * and the six output bytes in one transfer (02h-08h; the pointer runs 02h..08h
 * without wrapping). MR_REG_M is checked every time: a reset chip falls back
 * to sleep mode and would otherwise look like "no data" forever.
 */
imufuse_sensor_status lsm303dlhc_read_magnetic_field(lsm303dlhc *device,
                                                     lsm303dlhc_magnetic_field *sample) {
    uint8_t status_register = 0;
    uint8_t bytes[7];
    imufuse_sensor_status status;
    int data_ready;
    if (device == NULL || !device->initialised || sample == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    status = st_mems_read(&device->magnetometer, MAGNETOMETER_SR_REG, &status_register, 1);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    data_ready = (status_register & SR_DATA_READY) != 0;
    status = st_mems_read(&device->magnetometer, MAGNETOMETER_MR_REG, bytes, data_ready ? 7u : 1u);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (bytes[0] != device->mode_register) {
        return IMUFUSE_SENSOR_VERIFY_FAILED;
    }
    if (!data_ready || (device->magnetometer_delivered &&
                        memcmp(&bytes[1], device->last_magnetometer_bytes, 6) == 0)) {
        return IMUFUSE_SENSOR_NO_DATA;
    }
    memcpy(device->last_magnetometer_bytes, &bytes[1], 6);
    device->magnetometer_delivered = 1;
    decode_magnetic_field(device, &bytes[1], sample);
    return IMUFUSE_SENSOR_OK;
}

/*
 * Two one-byte reads, not one burst: after an address >= 0Ch the pointer
 * jumps to 00h (datasheet 5.1.3), so a burst from 31h would return CRA_REG_M
 * as its second byte. The two halves may come from two conversions; the
 * temperature changes far slower than that, so the tear is below 1 LSB.
 */
imufuse_sensor_status lsm303dlhc_read_temperature(lsm303dlhc *device, imufuse_real *celsius,
                                                  int16_t *raw) {
    uint8_t bytes[2];
    int16_t word;
    imufuse_sensor_status status;
    if (device == NULL || !device->initialised || celsius == NULL ||
        !device->settings.temperature_sensor) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    status = st_mems_read(&device->magnetometer, MAGNETOMETER_TEMP_OUT_H, &bytes[0], 1);
    if (status == IMUFUSE_SENSOR_OK) {
        status = st_mems_read(&device->magnetometer, MAGNETOMETER_TEMP_OUT_L, &bytes[1], 1);
    }
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    word = st_mems_int16_from_big_endian(bytes);
    if (raw != NULL) {
        *raw = (int16_t)(word / 16); /* left-justified 12 bits */
    }
    /* 8 LSB/degC on the 12-bit value = 128 counts/degC on the 16-bit word. */
    *celsius = device->settings.temperature_offset_celsius + (imufuse_real)word / IMUFUSE_R(128.0);
    return IMUFUSE_SENSOR_OK;
}
