/*
 * classic.c - the seed's per-axis complementary filter (imufuse/classic.h).
 *
 * For each Euler angle separately (the classic filter of the school
 * project, e.g. as in S. Colton, "The Balance Filter", MIT, 2007):
 *     angle' = (1 - M) * (angle + omega * dt) + M * angle_from_accelerometer
 * roll with omega_x, pitch with omega_y, yaw with omega_z and no correction.
 * It treats the body rates as Euler-angle rates (true only near level) and
 * M per sample (its time constant is about dt/M): docs/filters.md.
 */
#include "imufuse/classic.h"

#include <stddef.h>

#include "filter_internal.h"

void imufuse_classic_default_settings(imufuse_classic_settings *s) {
    s->weight = IMUFUSE_R(0.02);
    s->max_dt = IMUFUSE_R(1.0);
    s->seed_formulas = 0;
}

static int settings_valid(const imufuse_classic_settings *s) {
    return s->weight >= IMUFUSE_R(0.0) && s->weight <= IMUFUSE_R(1.0) &&
           imufuse_setting_positive(s->max_dt) && (s->seed_formulas == 0 || s->seed_formulas == 1);
}

int imufuse_classic_init(imufuse_classic *f, const imufuse_classic_settings *s) {
    imufuse_classic_settings defaults;
    if (s == NULL) {
        imufuse_classic_default_settings(&defaults);
        s = &defaults;
    }
    if (f == NULL || !settings_valid(s)) {
        return -1;
    }
    f->settings = *s;
    imufuse_classic_reset(f);
    return 0;
}

void imufuse_classic_reset(imufuse_classic *f) {
    f->initialised = 0;
    f->angles.roll = f->angles.pitch = f->angles.yaw = IMUFUSE_R(0.0);
    imufuse_attitude_init(&f->output);
}

int imufuse_classic_set_quaternion(imufuse_classic *f, imufuse_quat q) {
    if (imufuse_start_at_quaternion(&f->output, &f->initialised, q) != 0) {
        return -1;
    }
    f->angles = imufuse_quat_to_euler(f->output.quaternion);
    return 0;
}

/* Angle into [-pi, pi], in one step whatever its size (no loop that a huge
   gyro reading could make endless). */
static imufuse_real wrap_angle(imufuse_real angle) {
    const imufuse_real turn = IMUFUSE_R(2.0) * IMUFUSE_PI;
    if (IMUFUSE_FABS(angle) > IMUFUSE_R(1e9)) {
        return IMUFUSE_R(0.0); /* no phase is left at this magnitude */
    }
    if (angle > IMUFUSE_PI || angle < -IMUFUSE_PI) {
        long turns = (long)(angle / turn + (angle > 0 ? IMUFUSE_R(0.5) : IMUFUSE_R(-0.5)));
        angle -= (imufuse_real)turns * turn;
    }
    return angle;
}

/* Roll and pitch from gravity by the configured forms; 0 when unusable. */
static int accelerometer_angles(const imufuse_classic *f, imufuse_vec3 acc, imufuse_euler *angles) {
    int ok = 0;
    if (f->settings.seed_formulas) {
        ok = imufuse_squared_norm_usable(imufuse_squared_norm3(acc));
        if (ok) {
            angles->roll = imufuse_tilt_roll_seed(acc);
            angles->pitch = imufuse_tilt_pitch_seed(acc);
        }
        return ok;
    }
    *angles = imufuse_tilt_from_accelerometer(acc, &ok);
    return ok;
}

/* (1 - M) * predicted + M * measured, the short way round unless the seed's
   plain form is asked for. */
static imufuse_real blend(const imufuse_classic *f, imufuse_real predicted, imufuse_real measured) {
    imufuse_real m = f->settings.weight;
    if (f->settings.seed_formulas) {
        return (IMUFUSE_R(1.0) - m) * predicted + m * measured;
    }
    return wrap_angle(predicted + m * wrap_angle(measured - predicted));
}

static void publish(imufuse_classic *f) {
    f->output.quaternion = imufuse_quat_from_euler(f->angles);
}

static uint32_t start(imufuse_classic *f, imufuse_vec3 gyr, imufuse_vec3 acc, imufuse_real dt) {
    imufuse_euler angles = {IMUFUSE_R(0.0), IMUFUSE_R(0.0), IMUFUSE_R(0.0)};
    if (!imufuse_sample_usable(gyr, dt, f->settings.max_dt)) {
        return imufuse_reject_sample(&f->output, 0);
    }
    if (imufuse_vec3_all_finite(acc)) {
        f->output.accelerometer = acc;
    }
    if (!accelerometer_angles(f, acc, &angles)) {
        f->output.flags = IMUFUSE_FLAG_INITIALISING | IMUFUSE_FLAG_ACCELEROMETER_REJECTED;
        return f->output.flags;
    }
    f->angles.roll = angles.roll;
    f->angles.pitch = angles.pitch;
    f->angles.yaw = IMUFUSE_R(0.0);
    f->initialised = 1;
    publish(f);
    f->output.flags = 0;
    return 0;
}

uint32_t imufuse_classic_update(imufuse_classic *f, imufuse_vec3 gyr, imufuse_vec3 acc,
                                const imufuse_vec3 *mag, imufuse_real dt) {
    imufuse_euler predicted = f->angles, measured;
    uint32_t flags = 0;
    int kind;
    (void)mag; /* the seed used no magnetometer */
    if (!f->initialised) {
        return start(f, gyr, acc, dt);
    }
    kind = imufuse_classify_dt(dt, f->settings.max_dt);
    if (kind == IMUFUSE_DT_REJECTED || !imufuse_vec3_all_finite(gyr)) {
        return imufuse_reject_sample(&f->output, 1);
    }
    if (kind == IMUFUSE_DT_NORMAL) {
        predicted.roll += gyr.x * dt;
        predicted.pitch += gyr.y * dt;
        predicted.yaw += gyr.z * dt;
    } else {
        flags |= IMUFUSE_FLAG_TIME_GAP;
    }
    if (!IMUFUSE_IS_FINITE(predicted.roll) || !IMUFUSE_IS_FINITE(predicted.pitch) ||
        !IMUFUSE_IS_FINITE(predicted.yaw)) {
        return imufuse_reject_sample(&f->output, 1); /* a finite gyro that overflows */
    }
    if (imufuse_vec3_all_finite(acc)) {
        f->output.accelerometer = acc;
    }
    if (accelerometer_angles(f, acc, &measured)) {
        predicted.roll = blend(f, predicted.roll, measured.roll);
        predicted.pitch = blend(f, predicted.pitch, measured.pitch);
    } else {
        flags |= IMUFUSE_FLAG_ACCELEROMETER_REJECTED;
    }
    if (!f->settings.seed_formulas) {
        predicted.yaw = wrap_angle(predicted.yaw);
    }
    f->angles = predicted;
    publish(f);
    f->output.flags = flags;
    return flags;
}
