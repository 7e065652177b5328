/*
 * st_mems.c - register access, word decoding and FIFO draining shared by the
 * LSM303DLHC and L3GD20 drivers (see st_mems.h for the register facts).
 */
#include "st_mems.h"

imufuse_sensor_status st_mems_status_from_bus(imufuse_bus_status status) {
    switch (status) {
    case IMUFUSE_BUS_OK: return IMUFUSE_SENSOR_OK;
    case IMUFUSE_BUS_NACK: return IMUFUSE_SENSOR_BUS_NACK;
    case IMUFUSE_BUS_TIMEOUT: return IMUFUSE_SENSOR_BUS_TIMEOUT;
    case IMUFUSE_BUS_ERROR: break;
    }
    return IMUFUSE_SENSOR_BUS_ERROR;
}

int st_mems_bus_is_usable(const imufuse_bus *bus) {
    return bus != NULL && bus->read != NULL && bus->write != NULL;
}

static int port_is_usable(const st_mems_port *port) {
    return port != NULL && st_mems_bus_is_usable(&port->bus);
}

imufuse_sensor_status st_mems_read(const st_mems_port *port, uint8_t first_register,
                                   uint8_t *data, size_t length) {
    uint8_t address;
    if (!port_is_usable(port) || data == NULL || length == 0 || length > 255) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    address = (uint8_t)(first_register | port->read_flag);
    if (length > 1) {
        address = (uint8_t)(address | port->auto_increment_flag);
    }
    return st_mems_status_from_bus(
        port->bus.read(port->bus.context, port->device, address, data, length));
}

imufuse_sensor_status st_mems_write(const st_mems_port *port, uint8_t first_register,
                                    const uint8_t *data, size_t length) {
    uint8_t address = first_register;
    if (!port_is_usable(port) || data == NULL || length == 0 || length > 255) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    if (length > 1) {
        address = (uint8_t)(address | port->auto_increment_flag);
    }
    return st_mems_status_from_bus(
        port->bus.write(port->bus.context, port->device, address, data, length));
}

imufuse_sensor_status st_mems_write_verified(const st_mems_port *port, uint8_t register_address,
                                             uint8_t value) {
    uint8_t read_back = 0;
    imufuse_sensor_status status = st_mems_write(port, register_address, &value, 1);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    status = st_mems_read(port, register_address, &read_back, 1);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    return read_back == value ? IMUFUSE_SENSOR_OK : IMUFUSE_SENSOR_VERIFY_FAILED;
}

/* Two's complement by arithmetic: converting 0x8000..0xFFFF to int16_t by a
 * cast is implementation-defined in C99. */
static int16_t int16_from_word(unsigned word) {
    long value = (long)word;
    if (value >= 32768L) {
        value -= 65536L;
    }
    return (int16_t)value;
}

int16_t st_mems_int16_from_little_endian(const uint8_t bytes[2]) {
    return int16_from_word((unsigned)bytes[0] | ((unsigned)bytes[1] << 8));
}

int16_t st_mems_int16_from_big_endian(const uint8_t bytes[2]) {
    return int16_from_word(((unsigned)bytes[0] << 8) | (unsigned)bytes[1]);
}

/* Loop ticks' worth of samples the FIFO holds before the watermark. */
#define WATERMARK_TICKS 2u

uint8_t st_mems_watermark(uint32_t rate_hz, uint32_t loop_hz) {
    uint32_t samples;
    if (loop_hz == 0u) {
        return ST_MEMS_FIFO_SRC_LEVEL_MASK;
    }
    if (loop_hz >= WATERMARK_TICKS * rate_hz) {
        return 1u; /* and the sum below cannot overflow */
    }
    samples = (WATERMARK_TICKS * rate_hz + loop_hz - 1u) / loop_hz;
    return (uint8_t)(samples > ST_MEMS_FIFO_SRC_LEVEL_MASK ? ST_MEMS_FIFO_SRC_LEVEL_MASK : samples);
}

size_t st_mems_fifo_level(uint8_t fifo_source) {
    if (fifo_source & ST_MEMS_FIFO_SRC_OVERRUN) {
        return ST_MEMS_FIFO_DEPTH;
    }
    if (fifo_source & ST_MEMS_FIFO_SRC_EMPTY) {
        return 0;
    }
    return (size_t)(fifo_source & ST_MEMS_FIFO_SRC_LEVEL_MASK);
}

/* EMPTY together with OVRN, or EMPTY with a non-zero level, cannot come from
 * a working chip: it is what stuck data lines (0xFF) read as. */
