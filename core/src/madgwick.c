/*
 * madgwick.c - Madgwick's gradient-descent orientation filter
 * (imufuse/madgwick.h).
 *
 * S. O. H. Madgwick, "An efficient orientation filter for inertial and
 * inertial/magnetic sensor arrays", report, University of Bristol, 2010,
 * sections 3.1-3.4; S. O. H. Madgwick, A. J. L. Harrison, R. Vaidyanathan,
 * IEEE ICORR 2011, section II.
 *
 * Per sample (report eqs. 42-44):
 *     q' = q + (1/2 q (x) (0, omega) - beta * grad / |grad|) * dt,  q' /= |q'|
 * with grad = J^T f the gradient of the objective
 *     f(q) = q* (x) d (x) q - s     (earth direction d, its sensor reading s)
 * summed over gravity (d = up, s = a/|a|) and, in 9D, the magnetic field
 * (d = b = [0, b_y, b_z] in ENU, s = m/|m|), with b from the measured field
 * rotated into the earth frame, h = q m q*: b_y = |(h_x, h_y)|, b_z = h_z
 * (report eq. 45-46). b is the field itself, not 2b: the C code that comes
 * with the report stores |h_xy| in a variable named _2bx and so uses b/2
 * (dlaidig/broad issue 1); tests/c/test_madgwick.c catches that mistake.
 *
 * The objective's polynomials are the report's, expressed in ENU (the report
 * has north along x): on unit quaternions any form of a rotation-matrix entry
 * is the same, but off the unit sphere the forms differ and so does the
 * radial part of the gradient, which changes the normalised step. With these
 * forms the filter is the report's filter rotated by 90 degrees about up, so
 * it equals the ahrs package's Madgwick (north-west-up) sample by sample.
 */
#include "imufuse/madgwick.h"

#include <stddef.h>

#include "filter_internal.h"

void imufuse_madgwick_default_settings(imufuse_madgwick_settings *s) {
    s->beta = IMUFUSE_R(0.1);
    s->max_dt = IMUFUSE_R(1.0);
}

static int settings_valid(const imufuse_madgwick_settings *s) {
    /* beta * dt < 1: one step can never cancel the (unit) quaternion */
    return imufuse_setting_nonnegative(s->beta) && imufuse_setting_positive(s->max_dt) &&
           s->beta * s->max_dt < IMUFUSE_R(1.0);
}

int imufuse_madgwick_init(imufuse_madgwick *f, const imufuse_madgwick_settings *s) {
    imufuse_madgwick_settings defaults;
    if (s == NULL) {
        imufuse_madgwick_default_settings(&defaults);
        s = &defaults;
    }
    if (f == NULL || !settings_valid(s)) {
        return -1;
    }
    f->settings = *s;
    imufuse_madgwick_reset(f);
    return 0;
}

void imufuse_madgwick_reset(imufuse_madgwick *f) {
    f->initialised = 0;
    imufuse_attitude_init(&f->output);
}

int imufuse_madgwick_set_quaternion(imufuse_madgwick *f, imufuse_quat q) {
    return imufuse_start_at_quaternion(&f->output, &f->initialised, q);
}

/*
 * Everything below works at half scale: the objective f/2, the gradient
 * J^T f / 2, built from up/2 and the measured directions over 2. The
 * normalisation of the gradient removes the factor and the halves save the
 * doublings of the rotation-matrix entries.
 */

/* Gradient of the gravity objective (report eqs. 25-26) for its residual
   f = up/2 - a/2 (or any positive multiple of it). */
static inline imufuse_quat gravity_gradient(imufuse_quat q, imufuse_vec3 f) {
    imufuse_real twice_f2 = f.z + f.z;
    imufuse_quat g;
    g.w = -q.y * f.x + q.x * f.y;
    g.x = q.z * f.x + q.w * f.y - q.x * twice_f2;
    g.y = -q.w * f.x + q.z * f.y - q.y * twice_f2;
    g.z = q.x * f.x + q.y * f.y;
    return g;
}

/*
 * 6D: the gravity gradient times k = 2|a|, i.e. for the residual
 * k up/2 - a (the step normalises the gradient, so the factor changes
 * nothing but saves dividing a by |a|). Multiplied out, with
 * s = x^2 + y^2 and w^2 + x^2 + y^2 + z^2 = 1 (q is the last normalised
 * estimate, so this holds to rounding), the terms of the report's
 * gradient (eqs. 25-26) that are cubic in q collapse into k s q:
 *     grad = k s q + (y a_x - x a_y,  2x a_z - z a_x - w a_y,
 *                     w a_x - z a_y + 2y a_z,  -x a_x - y a_y).
 * k s q is the gradient's radial part; it is kept (it sets |grad| and so
 * the normalised step, as in the report and the ahrs package).
 */
