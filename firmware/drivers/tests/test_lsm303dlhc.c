/*
 * test_lsm303dlhc.c - the LSM303DLHC driver against the simulated chip
 * (sim_lsm303dlhc.c): identity, configuration written and verified, scaling
 * of both sensors for every full scale against hand-computed values from the
 * datasheet's sensitivities, the left-justified / big-endian X-Z-Y formats,
 * data-ready and overrun, the FIFO, the temperature sensor, and every kind of
 * failure (NACK, bus error, timeout at each transfer, a reset chip).
 */
#include "driver_check.h"
#include "lsm303dlhc.h"
#include "sim_lsm303dlhc.h"

#define G 9.80665 /* standard gravity, the datasheet's g */

static lsm303dlhc_settings polled_settings(void) {
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    settings.accelerometer_fifo = 0;
    return settings;
}

static imufuse_sensor_status start(sim_lsm303dlhc *sim, lsm303dlhc *chip,
                                   const lsm303dlhc_settings *settings) {
    imufuse_bus bus;
    sim_lsm303dlhc_reset(sim);
    bus = sim_lsm303dlhc_bus(sim);
    return lsm303dlhc_init(chip, &bus, settings);
}

static void test_default_settings_follow_the_loop(void) {
    lsm303dlhc_settings s = lsm303dlhc_default_settings(100);
    CHECK(s.accelerometer_rate == LSM303DLHC_ACCELEROMETER_400_HZ);
    CHECK(s.magnetometer_rate == LSM303DLHC_MAGNETOMETER_75_HZ);
    CHECK(s.accelerometer_fifo && s.block_data_update && s.high_resolution);
    CHECK(s.accelerometer_fifo_watermark == 8); /* two 10 ms ticks at 400 Hz */
    s = lsm303dlhc_default_settings(50);
    CHECK(s.accelerometer_rate == LSM303DLHC_ACCELEROMETER_200_HZ);
    CHECK(s.magnetometer_rate == LSM303DLHC_MAGNETOMETER_30_HZ);
    s = lsm303dlhc_default_settings(1000);
    CHECK(s.accelerometer_rate == LSM303DLHC_ACCELEROMETER_1344_HZ);
    CHECK(s.magnetometer_rate == LSM303DLHC_MAGNETOMETER_220_HZ);
    CHECK(s.accelerometer_fifo_watermark == 3);
    s = lsm303dlhc_default_settings(0); /* 0 = the seed's 100 Hz */
    CHECK(s.accelerometer_rate == LSM303DLHC_ACCELEROMETER_400_HZ);
    /* The accelerometer never runs slower than the loop. */
    CHECK(lsm303dlhc_accelerometer_rate_hz(lsm303dlhc_default_settings(100).accelerometer_rate) >=
          100.0);
}

static void test_init_writes_the_datasheet_registers(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(sim.accelerometer.registers[0x20] == 0x77); /* ODR 0111 = 400 Hz, XYZ on */
    CHECK(sim.accelerometer.registers[0x21] == 0x00); /* no high-pass */
    CHECK(sim.accelerometer.registers[0x23] == 0x98); /* BDU, +-4 g, HR */
    CHECK(sim.accelerometer.registers[0x24] == 0x40); /* FIFO_EN */
    CHECK(sim.accelerometer.registers[0x2E] == 0x88); /* stream, watermark 8 */
    CHECK(sim.magnetometer_registers[0x00] == 0x98);  /* TEMP_EN, 75 Hz */
    CHECK(sim.magnetometer_registers[0x01] == 0x40);  /* +-1.9 gauss */
    CHECK(sim.magnetometer_registers[0x02] == 0x00);  /* continuous */
    CHECK(sim.faults.misuse == 0);
    CHECK(chip.initialised);
}

