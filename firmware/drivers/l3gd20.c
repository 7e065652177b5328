/*
 * l3gd20.c - L3GD20 / L3GD20H gyroscope driver (register map, framing and
 * the reasons for the defaults: l3gd20.h).
 */
#include "l3gd20.h"

#include <string.h>

/* Registers (datasheet Table 17). */
#define REGISTER_WHO_AM_I 0x0Fu
#define REGISTER_OUT_TEMP 0x26u
/* Bits. */
#define CTRL_REG1_POWER_ON 0x08u          /* PD */
#define CTRL_REG3_WATERMARK_ON_INT2 0x04u /* I2_WTM */
#define CTRL_REG5_OUTPUT_LPF2 0x02u       /* Out_Sel = 10, HPen = 0 */
#define FIFO_CTRL_STREAM_MODE 0x40u       /* FM[2:0] = 010 */
/* SPI address byte (datasheet 5.2). */
#define SPI_READ 0x80u
#define SPI_AUTO_INCREMENT 0x40u

/* ---- rates and scales ---- */

static imufuse_real rate_hz_of(l3gd20_chip chip, l3gd20_rate rate) {
    static const imufuse_real l3gd20_rates[4] = {95, 190, 380, 760};
    static const imufuse_real l3gd20h_rates[4] = {100, 200, 400, 800};
    if ((unsigned)rate > 3u) {
        return IMUFUSE_R(0.0);
    }
    return chip == L3GD20_CHIP_L3GD20H ? l3gd20h_rates[rate] : l3gd20_rates[rate];
}

/* mdps per digit (datasheet Table 4, "So"); 0 if unknown. */
static imufuse_real milli_dps_per_digit(l3gd20_range range) {
    switch (range) {
    case L3GD20_RANGE_250_DPS: return IMUFUSE_R(8.75);
    case L3GD20_RANGE_500_DPS: return IMUFUSE_R(17.5);
    case L3GD20_RANGE_2000_DPS: return IMUFUSE_R(70.0);
    }
    return IMUFUSE_R(0.0);
}

imufuse_real l3gd20_rate_hz(const l3gd20 *device) {
    return device == NULL ? IMUFUSE_R(0.0) : rate_hz_of(device->chip, device->settings.rate);
}

imufuse_real l3gd20_bandwidth_hz(const l3gd20 *device) {
    static const imufuse_real cut_off[4][4] = {
        {12.5, 25, 25, 25}, {12.5, 25, 50, 70}, {20, 25, 50, 100}, {30, 35, 50, 100}};
    if (device == NULL || device->chip != L3GD20_CHIP_L3GD20 ||
        (unsigned)device->settings.rate > 3u || device->settings.bandwidth > 3u) {
        return IMUFUSE_R(0.0);
    }
    return cut_off[device->settings.rate][device->settings.bandwidth];
}

/* ---- settings ---- */

l3gd20_settings l3gd20_default_settings(uint32_t loop_rate_hz) {
    l3gd20_settings settings;
    uint32_t loop_hz = loop_rate_hz ? loop_rate_hz : 100u;
    /* Never slower than the loop: 760 Hz for loops above 380 Hz. */
    settings.rate = loop_hz > 380u ? L3GD20_RATE_760_HZ : L3GD20_RATE_380_HZ;
    settings.bandwidth = 2; /* 50 Hz at both rates */
    settings.range = L3GD20_RANGE_500_DPS;
    settings.block_data_update = 1;
    settings.fifo = 1;
    settings.fifo_watermark =
        st_mems_watermark((uint32_t)rate_hz_of(L3GD20_CHIP_L3GD20, settings.rate), loop_hz);
    settings.watermark_interrupt = 0;
    settings.accept_l3gd20h = 1;
    settings.chip_select = 0;
    settings.temperature_offset_celsius = IMUFUSE_R(0.0);
    return settings;
}

static int settings_are_valid(const l3gd20_settings *settings) {
    return (unsigned)settings->rate <= 3u && settings->bandwidth <= 3u &&
           milli_dps_per_digit(settings->range) > IMUFUSE_R(0.0) &&
           settings->fifo_watermark <= ST_MEMS_FIFO_SRC_LEVEL_MASK &&
           IMUFUSE_IS_FINITE(settings->temperature_offset_celsius);
}

/* ---- identity and configuration ---- */

static imufuse_sensor_status identify(l3gd20 *device) {
    uint8_t who_am_i = 0;
    imufuse_sensor_status status = st_mems_read(&device->port, REGISTER_WHO_AM_I, &who_am_i, 1);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (who_am_i == L3GD20_WHO_AM_I_VALUE) {
        device->chip = L3GD20_CHIP_L3GD20;
        return IMUFUSE_SENSOR_OK;
    }
    if (who_am_i == L3GD20H_WHO_AM_I_VALUE && device->settings.accept_l3gd20h) {
        device->chip = L3GD20_CHIP_L3GD20H;
        return IMUFUSE_SENSOR_OK;
    }
    return IMUFUSE_SENSOR_WRONG_IDENTITY;
}

