/*
 * test_app_units.c - host tests of firmware/app's portable parts, built
 * against the float core as the firmware is.
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "filter_runner.h"
#include "gyro_calibration.h"
#include "output_queue.h"
#include "protocol/protocol.h"
#include "settings.h"
#include "text_builder.h"

/* ---- settings ---- */

static void test_crc32_check_value(void)
{
    /* The CRC-32 (IEEE) check value of "123456789". */
    CHECK(settings_crc32("123456789", 9) == 0xCBF43926u);
    CHECK(settings_crc32("", 0) == 0u);
}

static void test_settings_defaults_are_valid(void)
{
    app_settings s;
    settings_defaults(&s);
    CHECK(settings_valid(&s, 760));
    CHECK(s.filter == FILTER_COMPLEMENTARY);
    CHECK(s.rate_hz == 100);
    CHECK(s.format == PROTOCOL_FORMAT_TEXT);
}

static void test_settings_refused(void)
{
    app_settings s;
    app_settings erased;
    unsigned i;
    settings_defaults(&s);
    memset(&erased, 0xFF, sizeof erased); /* a blank flash page */
    CHECK(!settings_valid(&erased, 760));
    /* Any single flipped byte before the CRC is caught. */
    for (i = 0; i < offsetof(app_settings, crc); i++) {
        app_settings damaged = s;
        ((unsigned char *)&damaged)[i] ^= 0x5Au;
        CHECK(!settings_valid(&damaged, 760));
    }
    /* Values out of range are refused even with a matching CRC. */
    s.rate_hz = 800;
    settings_seal(&s);
    CHECK(!settings_valid(&s, 760));
    settings_defaults(&s);
    s.gain = NAN;
    settings_seal(&s);
    CHECK(!settings_valid(&s, 760));
    settings_defaults(&s);
    s.gyro_bias[1] = INFINITY;
    settings_seal(&s);
    CHECK(!settings_valid(&s, 760));
    settings_defaults(&s);
    s.filter = FILTER_KIND_COUNT;
    settings_seal(&s);
    CHECK(!settings_valid(&s, 760));
}

/* ---- output queue ---- */

/* The tick's way of queueing: fill the reserved slot, commit it. 0 when the
   queue is full. */
static int queue_sequence(output_queue *queue, uint32_t sequence)
{
    output_record *slot = output_queue_reserve(queue);
    if (slot == NULL) {
        return 0;
    }
    memset(slot, 0, sizeof *slot);
    slot->sequence = sequence;
    output_queue_commit(queue);
    return 1;
}

static void test_output_queue_full_and_order(void)
{
    static output_queue queue;
    uint32_t i;
    uint32_t expected = 0;
    output_queue_init(&queue);
    CHECK(output_queue_peek(&queue) == NULL);
    for (i = 0; i < OUTPUT_QUEUE_RECORDS; i++) {
        CHECK(queue_sequence(&queue, i));
    }
    CHECK(!queue_sequence(&queue, 999)); /* full: refused, not overwritten */
    CHECK(output_queue_used(&queue) == OUTPUT_QUEUE_RECORDS);
    /* Many times around the ring, oldest first. */
    for (i = OUTPUT_QUEUE_RECORDS; i < 10u * OUTPUT_QUEUE_RECORDS; i++) {
        const output_record *oldest = output_queue_peek(&queue);
        CHECK(oldest != NULL && oldest->sequence == expected);
        output_queue_pop(&queue);
        expected++;
        CHECK(queue_sequence(&queue, i));
    }
    while (output_queue_peek(&queue) != NULL) {
        CHECK(output_queue_peek(&queue)->sequence == expected);
        output_queue_pop(&queue);
        expected++;
    }
    CHECK(expected == 10u * OUTPUT_QUEUE_RECORDS);
    output_queue_pop(&queue); /* popping an empty queue does nothing */
    CHECK(output_queue_used(&queue) == 0);
}

/* ---- filter runner ---- */

static void test_filter_names(void)
{
    int kind;
    for (kind = 0; kind < FILTER_KIND_COUNT; kind++) {
        CHECK(filter_kind_from_name(filter_kind_name((filter_kind)kind)) == kind);
        /* The runner's numbering is the protocol's. */
        CHECK(strcmp(filter_kind_name((filter_kind)kind), protocol_filter_name((uint8_t)kind)) == 0);
    }
    CHECK(filter_kind_from_name("kalman") == -1);
    CHECK(filter_kind_name(FILTER_KIND_COUNT) == NULL);
}

/* The runner must compute exactly what the core does when called directly. */
static void test_runner_equals_direct_madgwick(void)
{
    filter_runner runner;
    imufuse_madgwick direct;
    imufuse_madgwick_settings settings;
    int i;
    CHECK(filter_runner_init(&runner, FILTER_MADGWICK, 0.05f) == 0);
    imufuse_madgwick_default_settings(&settings);
    settings.beta = 0.05f;
    CHECK(imufuse_madgwick_init(&direct, &settings) == 0);
    for (i = 0; i < 500; i++) {
        const float t = (float)i * 0.01f;
        const float gyro[3] = {0.3f * sinf(t), 0.2f * cosf(1.3f * t), 0.5f};
        const float acc[3] = {0.5f * sinf(t), -0.3f, 9.7f};
        const float mag[3] = {20.0f, 5.0f, -40.0f};
        const imufuse_vec3 g = {gyro[0], gyro[1], gyro[2]};
        const imufuse_vec3 a = {acc[0], acc[1], acc[2]};
        const imufuse_vec3 m = {mag[0], mag[1], mag[2]};
        const uint32_t runner_flags = filter_runner_update(&runner, gyro, acc, (i % 2) ? mag : NULL, 0.01f);
        const uint32_t direct_flags = imufuse_madgwick_update(&direct, g, a, (i % 2) ? &m : NULL, 0.01f);
        CHECK(runner_flags == direct_flags);
    }
    CHECK(memcmp(&filter_runner_output(&runner)->quaternion, &direct.output.quaternion,
                 sizeof direct.output.quaternion) == 0);
}