static void test_wrong_identity_is_refused(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    imufuse_bus bus;
    lsm303dlhc_magnetic_field field;
    sim_lsm303dlhc_reset(&sim);
    sim.identification[2] = '4'; /* "H44" */
    bus = sim_lsm303dlhc_bus(&sim);
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_WRONG_IDENTITY);
    CHECK(!chip.initialised);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    /* Nothing was configured on a chip that is not ours. */
    CHECK(sim.magnetometer_registers[0x02] == 0x03);
    /* A chip without the identification registers (LSM303AGR-like) reads 0. */
    sim.identification[0] = sim.identification[1] = sim.identification[2] = 0;
    CHECK(lsm303dlhc_check_identity(&bus) == IMUFUSE_SENSOR_WRONG_IDENTITY);
    sim.identification[0] = 'H';
    sim.identification[1] = '4';
    sim.identification[2] = '3';
    CHECK(lsm303dlhc_check_identity(&bus) == IMUFUSE_SENSOR_OK);
}

static void test_missing_accelerometer_is_a_nack(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    imufuse_bus bus;
    sim_lsm303dlhc_reset(&sim);
    sim.accelerometer_absent = 1;
    bus = sim_lsm303dlhc_bus(&sim);
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_BUS_NACK);
    CHECK(!chip.initialised);
}

/* Whichever transfer of init fails, and however, init returns that failure. */
static void test_init_fails_cleanly_at_every_transfer(void) {
    const imufuse_bus_status failures[3] = {IMUFUSE_BUS_NACK, IMUFUSE_BUS_ERROR,
                                            IMUFUSE_BUS_TIMEOUT};
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    long transfers_of_init, index;
    int kind;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    transfers_of_init = sim.faults.transfers;
    CHECK(transfers_of_init > 10 && transfers_of_init < 40);
    for (kind = 0; kind < 3; kind++) {
        for (index = 0; index < transfers_of_init; index++) {
            imufuse_bus bus;
            sim_lsm303dlhc_reset(&sim);
            sim.faults.fail_from_transfer = index;
            sim.faults.fail_status = failures[kind];
            bus = sim_lsm303dlhc_bus(&sim);
            CHECK(lsm303dlhc_init(&chip, &bus, &settings) == (imufuse_sensor_status)failures[kind]);
            CHECK(!chip.initialised);
            /* It stopped at the first failure: one failed transfer, no retry loop. */
            CHECK(sim.faults.transfers == index + 1);
        }
    }
}