static inline imufuse_quat scaled_gravity_gradient(imufuse_quat q, imufuse_vec3 acc,
                                                   imufuse_real acc_squared) {
    imufuse_real norm = imufuse_sqrt(acc_squared);
    imufuse_real radial = (norm + norm) * (q.x * q.x + q.y * q.y);
    imufuse_real twice_az = acc.z + acc.z;
    imufuse_quat g;
    g.w = radial * q.w + (q.y * acc.x - q.x * acc.y);
    g.x = radial * q.x + (q.x * twice_az - q.z * acc.x - q.w * acc.y);
    g.y = radial * q.y + (q.w * acc.x - q.z * acc.y + q.y * twice_az);
    g.z = radial * q.z - (q.x * acc.x + q.y * acc.y);
    return g;
}

/*
 * Gradient of gravity plus magnetic objective (report eqs. 29-34 in ENU).
 * The field reference b = [0, b_y, b_z] has sensor coordinates
 * b_y * (row 1 of R) + b_z * (row 2 of R). Row 2 is up; the derivatives of
 * row 1 are those of the report's forms rotated to ENU:
 * R10 = 2(xy + wz) + (1 - |q|^2), R11 = w^2 - x^2 + y^2 - z^2, R12 = 2(yz - wx).
 */
static inline imufuse_quat marg_gradient(imufuse_quat q, imufuse_vec3 half_up,
                                         imufuse_vec3 half_a, imufuse_vec3 half_m,
                                         imufuse_real by, imufuse_real bz) {
    imufuse_real w = q.w, x = q.x, y = q.y, z = q.z;
    /* f_b / 2 */
    imufuse_real fb0 = by * (x * y + w * z) + bz * half_up.x - half_m.x;
    imufuse_real fb1 = by * (IMUFUSE_R(0.5) - x * x - z * z) + bz * half_up.y - half_m.y;
    imufuse_real fb2 = by * (y * z - w * x) + bz * half_up.z - half_m.z;
    /* gravity and b_z share the derivatives of row 2 */
    imufuse_real e0 = half_up.x - half_a.x + bz * fb0;
    imufuse_real e1 = half_up.y - half_a.y + bz * fb1;
    imufuse_real e2 = half_up.z - half_a.z + bz * fb2;
    imufuse_real two_x = x + x, two_y = y + y;
    imufuse_quat g;
    g.w = -y * e0 + x * e1 + by * ((z - w) * fb0 + w * fb1 - x * fb2);
    g.x = z * e0 + w * e1 - two_x * e2 + by * ((y - x) * fb0 - x * fb1 - w * fb2);
    g.y = -w * e0 + z * e1 - two_y * e2 + by * ((x - y) * fb0 + y * fb1 + z * fb2);
    g.z = x * e0 + y * e1 + by * ((w - z) * fb0 - z * fb1 + y * fb2);
    return g;
}

/* 9D: the correction direction for this sample; *flags gets the rejections. */
static inline imufuse_quat correction_gradient(imufuse_quat q, imufuse_vec3 acc,
                                               imufuse_real acc_squared, const imufuse_vec3 *mag,
                                               uint32_t *flags) {
    imufuse_real half_inverse = IMUFUSE_R(0.5) / imufuse_sqrt(acc_squared);
    imufuse_vec3 half_a = {acc.x * half_inverse, acc.y * half_inverse, acc.z * half_inverse};
    imufuse_vec3 half_up = imufuse_half_up_in_sensor(q);
    if (mag != NULL) {
        imufuse_real mag_squared = imufuse_squared_norm3(*mag);
        if (imufuse_squared_norm_usable(mag_squared)) {
            imufuse_real half_inverse_mag = IMUFUSE_R(0.5) / imufuse_sqrt(mag_squared);
            imufuse_vec3 half_m = {mag->x * half_inverse_mag, mag->y * half_inverse_mag,
                                   mag->z * half_inverse_mag};
            /* measured field and gravity must not be parallel (the
               estimate's own tilt jitters by beta dt, so test the data) */
            imufuse_real cos_between =
                IMUFUSE_R(4.0) * (half_a.x * half_m.x + half_a.y * half_m.y + half_a.z * half_m.z);
            if (IMUFUSE_R(1.0) - cos_between * cos_between > IMUFUSE_MIN_HORIZONTAL_FRACTION) {
                /* h = q m q*: its vertical part is up . m, its horizontal
                   norm follows from |h| = 1 */
                imufuse_real bz = IMUFUSE_R(4.0) * (half_up.x * half_m.x + half_up.y * half_m.y +
                                                    half_up.z * half_m.z);
                imufuse_real by_squared = IMUFUSE_R(1.0) - bz * bz;
                imufuse_real by = by_squared > IMUFUSE_R(0.0) ? imufuse_sqrt(by_squared) : IMUFUSE_R(0.0);
                return marg_gradient(q, half_up, half_a, half_m, by, bz);
            }
        }
        *flags |= IMUFUSE_FLAG_MAGNETOMETER_REJECTED;
    }
    {
        imufuse_vec3 f = {half_up.x - half_a.x, half_up.y - half_a.y, half_up.z - half_a.z};
        return gravity_gradient(q, f);
    }
}