static int fifo_source_is_consistent(uint8_t fifo_source) {
    if (!(fifo_source & ST_MEMS_FIFO_SRC_EMPTY)) {
        return 1;
    }
    return (fifo_source & (ST_MEMS_FIFO_SRC_OVERRUN | ST_MEMS_FIFO_SRC_LEVEL_MASK)) == 0;
}

static imufuse_sensor_status read_fifo_sample(const st_mems_port *port, int16_t raw[3]) {
    uint8_t bytes[6];
    size_t axis;
    imufuse_sensor_status status = st_mems_read(port, ST_MEMS_REGISTER_OUT_X_L, bytes, sizeof bytes);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    for (axis = 0; axis < 3; axis++) {
        raw[axis] = st_mems_int16_from_little_endian(&bytes[2 * axis]);
    }
    return IMUFUSE_SENSOR_OK;
}

/* FIFO_CTRL and FIFO_SRC in one transfer; the level of unread samples. */
static imufuse_sensor_status read_fifo_header(const st_mems_port *port,
                                              uint8_t expected_fifo_control,
                                              st_mems_fifo_report *report, size_t *level) {
    uint8_t control_and_source[2];
    imufuse_sensor_status status;
    report->samples_read = 0;
    report->samples_left = 0;
    report->overrun = 0;
    report->watermark = 0;
    *level = 0;
    status = st_mems_read(port, ST_MEMS_REGISTER_FIFO_CTRL, control_and_source, 2);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (control_and_source[0] != expected_fifo_control ||
        !fifo_source_is_consistent(control_and_source[1])) {
        return IMUFUSE_SENSOR_VERIFY_FAILED;
    }
    *level = st_mems_fifo_level(control_and_source[1]);
    report->overrun = (control_and_source[1] & ST_MEMS_FIFO_SRC_OVERRUN) != 0;
    report->watermark = (control_and_source[1] & ST_MEMS_FIFO_SRC_WATERMARK) != 0;
    return IMUFUSE_SENSOR_OK;
}

imufuse_sensor_status st_mems_read_fifo(const st_mems_port *port, uint8_t expected_fifo_control,
                                        int16_t (*raw)[3], size_t capacity,
                                        st_mems_fifo_report *report) {
    size_t level, wanted, index;
    imufuse_sensor_status status;
    if (report == NULL || (raw == NULL && capacity > 0)) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    status = read_fifo_header(port, expected_fifo_control, report, &level);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    wanted = level < capacity ? level : capacity;
    report->samples_left = level - wanted;
    for (index = 0; index < wanted; index++) {
        status = read_fifo_sample(port, raw[index]);
        if (status != IMUFUSE_SENSOR_OK) {
            report->samples_left = level - index;
            return status;
        }
        report->samples_read = index + 1;
    }
    return IMUFUSE_SENSOR_OK;
}

/* Drain the whole FIFO and sum each axis (32 x 32767 fits a long). The same
 * checks and failure reporting as st_mems_read_fifo; on a failure mid-way
 * sum holds the samples read. */
