/*
 * app/filter_runner.c - see filter_runner.h.
 */
#include "filter_runner.h"

#include <stddef.h>
#include <string.h>

#include "protocol/protocol.h"

/* The heading time constant of the complementary filter, as a multiple of
   the inclination one: the core's defaults are 9 s and 3 s. */
#define COMPLEMENTARY_HEADING_RATIO 3.0f

/* The protocol's names: filter_kind is numbered as protocol_filter. */
const char *filter_kind_name(filter_kind kind)
{
    return (unsigned)kind < FILTER_KIND_COUNT ? protocol_filter_name((uint8_t)kind) : NULL;
}

int filter_kind_from_name(const char *name)
{
    int kind;
    for (kind = 0; kind < FILTER_KIND_COUNT; kind++) {
        if (strcmp(name, filter_kind_name((filter_kind)kind)) == 0) {
            return kind;
        }
    }
    return -1;
}

float filter_default_gain(filter_kind kind)
{
    switch (kind) {
    case FILTER_CLASSIC: {
        imufuse_classic_settings s;
        imufuse_classic_default_settings(&s);
        return s.weight;
    }
    case FILTER_COMPLEMENTARY: {
        imufuse_complementary_settings s;
        imufuse_complementary_default_settings(&s);
        return s.tau_accelerometer;
    }
    case FILTER_MAHONY: {
        imufuse_mahony_settings s;
        imufuse_mahony_default_settings(&s);
        return s.kp;
    }
    case FILTER_MADGWICK: {
        imufuse_madgwick_settings s;
        imufuse_madgwick_default_settings(&s);
        return s.beta;
    }
    default:
        return -1.0f;
    }
}

/* Each init_* builds the settings from the defaults and the gain. The core's
   init leaves the filter untouched when it refuses the settings, so the
   union member is initialised in place: a refused gain keeps the running
   filter as it was. */
static int init_classic(filter_runner *runner, float gain)
{
    imufuse_classic_settings s;
    imufuse_classic_default_settings(&s);
    s.weight = gain;
    return imufuse_classic_init(&runner->filter.classic, &s);
}

static int init_complementary(filter_runner *runner, float gain)
{
    imufuse_complementary_settings s;
    imufuse_complementary_default_settings(&s);
    s.tau_accelerometer = gain;
    s.tau_magnetometer = gain * COMPLEMENTARY_HEADING_RATIO;
    return imufuse_complementary_init(&runner->filter.complementary, &s);
}

static int init_mahony(filter_runner *runner, float gain)
{
    imufuse_mahony_settings s;
    imufuse_mahony_default_settings(&s);
    s.kp = gain;
    return imufuse_mahony_init(&runner->filter.mahony, &s);
}

static int init_madgwick(filter_runner *runner, float gain)
{
    imufuse_madgwick_settings s;
    imufuse_madgwick_default_settings(&s);
    s.beta = gain;
    return imufuse_madgwick_init(&runner->filter.madgwick, &s);
}

int filter_runner_init(filter_runner *runner, filter_kind kind, float gain)
{
    int result;
    if ((unsigned)kind >= FILTER_KIND_COUNT || !(gain == gain)) {
        return -1;
    }
    if (gain < 0.0f) {
        gain = filter_default_gain(kind);
    }
    switch (kind) {
    case FILTER_CLASSIC: result = init_classic(runner, gain); break;
    case FILTER_COMPLEMENTARY: result = init_complementary(runner, gain); break;
    case FILTER_MAHONY: result = init_mahony(runner, gain); break;
    default: result = init_madgwick(runner, gain); break;
    }
    if (result == 0) {
        runner->kind = kind;
    }
    return result;
}

void filter_runner_reset(filter_runner *runner)
{
    switch (runner->kind) {
    case FILTER_CLASSIC: imufuse_classic_reset(&runner->filter.classic); break;
    case FILTER_COMPLEMENTARY: imufuse_complementary_reset(&runner->filter.complementary); break;
    case FILTER_MAHONY: imufuse_mahony_reset(&runner->filter.mahony); break;
    default: imufuse_madgwick_reset(&runner->filter.madgwick); break;
    }
}

uint32_t filter_runner_update(filter_runner *runner, const float gyro[3], const float accelerometer[3],
                              const float *magnetometer, float dt)
{
    const imufuse_vec3 g = {gyro[0], gyro[1], gyro[2]};
    const imufuse_vec3 a = {accelerometer[0], accelerometer[1], accelerometer[2]};
    imufuse_vec3 m;
    const imufuse_vec3 *mag = NULL;
    if (magnetometer != NULL) {
        m.x = magnetometer[0];
        m.y = magnetometer[1];
        m.z = magnetometer[2];
        mag = &m;
    }
    switch (runner->kind) {
    case FILTER_CLASSIC: return imufuse_classic_update(&runner->filter.classic, g, a, mag, dt);
    case FILTER_COMPLEMENTARY:
        return imufuse_complementary_update(&runner->filter.complementary, g, a, mag, dt);
    case FILTER_MAHONY: return imufuse_mahony_update(&runner->filter.mahony, g, a, mag, dt);
    default: return imufuse_madgwick_update(&runner->filter.madgwick, g, a, mag, dt);
    }
}

const imufuse_attitude *filter_runner_output(const filter_runner *runner)
{
    switch (runner->kind) {
    case FILTER_CLASSIC: return &runner->filter.classic.output;
    case FILTER_COMPLEMENTARY: return &runner->filter.complementary.output;
    case FILTER_MAHONY: return &runner->filter.mahony.output;
    default: return &runner->filter.madgwick.output;
    }
}

float filter_runner_gain(const filter_runner *runner)
{
    switch (runner->kind) {
    case FILTER_CLASSIC: return runner->filter.classic.settings.weight;
    case FILTER_COMPLEMENTARY: return runner->filter.complementary.settings.tau_accelerometer;
    case FILTER_MAHONY: return runner->filter.mahony.settings.kp;
    default: return runner->filter.madgwick.settings.beta;
    }
}