static void test_invalid_arguments(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    imufuse_bus bus;
    sim_lsm303dlhc_reset(&sim);
    bus = sim_lsm303dlhc_bus(&sim);
    CHECK(lsm303dlhc_init(&chip, NULL, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    CHECK(lsm303dlhc_init(NULL, &bus, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    settings.accelerometer_fifo_watermark = 32;
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    settings = lsm303dlhc_default_settings(100);
    settings.accelerometer_rate = (lsm303dlhc_accelerometer_rate)8; /* low-power only */
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    settings = lsm303dlhc_default_settings(100);
    settings.magnetometer_range = (lsm303dlhc_magnetometer_range)0;
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    settings = lsm303dlhc_default_settings(100);
    settings.temperature_offset_celsius = (imufuse_real)NAN;
    CHECK(lsm303dlhc_init(&chip, &bus, &settings) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    CHECK(sim.faults.transfers == 0); /* refused before touching the bus */
}

/* Left-justified 12-bit counts, each full scale, mg/LSB = 1, 2, 4, 12. */
static void test_acceleration_scaling_for_each_full_scale(void) {
    const double milli_g_per_lsb[4] = {1, 2, 4, 12};
    const int counts[3] = {1000, -1, 2047};
    int range;
    for (range = 0; range < 4; range++) {
        sim_lsm303dlhc sim;
        lsm303dlhc chip;
        lsm303dlhc_settings settings = polled_settings();
        lsm303dlhc_acceleration sample;
        int overrun = -1, axis;
        settings.accelerometer_range = (lsm303dlhc_accelerometer_range)range;
        CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
        sim_lsm303dlhc_accelerometer_tick(&sim, counts[0], counts[1], counts[2]);
        CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_OK);
        CHECK(overrun == 0);
        for (axis = 0; axis < 3; axis++) {
            CHECK(sample.raw[axis] == counts[axis] * 16); /* left-justified word */
        }
        {
            double x = 1000 * milli_g_per_lsb[range] * 1e-3 * G;
            double y = -1 * milli_g_per_lsb[range] * 1e-3 * G;
            double z = 2047 * milli_g_per_lsb[range] * 1e-3 * G;
            CHECK_VECTOR_NEAR(sample.acceleration, x, y, z);
        }
    }
}

/* Worked numbers: +-2 g, 1000 counts = 1 g; +-16 g, 2047 counts = 24.564 g. */
static void test_acceleration_worked_examples(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = polled_settings();
    lsm303dlhc_acceleration sample;
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_2_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_accelerometer_tick(&sim, 0, 0, 1000);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, NULL) == IMUFUSE_SENSOR_OK);
    CHECK_NEAR(sample.acceleration.z, 9.80665, relative_tolerance(9.80665));
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_16_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_accelerometer_tick(&sim, -2048, 0, 2047);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, NULL) == IMUFUSE_SENSOR_OK);
    CHECK_NEAR(sample.acceleration.z, 240.8905506, 1e-4);
    CHECK_NEAR(sample.acceleration.x, -241.0082304, 1e-4); /* -24.576 g */
}

/* Without HR the chip gives fewer bits, left-justified the same way: the
 * scale does not change. */
static void test_acceleration_without_high_resolution(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = polled_settings();
    lsm303dlhc_acceleration sample;
    settings.high_resolution = 0;
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_2_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(sim.accelerometer.registers[0x23] == 0x80);
    sim_lsm303dlhc_accelerometer_tick(&sim, 1000, 0, 0); /* 1000 = 250 x 4 */
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, NULL) == IMUFUSE_SENSOR_OK);
    CHECK_NEAR(sample.acceleration.x, 9.80665, relative_tolerance(9.80665));
}

static void test_acceleration_data_ready_and_overrun(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = polled_settings();
    lsm303dlhc_acceleration sample;
    int overrun = -1;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_NO_DATA);
    CHECK(overrun == 0);
    sim_lsm303dlhc_accelerometer_tick(&sim, 1, 2, 3);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_OK);
    /* The same sample is not delivered twice. */
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_NO_DATA);
    sim_lsm303dlhc_accelerometer_tick(&sim, 4, 5, 6);
    sim_lsm303dlhc_accelerometer_tick(&sim, 7, 8, 9);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_OK);
    CHECK(overrun == 1);
    CHECK(sample.raw[0] == 7 * 16 && sample.raw[2] == 9 * 16); /* the newest */
}

/* With the FIFO on, the per-tick read is the mean of the new samples. */
static void test_per_tick_read_with_fifo(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_acceleration sample;
    int overrun = -1, index;
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_2_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_NO_DATA);
    sim_lsm303dlhc_accelerometer_tick(&sim, 0, 0, 990);
    sim_lsm303dlhc_accelerometer_tick(&sim, 0, 0, 1000);
    sim_lsm303dlhc_accelerometer_tick(&sim, 0, 0, 1011);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_OK);
    CHECK(overrun == 0 && sample.raw[2] == 1011 * 16);
    CHECK_NEAR(sample.acceleration.z, 1.0003333333 * G, 1e-6 * G);
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_NO_DATA);
    for (index = 0; index < 33; index++) {
        sim_lsm303dlhc_accelerometer_tick(&sim, 0, 0, 500);
    }
    CHECK(lsm303dlhc_read_acceleration(&chip, &sample, &overrun) == IMUFUSE_SENSOR_OK);
    CHECK(overrun == 1);
    CHECK_NEAR(sample.acceleration.z, 0.5 * G, relative_tolerance(0.5 * G));
}