/*
 * The hot path failed its finiteness check although dt was usable: either
 * the gyro is not finite (or so large that q overflows), or the correction
 * was 0/0 because the gradient is exactly zero (the exact optimum: no
 * correction). The gyro-only step tells the two apart.
 */
static IMUFUSE_COLD uint32_t gyro_only_step(imufuse_madgwick *f, imufuse_real gyr_x,
                                            imufuse_real gyr_y, imufuse_real gyr_z,
                                            imufuse_real acc_x, imufuse_real acc_y,
                                            imufuse_real acc_z, imufuse_real gyro_half_dt,
                                            uint32_t flags) {
    imufuse_vec3 half_rotation = {gyr_x * gyro_half_dt, gyr_y * gyro_half_dt, gyr_z * gyro_half_dt};
    if (!imufuse_store_unit_quaternion(&f->output,
                                       imufuse_quat_plus_rate(f->output.quaternion, half_rotation))) {
        return imufuse_reject_sample(&f->output, 1);
    }
    imufuse_store_accelerometer(&f->output, acc_x, acc_y, acc_z);
    f->output.flags = flags;
    return flags;
}

/*
 * One step (report eqs. 42-44): the gyro over gyro_half_dt * 2 (0 over a
 * time gap), the normalised gradient step over correction_dt.
 */
static IMUFUSE_ALWAYS_INLINE uint32_t step(imufuse_madgwick *f, imufuse_vec3 gyr,
                                           imufuse_vec3 acc, const imufuse_vec3 *mag,
                                           imufuse_real gyro_half_dt, imufuse_real correction_dt,
                                           uint32_t flags) {
    imufuse_attitude *out = &f->output;
    imufuse_quat q, next;
    imufuse_vec3 half_rotation = {gyr.x * gyro_half_dt, gyr.y * gyro_half_dt, gyr.z * gyro_half_dt};
    imufuse_real acc_squared = imufuse_squared_norm3(acc);
    /* not a struct copy: that makes GCC go through the stack */
    q = imufuse_load_quaternion(&out->quaternion);
    next = imufuse_quat_plus_rate(q, half_rotation);
    if (imufuse_squared_norm_usable(acc_squared)) {
        imufuse_quat g = mag == NULL ? scaled_gravity_gradient(q, acc, acc_squared)
                                     : correction_gradient(q, acc, acc_squared, mag, &flags);
        /* beta dt grad/|grad|; a zero gradient (the exact optimum) makes
           this 0/0, which the finiteness check below sends to
           gyro_only_step */
        imufuse_real step_size =
            f->settings.beta * correction_dt / imufuse_sqrt(imufuse_quat_squared_norm(g));
        next.w -= step_size * g.w;
        next.x -= step_size * g.x;
        next.y -= step_size * g.y;
        next.z -= step_size * g.z;
        /* A non-finite gyro (or one so large that q overflows) shows here;
           otherwise |next| >= 1 - beta dt > 0 (init refuses beta max_dt >= 1). */
        {
            imufuse_real next_squared = imufuse_quat_squared_norm(next);
            if (!imufuse_squared_norm_finite(next_squared)) {
                return gyro_only_step(f, gyr.x, gyr.y, gyr.z, acc.x, acc.y, acc.z,
                                      gyro_half_dt, flags);
            }
            out->flags = flags;
            imufuse_store_quaternion(&out->quaternion, imufuse_quat_scaled_unit(next, next_squared));
            imufuse_store_accelerometer(out, acc.x, acc.y, acc.z);
            return flags;
        }
    } else {
        flags |= IMUFUSE_FLAG_ACCELEROMETER_REJECTED |
                 (mag != NULL ? (uint32_t)IMUFUSE_FLAG_MAGNETOMETER_REJECTED : 0u);
        if (!imufuse_store_unit_quaternion(out, next)) {
            return imufuse_reject_sample(out, 1);
        }
        if (imufuse_squared_norm_finite(acc_squared)) {
            /* zero or huge, but finite: kept */
            imufuse_store_accelerometer(out, acc.x, acc.y, acc.z);
        }
    }
    out->flags = flags;
    return flags;
}