static imufuse_sensor_status read_fifo_sum(const st_mems_port *port, uint8_t expected_fifo_control,
                                           long sum[3], int16_t newest[3],
                                           st_mems_fifo_report *report) {
    size_t level, index, axis;
    int16_t raw[3];
    imufuse_sensor_status status;
    if (report == NULL || sum == NULL || newest == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    sum[0] = sum[1] = sum[2] = 0;
    status = read_fifo_header(port, expected_fifo_control, report, &level);
    for (index = 0; status == IMUFUSE_SENSOR_OK && index < level; index++) {
        status = read_fifo_sample(port, raw);
        if (status != IMUFUSE_SENSOR_OK) {
            report->samples_left = level - index;
            break;
        }
        for (axis = 0; axis < 3; axis++) {
            sum[axis] += raw[axis];
            newest[axis] = raw[axis];
        }
        report->samples_read = index + 1;
    }
    return status;
}

imufuse_sensor_status st_mems_read_fifo_mean(const st_mems_port *port, uint8_t expected_fifo_control,
                                             imufuse_real scale, imufuse_vec3 *mean,
                                             int16_t newest[3], st_mems_fifo_report *report) {
    long sum[3];
    imufuse_real per_sample;
    imufuse_sensor_status status;
    if (mean == NULL) {
        return IMUFUSE_SENSOR_INVALID_ARGUMENT;
    }
    status = read_fifo_sum(port, expected_fifo_control, sum, newest, report);
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (report->samples_read == 0) {
        return IMUFUSE_SENSOR_NO_DATA;
    }
    per_sample = scale / (imufuse_real)report->samples_read;
    mean->x = (imufuse_real)sum[0] * per_sample;
    mean->y = (imufuse_real)sum[1] * per_sample;
    mean->z = (imufuse_real)sum[2] * per_sample;
    return IMUFUSE_SENSOR_OK;
}

imufuse_vec3 st_mems_scaled(const int16_t raw[3], imufuse_real scale) {
    return imufuse_vec3_make((imufuse_real)raw[0] * scale, (imufuse_real)raw[1] * scale,
                             (imufuse_real)raw[2] * scale);
}

/* STATUS bits (LSM303DLHC 7.1.8 STATUS_REG_A, L3GD20 7.9 STATUS_REG). */
#define STATUS_NEW_XYZ 0x08u     /* ZYXDA */
#define STATUS_OVERRUN_XYZ 0x80u /* ZYXOR */

imufuse_sensor_status st_mems_read_newest(const st_mems_port *port,
                                          const st_mems_configuration *expected, int16_t raw[3],
                                          int *overrun) {
    /* One burst from CTRL_REG4 (23h) through OUT_Z_H (2Dh); offsets into it. */
    enum {
        CONTROL4 = 0,
        CONTROL5 = 1,
        STATUS = ST_MEMS_REGISTER_STATUS - ST_MEMS_REGISTER_CTRL_REG4,
        DATA = ST_MEMS_REGISTER_OUT_X_L - ST_MEMS_REGISTER_CTRL_REG4,
        LENGTH = DATA + 6
    };
    uint8_t bytes[LENGTH];
    size_t axis;
    imufuse_sensor_status status = st_mems_read(port, ST_MEMS_REGISTER_CTRL_REG4, bytes, LENGTH);
    *overrun = 0;
    if (status != IMUFUSE_SENSOR_OK) {
        return status;
    }
    if (bytes[CONTROL4] != expected->control4 || bytes[CONTROL5] != expected->control5) {
        return IMUFUSE_SENSOR_VERIFY_FAILED;
    }
    *overrun = (bytes[STATUS] & STATUS_OVERRUN_XYZ) != 0;
    if (!(bytes[STATUS] & STATUS_NEW_XYZ)) {
        return IMUFUSE_SENSOR_NO_DATA;
    }
    for (axis = 0; axis < 3; axis++) {
        raw[axis] = st_mems_int16_from_little_endian(&bytes[DATA + 2 * axis]);
    }
    return IMUFUSE_SENSOR_OK;
}

imufuse_sensor_status st_mems_read_per_tick(const st_mems_port *port,
                                            const st_mems_configuration *expected,
                                            imufuse_real scale, imufuse_vec3 *value,
                                            int16_t raw[3], int *overrun) {
    int lost = 0;
    imufuse_sensor_status status;
    if (expected->control5 & ST_MEMS_CTRL_REG5_FIFO_ENABLE) {
        st_mems_fifo_report report;
        status = st_mems_read_fifo_mean(port, expected->fifo_control, scale, value, raw, &report);
        lost = report.overrun;
    } else {
        status = st_mems_read_newest(port, expected, raw, &lost);
        if (status == IMUFUSE_SENSOR_OK) {
            *value = st_mems_scaled(raw, scale);
        }
    }
    if (overrun != NULL) {
        *overrun = lost;
    }
    return status;
}

imufuse_sensor_status st_mems_configure(const st_mems_port *port, uint8_t control1,
                                        uint8_t control3,
                                        const st_mems_configuration *configuration) {
    const uint8_t sequence[][2] = {
        {ST_MEMS_REGISTER_CTRL_REG1, ST_MEMS_CTRL_REG1_ALL_AXES}, /* no rate: powered down */
        {ST_MEMS_REGISTER_CTRL_REG2, 0},
        {ST_MEMS_REGISTER_CTRL_REG3, control3},
        {ST_MEMS_REGISTER_CTRL_REG4, configuration->control4},
        {ST_MEMS_REGISTER_FIFO_CTRL, 0},
        {ST_MEMS_REGISTER_CTRL_REG5, configuration->control5},
        {ST_MEMS_REGISTER_FIFO_CTRL, configuration->fifo_control},
        {ST_MEMS_REGISTER_CTRL_REG1, control1},
    };
    size_t index;
    for (index = 0; index < sizeof sequence / sizeof sequence[0]; index++) {
        imufuse_sensor_status status = st_mems_write_verified(port, sequence[index][0],
                                                              sequence[index][1]);
        if (status != IMUFUSE_SENSOR_OK) {
            return status;
        }
    }
    return IMUFUSE_SENSOR_OK;
}