static void test_acceleration_fifo(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_acceleration samples[32];
    st_mems_fifo_report report;
    int index;
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_2_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.samples_read == 0 && !report.overrun && !report.watermark);
    for (index = 1; index <= 5; index++) {
        sim_lsm303dlhc_accelerometer_tick(&sim, index * 100, -index, 1000);
    }
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.samples_read == 5 && report.samples_left == 0 && !report.overrun);
    for (index = 0; index < 5; index++) {
        CHECK(samples[index].raw[0] == (index + 1) * 100 * 16); /* oldest first */
        CHECK_NEAR(samples[index].acceleration.x, (index + 1) * 0.1 * G,
                   relative_tolerance((index + 1) * 0.1 * G));
    }
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.samples_read == 0);
    /* A watermark of 8 is reached by 8 samples. */
    for (index = 0; index < 8; index++) {
        sim_lsm303dlhc_accelerometer_tick(&sim, index, 0, 0);
    }
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 3, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.watermark && report.samples_read == 3 && report.samples_left == 5);
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.samples_read == 5 && samples[0].raw[0] == 3 * 16 && !report.watermark);
}

/* 40 samples into 32 levels: the oldest 8 are gone and OVRN says so. */
static void test_acceleration_fifo_overrun(void) {
    int full_level;
    for (full_level = 0; full_level <= 31; full_level += 31) {
        sim_lsm303dlhc sim;
        lsm303dlhc chip;
        lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
        lsm303dlhc_acceleration samples[32];
        st_mems_fifo_report report;
        int index;
        CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
        sim.accelerometer.full_level_reads = (uint8_t)full_level;
        for (index = 1; index <= 40; index++) {
            sim_lsm303dlhc_accelerometer_tick(&sim, index, 0, 0);
        }
        CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
        CHECK(report.overrun && report.samples_read == 32);
        CHECK(samples[0].raw[0] == 9 * 16 && samples[31].raw[0] == 40 * 16);
        CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_OK);
        CHECK(!report.overrun && report.samples_read == 0);
    }
}

static void test_mean_acceleration(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    st_mems_fifo_report report;
    imufuse_vec3 mean;
    settings.accelerometer_range = LSM303DLHC_ACCELEROMETER_2_G;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(lsm303dlhc_read_mean_acceleration(&chip, &mean, &report) == IMUFUSE_SENSOR_NO_DATA);
    sim_lsm303dlhc_accelerometer_tick(&sim, 100, -100, 990);
    sim_lsm303dlhc_accelerometer_tick(&sim, 200, -300, 1000);
    sim_lsm303dlhc_accelerometer_tick(&sim, 300, -500, 1010);
    sim_lsm303dlhc_accelerometer_tick(&sim, 400, -700, 1000);
    CHECK(lsm303dlhc_read_mean_acceleration(&chip, &mean, &report) == IMUFUSE_SENSOR_OK);
    CHECK(report.samples_read == 4);
    CHECK_VECTOR_NEAR(mean, 0.250 * G, -0.400 * G, 1.000 * G);
}

/* Gains X,Y / Z in LSB/gauss (datasheet Table 75); 1 gauss = 100 uT. */
static void test_magnetic_field_scaling_and_order(void) {
    const double gain_xy[8] = {0, 1100, 855, 670, 450, 400, 330, 230};
    const double gain_z[8] = {0, 980, 760, 600, 400, 355, 295, 205};
    int range;
    for (range = 1; range <= 7; range++) {
        sim_lsm303dlhc sim;
        lsm303dlhc chip;
        lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
        lsm303dlhc_magnetic_field field;
        double x = 1000 / gain_xy[range] * 100, y = -1500 / gain_xy[range] * 100;
        double z = 2000 / gain_z[range] * 100;
        settings.magnetometer_range = (lsm303dlhc_magnetometer_range)range;
        CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
        CHECK(sim.magnetometer_registers[0x01] == (uint8_t)(range << 5));
        sim_lsm303dlhc_magnetometer_tick(&sim, 1000, -1500, 2000);
        CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_OK);
        CHECK(field.raw[0] == 1000 && field.raw[1] == -1500 && field.raw[2] == 2000);
        CHECK(!field.saturated);
        CHECK_VECTOR_NEAR(field.field, x, y, z);
    }
}