static void compute_expected_registers(l3gd20 *device) {
    const l3gd20_settings *s = &device->settings;
    st_mems_configuration *configuration = &device->configuration;
    uint8_t block_data_update = s->block_data_update ? ST_MEMS_CTRL_REG4_BLOCK_DATA_UPDATE : 0u;
    configuration->control4 = (uint8_t)(((unsigned)s->range << 4) | block_data_update);
    configuration->control5 =
        (uint8_t)(CTRL_REG5_OUTPUT_LPF2 | (s->fifo ? ST_MEMS_CTRL_REG5_FIFO_ENABLE : 0u));
    configuration->fifo_control =
        s->fifo ? (uint8_t)(FIFO_CTRL_STREAM_MODE | s->fifo_watermark) : 0u;
}

/* The shared control block (st_mems_configure), powered on last with the
 * chosen rate and bandwidth. */
static imufuse_sensor_status configure(l3gd20 *device) {
    const l3gd20_settings *s = &device->settings;
    uint8_t control1 = (uint8_t)(((unsigned)s->rate << 6) | ((unsigned)s->bandwidth << 4) |
                                 CTRL_REG1_POWER_ON | ST_MEMS_CTRL_REG1_ALL_AXES);
    uint8_t control3 = s->watermark_interrupt ? CTRL_REG3_WATERMARK_ON_INT2 : 0u;
    return st_mems_configure(&device->port, control1, control3, &device->configuration);
}

imufuse_sensor_status l3gd20_init(l3gd20 *device, const imufuse_bus *bus,
                                  const l3gd20_settings *settings) {
    imufuse_sensor_status status;
    if (device == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    device->initialised = 0;
    if (!st_mems_bus_is_usable(bus) || settings == NULL || !settings_are_valid(settings)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    device->settings = *settings;
    device->port.bus = *bus;
    device->port.device = settings->chip_select;
    device->port.read_flag = SPI_READ;
    device->port.auto_increment_flag = SPI_AUTO_INCREMENT;
    device->chip = L3GD20_CHIP_L3GD20;
    /* degrees -> radians: mdps * 1e-3 * pi / 180. */
    device->rate_per_count =
        milli_dps_per_digit(settings->range) * IMUFUSE_R(0.001) * IMUFUSE_PI / IMUFUSE_R(180.0);
    compute_expected_registers(device);
    status = identify(device);
    if (status == IMUFUSE_SENSOR_OK) {
        status = configure(device);
    }
    device->initialised = status == IMUFUSE_SENSOR_OK;
    return status;
}

/* ---- reading ---- */

imufuse_sensor_status l3gd20_read(l3gd20 *device, l3gd20_sample *sample, int *overrun) {
    if (device == NULL || !device->initialised || sample == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    return st_mems_read_per_tick(&device->port, &device->configuration, device->rate_per_count,
                                 &sample->angular_rate, sample->raw, overrun);
}

imufuse_sensor_status l3gd20_read_fifo(l3gd20 *device, l3gd20_sample *samples, size_t capacity,
                                       st_mems_fifo_report *report) {
    int16_t raw[ST_MEMS_FIFO_DEPTH][3];
    size_t index;
    imufuse_sensor_status status;
    if (device == NULL || !device->initialised || report == NULL || !device->settings.fifo ||
        (samples == NULL && capacity > 0)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    if (capacity > ST_MEMS_FIFO_DEPTH) {
        capacity = ST_MEMS_FIFO_DEPTH;
    }
    status = st_mems_read_fifo(&device->port, device->configuration.fifo_control, raw, capacity,
                               report);
    for (index = 0; index < report->samples_read; index++) {
        samples[index].angular_rate = st_mems_scaled(raw[index], device->rate_per_count);
        memcpy(samples[index].raw, raw[index], sizeof samples[index].raw);
    }
    return status;
}

imufuse_sensor_status l3gd20_read_temperature(l3gd20 *device, imufuse_real *celsius, int8_t *raw) {
    uint8_t byte = 0;
    int count;
    imufuse_sensor_status status;
    if (device == NULL || !device->initialised || celsius == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    status = st_mems_read(&device->port, REGISTER_OUT_TEMP, &byte, 1);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    count = byte >= 128u ? (int)byte - 256 : (int)byte; /* two's complement */
    if (raw != NULL) {
        *raw = (int8_t)count;
    }
    /* -1 LSB/degC: a higher count is a colder chip. */
    *celsius = device->settings.temperature_offset_celsius - (imufuse_real)count;
    return IMUFUSE_SENSOR_OK;
}