/*
 * The rare paths, out of line. The update hands its vectors on as scalars:
 * passing them on whole to a function that is not inlined makes GCC give
 * them stack homes and store them in the hot path too.
 */
static IMUFUSE_COLD uint32_t start(imufuse_madgwick *f, imufuse_real gyr_x, imufuse_real gyr_y,
                                   imufuse_real gyr_z, imufuse_real acc_x, imufuse_real acc_y,
                                   imufuse_real acc_z, const imufuse_vec3 *mag, imufuse_real dt) {
    f->initialised = imufuse_start_from_sample(&f->output, imufuse_vec3_of(gyr_x, gyr_y, gyr_z),
                                               imufuse_vec3_of(acc_x, acc_y, acc_z), mag, dt,
                                               f->settings.max_dt);
    return f->output.flags;
}

/* dt <= 0, not finite or a time gap (dt > max_dt). */
static IMUFUSE_COLD uint32_t unusual_dt(imufuse_madgwick *f, imufuse_real gyr_x,
                                        imufuse_real gyr_y, imufuse_real gyr_z,
                                        imufuse_real acc_x, imufuse_real acc_y,
                                        imufuse_real acc_z, const imufuse_vec3 *mag,
                                        imufuse_real dt) {
    imufuse_vec3 gyr = imufuse_vec3_of(gyr_x, gyr_y, gyr_z);
    if (!imufuse_sample_usable(gyr, dt, f->settings.max_dt)) {
        return imufuse_reject_sample(&f->output, 1);
    }
    /* a gap: no gyro integration, one correction step of max_dt */
    return step(f, gyr, imufuse_vec3_of(acc_x, acc_y, acc_z), mag, IMUFUSE_R(0.0),
                f->settings.max_dt, IMUFUSE_FLAG_TIME_GAP);
}

static IMUFUSE_ALWAYS_INLINE uint32_t update(imufuse_madgwick *f, imufuse_real gyr_x,
                                             imufuse_real gyr_y, imufuse_real gyr_z,
                                             imufuse_real acc_x, imufuse_real acc_y,
                                             imufuse_real acc_z, const imufuse_vec3 *mag,
                                             imufuse_real dt) {
    if (!f->initialised) {
        return start(f, gyr_x, gyr_y, gyr_z, acc_x, acc_y, acc_z, mag, dt);
    }
    if (!imufuse_dt_within(dt, f->settings.max_dt)) {
        return unusual_dt(f, gyr_x, gyr_y, gyr_z, acc_x, acc_y, acc_z, mag, dt);
    }
    return step(f, imufuse_vec3_of(gyr_x, gyr_y, gyr_z), imufuse_vec3_of(acc_x, acc_y, acc_z),
                mag, IMUFUSE_R(0.5) * dt, dt, 0u);
}

/* 9D in its own function, so that the 6D path gets its own (smaller)
   register allocation. */
static IMUFUSE_NOINLINE uint32_t update_marg(imufuse_madgwick *f, imufuse_real gyr_x,
                                             imufuse_real gyr_y, imufuse_real gyr_z,
                                             imufuse_real acc_x, imufuse_real acc_y,
                                             imufuse_real acc_z, const imufuse_vec3 *mag,
                                             imufuse_real dt) {
    return update(f, gyr_x, gyr_y, gyr_z, acc_x, acc_y, acc_z, mag, dt);
}

uint32_t imufuse_madgwick_update(imufuse_madgwick *f, imufuse_vec3 gyr, imufuse_vec3 acc,
                                 const imufuse_vec3 *mag, imufuse_real dt) {
    if (mag != NULL) {
        return update_marg(f, gyr.x, gyr.y, gyr.z, acc.x, acc.y, acc.z, mag, dt);
    }
    return update(f, gyr.x, gyr.y, gyr.z, acc.x, acc.y, acc.z, NULL, dt);
}