/* The bytes on the wire: 03h-08h are X high, X low, Z high, Z low, Y high, Y low. */
static void test_magnetometer_register_order_is_x_z_y_big_endian(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_magnetic_field field;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_magnetometer_tick(&sim, 0x0123, 0x0345, -0x0567);
    /* Worked example at +-1.9 gauss: X 291 / 855 gauss = 34.0351 uT. */
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_OK);
    CHECK(field.raw[0] == 0x0123 && field.raw[1] == 0x0345 && field.raw[2] == -0x0567);
    CHECK_NEAR(field.field.x, 34.0350877, 1e-5);
    CHECK_NEAR(field.field.z, -181.9736842, 1e-4); /* -1383 / 760 gauss */
}

static void test_magnetometer_data_ready_and_saturation(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_magnetic_field field;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_NO_DATA);
    sim_lsm303dlhc_magnetometer_tick(&sim, 10, 20, -4096);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_OK);
    CHECK(field.saturated);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_NO_DATA);
}

/* DRDY stuck at 1 (reported of real parts): a 75 Hz magnetometer read by a
 * 100 Hz tick still delivers each sample once, not a repeat every 4th tick. */
static void test_magnetometer_with_stuck_data_ready(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_magnetic_field field;
    int tick, produced = 0, delivered = 0, in_order = 1;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim.magnetometer_data_ready_stuck = 1;
    for (tick = 1; tick <= 400; tick++) {
        imufuse_sensor_status status;
        while (produced * 100 < tick * 75) {
            produced++;
            sim_lsm303dlhc_magnetometer_tick(&sim, produced, 200 - produced, 50);
        }
        status = lsm303dlhc_read_magnetic_field(&chip, &field);
        if (status == IMUFUSE_SENSOR_OK) {
            delivered++;
            in_order = in_order && field.raw[0] == produced;
        } else {
            CHECK(status == IMUFUSE_SENSOR_NO_DATA);
        }
    }
    CHECK(in_order);
    CHECK(produced == 300 && delivered == 300);
    /* The price: a new sample equal to the last in every axis is not delivered. */
    sim_lsm303dlhc_magnetometer_tick(&sim, produced, 200 - produced, 50);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_NO_DATA);
}

/* 8 LSB/degC on the 12-bit value, left-justified, read as two bytes: a burst
 * from 31h would get CRA_REG_M (pointer rule) as the low byte. */
static void test_temperature(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    imufuse_real celsius = 0;
    int16_t raw = 0;
    settings.temperature_offset_celsius = (imufuse_real)20.0;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim.temperature_count = 200;
    CHECK(lsm303dlhc_read_temperature(&chip, &celsius, &raw) == IMUFUSE_SENSOR_OK);
    CHECK(raw == 200);
    CHECK_NEAR(celsius, 45.0, TOL(1e-5, 1e-12));
    sim.temperature_count = -81;
    CHECK(lsm303dlhc_read_temperature(&chip, &celsius, &raw) == IMUFUSE_SENSOR_OK);
    CHECK(raw == -81);
    CHECK_NEAR(celsius, 20.0 - 10.125, TOL(1e-5, 1e-12));
    settings.temperature_sensor = 0;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    CHECK(sim.magnetometer_registers[0x00] == 0x18);
    CHECK(lsm303dlhc_read_temperature(&chip, &celsius, &raw) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
}

/* A brown-out resets the chip to its power-on registers: every read path
 * notices instead of scaling with the wrong range or waiting forever. */
static void test_reset_chip_is_noticed(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_acceleration samples[4];
    lsm303dlhc_magnetic_field field;
    st_mems_fifo_report report;
    imufuse_vec3 mean;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_power_cycle(&sim);
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 4, &report) ==
          IMUFUSE_SENSOR_VERIFY_FAILED);
    CHECK(lsm303dlhc_read_mean_acceleration(&chip, &mean, &report) == IMUFUSE_SENSOR_VERIFY_FAILED);
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_VERIFY_FAILED);
    settings = polled_settings();
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_power_cycle(&sim);
    CHECK(lsm303dlhc_read_acceleration(&chip, &samples[0], NULL) == IMUFUSE_SENSOR_VERIFY_FAILED);
}