static void test_runner_gains(void)
{
    filter_runner runner;
    int kind;
    for (kind = 0; kind < FILTER_KIND_COUNT; kind++) {
        CHECK(filter_runner_init(&runner, (filter_kind)kind, -1.0f) == 0);
        CHECK(filter_runner_gain(&runner) == filter_default_gain((filter_kind)kind));
        CHECK(runner.kind == (filter_kind)kind);
    }
    CHECK(filter_runner_init(&runner, FILTER_MAHONY, 2.5f) == 0);
    CHECK(filter_runner_gain(&runner) == 2.5f);
    /* A refused gain leaves the runner as it was. */
    CHECK(filter_runner_init(&runner, FILTER_CLASSIC, 1.5f) != 0); /* weight must be in [0, 1] */
    CHECK(filter_runner_init(&runner, FILTER_MADGWICK, NAN) != 0);
    CHECK(runner.kind == FILTER_MAHONY && filter_runner_gain(&runner) == 2.5f);
    CHECK(filter_runner_init(&runner, FILTER_KIND_COUNT, 1.0f) != 0);
    CHECK(filter_runner_init(&runner, FILTER_COMPLEMENTARY, 2.0f) == 0);
    CHECK(runner.filter.complementary.settings.tau_magnetometer == 6.0f);
}

/* ---- gyro calibration ---- */

static float noise(unsigned *state)
{
    /* A small linear congruential generator: +-0.5 uniform. */
    *state = *state * 1103515245u + 12345u;
    return (float)((*state >> 8) & 0xFFFFu) / 65536.0f - 0.5f;
}

static void test_calibration_at_rest(void)
{
    static gyro_calibration calibration;
    const float bias[3] = {0.02f, -0.01f, 0.005f};
    double sum[3] = {0, 0, 0};
    unsigned state = 1;
    int i;
    int k;
    CHECK(gyro_calibration_start(&calibration, 1.0f, 200) == 0);
    for (i = 0; i < 200 && calibration.state == CALIBRATION_RUNNING; i++) {
        float gyro[3];
        const float acc[3] = {0.1f, 0.2f, 9.8f};
        for (k = 0; k < 3; k++) {
            gyro[k] = bias[k] + 0.004f * noise(&state);
            sum[k] += gyro[k];
        }
        gyro_calibration_add(&calibration, gyro, acc);
    }
    CHECK(i == 200);
    CHECK(calibration.state == CALIBRATION_DONE);
    for (k = 0; k < 3; k++) {
        CHECK_NEAR(calibration.bias[k], sum[k] / 200.0, 1e-6);
    }
    CHECK_NEAR(calibration.gravity_norm, sqrt(0.01 + 0.04 + 9.8 * 9.8), 1e-4);
}

static void test_calibration_moving_and_no_data(void)
{
    static gyro_calibration calibration;
    const float acc[3] = {0.0f, 0.0f, 9.8f};
    const float missing[3] = {NAN, NAN, NAN};
    int i;
    CHECK(gyro_calibration_start(&calibration, 1.0f, 100) == 0);
    for (i = 0; i < 100; i++) {
        const float gyro[3] = {0.0f, 0.0f, 0.5f * sinf((float)i * 0.1f)};
        gyro_calibration_add(&calibration, gyro, acc);
    }
    CHECK(calibration.state == CALIBRATION_MOVED);
    /* A sensor that gives nothing: ends after twice the window, not never. */
    CHECK(gyro_calibration_start(&calibration, 1.0f, 100) == 0);
    for (i = 0; i < 199; i++) {
        gyro_calibration_add(&calibration, missing, acc);
    }
    CHECK(calibration.state == CALIBRATION_RUNNING);
    gyro_calibration_add(&calibration, missing, acc);
    CHECK(calibration.state == CALIBRATION_NO_DATA);
}

/* ---- text builder ---- */

static void test_text_builder_cuts_safely(void)
{
    char buffer[12];
    text_builder text;
    text_builder_init(&text, buffer, sizeof buffer);
    text_append(&text, "bias ");
    text_append_fixed(&text, -0.01234f, 3);
    CHECK(strcmp(buffer, "bias -0.012") == 0);
    text_append(&text, " more text that does not fit");
    CHECK(strlen(buffer) == sizeof buffer - 1u);
    CHECK(strcmp(buffer, "bias -0.012") == 0);
}

int main(void)
{
    RUN(test_crc32_check_value);
    RUN(test_settings_defaults_are_valid);
    RUN(test_settings_refused);
    RUN(test_output_queue_full_and_order);
    RUN(test_filter_names);
    RUN(test_runner_equals_direct_madgwick);
    RUN(test_runner_gains);
    RUN(test_calibration_at_rest);
    RUN(test_calibration_moving_and_no_data);
    RUN(test_text_builder_cuts_safely);
    return check_summary();
}
