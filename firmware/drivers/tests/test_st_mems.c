/*
 * test_st_mems.c - the shared helpers: two's-complement decoding of both
 * byte orders, the FIFO_SRC level rule, the default watermark, bus-status
 * mapping and the address flag bits a port adds.
 */
#include "check.h"
#include "st_mems.h"
#include "sim_l3gd20.h"

static void test_little_endian_words(void) {
    const uint8_t min[2] = {0x00, 0x80}, max[2] = {0xFF, 0x7F}, minus_one[2] = {0xFF, 0xFF};
    const uint8_t value[2] = {0x34, 0x12};
    CHECK(st_mems_int16_from_little_endian(min) == -32768);
    CHECK(st_mems_int16_from_little_endian(max) == 32767);
    CHECK(st_mems_int16_from_little_endian(minus_one) == -1);
    CHECK(st_mems_int16_from_little_endian(value) == 0x1234);
}

static void test_big_endian_words(void) {
    const uint8_t min[2] = {0x80, 0x00}, overflow[2] = {0xF0, 0x00}, value[2] = {0x12, 0x34};
    CHECK(st_mems_int16_from_big_endian(min) == -32768);
    CHECK(st_mems_int16_from_big_endian(overflow) == -4096);
    CHECK(st_mems_int16_from_big_endian(value) == 0x1234);
}

static void test_fifo_level(void) {
    CHECK(st_mems_fifo_level(0x20) == 0);        /* EMPTY */
    CHECK(st_mems_fifo_level(0x05) == 5);
    CHECK(st_mems_fifo_level(0x9F) == 31);       /* WTM + 31 */
    CHECK(st_mems_fifo_level(0x40 | 0x1F) == 32); /* full, FSS 31 */
    CHECK(st_mems_fifo_level(0x40) == 32);        /* full, FSS 0 */
}

/* Two ticks' worth, rounded up, 1..31 (the drivers' default watermark). */
static void test_watermark(void) {
    CHECK(st_mems_watermark(380, 100) == 8);  /* 7.6 samples */
    CHECK(st_mems_watermark(400, 100) == 8);  /* exactly 8 */
    CHECK(st_mems_watermark(760, 500) == 4);  /* 3.04 */
    CHECK(st_mems_watermark(1344, 2686) == 2); /* 1.0007 */
    CHECK(st_mems_watermark(1344, 2688) == 1); /* exactly 1 */
    CHECK(st_mems_watermark(1344, 100000) == 1);
    CHECK(st_mems_watermark(760, 4294967295u) == 1); /* no overflow */
    CHECK(st_mems_watermark(380, 10) == 31);  /* 76, capped */
    CHECK(st_mems_watermark(380, 0) == 31);
}

static void test_bus_status_mapping(void) {
    CHECK(st_mems_status_from_bus(IMUFUSE_BUS_OK) == IMUFUSE_SENSOR_OK);
    CHECK(st_mems_status_from_bus(IMUFUSE_BUS_NACK) == IMUFUSE_SENSOR_BUS_NACK);
    CHECK(st_mems_status_from_bus(IMUFUSE_BUS_TIMEOUT) == IMUFUSE_SENSOR_BUS_TIMEOUT);
    CHECK(st_mems_status_from_bus((imufuse_bus_status)42) == IMUFUSE_SENSOR_BUS_ERROR);
}

/* A read sets the read flag, a burst the increment flag, a write neither. */
static void test_port_flags(void) {
    sim_l3gd20 sim;
    st_mems_port port;
    uint8_t bytes[2] = {0, 0};
    sim_l3gd20_reset(&sim);
    port.bus = sim_l3gd20_bus(&sim);
    port.device = 0;
    port.read_flag = 0x80;
    port.auto_increment_flag = 0x40;
    CHECK(st_mems_read(&port, 0x0F, bytes, 1) == IMUFUSE_SENSOR_OK);
    CHECK(bytes[0] == 0xD4);
    CHECK(st_mems_write_verified(&port, 0x20, 0x0F) == IMUFUSE_SENSOR_OK);
    CHECK(st_mems_read(&port, 0x20, bytes, 2) == IMUFUSE_SENSOR_OK);
    CHECK(bytes[0] == 0x0F && bytes[1] == 0x00);
    CHECK(sim.faults.misuse == 0 && sim.unflagged_bursts == 0);
    CHECK(st_mems_read(&port, 0x20, bytes, 0) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    CHECK(st_mems_read(&port, 0x20, NULL, 1) == IMUFUSE_SENSOR_INVALID_ARGUMENT);
    /* A read-only register does not take the write: the verify says so. */
    CHECK(st_mems_write_verified(&port, 0x0F, 0x12) == IMUFUSE_SENSOR_VERIFY_FAILED);
}

static void test_status_names(void) {
    CHECK(imufuse_sensor_status_name(IMUFUSE_SENSOR_VERIFY_FAILED)[0] == 'v');
    CHECK(imufuse_bus_status_name(IMUFUSE_BUS_NACK)[0] == 'n');
    CHECK(imufuse_sensor_status_name((imufuse_sensor_status)99)[0] == 'u');
}

int main(void) {
    RUN(test_little_endian_words);
    RUN(test_big_endian_words);
    RUN(test_fifo_level);
    RUN(test_watermark);
    RUN(test_bus_status_mapping);
    RUN(test_port_flags);
    RUN(test_status_names);
    return check_summary();
}