/* A chip that stops answering after init: each read returns the bus's
 * failure after one transfer; nothing loops. */
static void test_device_that_stops_answering(void) {
    sim_lsm303dlhc sim;
    lsm303dlhc chip;
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
    lsm303dlhc_acceleration samples[32];
    lsm303dlhc_magnetic_field field;
    st_mems_fifo_report report;
    imufuse_real celsius;
    long before;
    CHECK(start(&sim, &chip, &settings) == IMUFUSE_SENSOR_OK);
    sim_lsm303dlhc_accelerometer_tick(&sim, 1, 2, 3);
    sim_lsm303dlhc_accelerometer_tick(&sim, 4, 5, 6);
    /* Fail in the middle of the FIFO drain: FIFO_SRC + one sample succeed. */
    sim.faults.fail_from_transfer = sim.faults.transfers + 2;
    sim.faults.fail_status = IMUFUSE_BUS_TIMEOUT;
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) ==
          IMUFUSE_SENSOR_BUS_TIMEOUT);
    CHECK(report.samples_read == 1 && report.samples_left == 1);
    CHECK(samples[0].raw[0] == 16);
    before = sim.faults.transfers;
    CHECK(lsm303dlhc_read_magnetic_field(&chip, &field) == IMUFUSE_SENSOR_BUS_TIMEOUT);
    CHECK(lsm303dlhc_read_temperature(&chip, &celsius, NULL) == IMUFUSE_SENSOR_BUS_TIMEOUT);
    CHECK(sim.faults.transfers - before == 2);
    sim.faults.fail_status = IMUFUSE_BUS_NACK;
    CHECK(lsm303dlhc_read_acceleration_fifo(&chip, samples, 32, &report) == IMUFUSE_SENSOR_BUS_NACK);
    CHECK(report.samples_read == 0);
}

int main(void) {
    RUN(test_default_settings_follow_the_loop);
    RUN(test_init_writes_the_datasheet_registers);
    RUN(test_wrong_identity_is_refused);
    RUN(test_missing_accelerometer_is_a_nack);
    RUN(test_init_fails_cleanly_at_every_transfer);
    RUN(test_invalid_arguments);
    RUN(test_acceleration_scaling_for_each_full_scale);
    RUN(test_acceleration_worked_examples);
    RUN(test_acceleration_without_high_resolution);
    RUN(test_acceleration_data_ready_and_overrun);
    RUN(test_per_tick_read_with_fifo);
    RUN(test_acceleration_fifo);
    RUN(test_acceleration_fifo_overrun);
    RUN(test_mean_acceleration);
    RUN(test_magnetic_field_scaling_and_order);
    RUN(test_magnetometer_register_order_is_x_z_y_big_endian);
    RUN(test_magnetometer_data_ready_and_saturation);
    RUN(test_magnetometer_with_stuck_data_ready);
    RUN(test_temperature);
    RUN(test_reset_chip_is_noticed);
    RUN(test_device_that_stops_answering);
    return check_summary();
}
