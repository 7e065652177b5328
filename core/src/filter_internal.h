/*
 * filter_internal.h - private helpers shared by the orientation filters
 * (madgwick.c, mahony.c, complementary.c, classic.c).
 *
 * Everything here is static inline: the per-sample update of a filter must
 * not call into another translation unit (the Cortex-M4F budget is about 150
 * instructions per 6D update, checks included). The helpers that do call
 * other translation units (starting from the first sample) are only used on
 * the cold path.
 *
 * Cheap input checks: a squared norm that the filter needs anyway is NaN when
 * any component is NaN and +Inf when any is +-Inf, and NaN fails every
 * comparison, so `squared_norm > minimum && squared_norm <= maximum` is a
 * finite-and-nonzero test in two compares.
 */
#ifndef IMUFUSE_FILTER_INTERNAL_H
#define IMUFUSE_FILTER_INTERNAL_H

#include <stddef.h>
#include <string.h>

#include "imufuse/attitude.h"
#include "imufuse/tilt.h"
#include "settings_internal.h"

/*
 * A squared norm below this has no usable direction (denormal-small inputs
 * would overflow 1/sqrt in float): a vector shorter than 2^-50 (8.9e-16)
 * counts as zero. A squared norm at or above the maximum is refused too: no
 * sensor reads 2^50 (1e15) of its unit, and below it every product an update
 * forms stays finite (float; 2^500 in double). Both are powers of two, whose
 * bit patterns are immediate operands on the Cortex-M4.
 */
#if IMUFUSE_REAL_IS_DOUBLE
#define IMUFUSE_MIN_SQUARED_NORM 0x1p-100
#define IMUFUSE_MAX_SQUARED_NORM 0x1p1000
typedef uint64_t imufuse_real_bits;
#else
#define IMUFUSE_MIN_SQUARED_NORM 0x1p-100f
#define IMUFUSE_MAX_SQUARED_NORM 0x1p100f
typedef uint32_t imufuse_real_bits;
#endif

/* Keep rarely taken paths (start, time gap, rejection) out of the update's
   own code and register allocation. */
#if defined(__GNUC__)
#define IMUFUSE_COLD __attribute__((noinline, cold))
#define IMUFUSE_NOINLINE __attribute__((noinline))
/* For a body shared by the hot path and a cold one: a copy in each. */
#define IMUFUSE_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define IMUFUSE_COLD
#define IMUFUSE_NOINLINE
#define IMUFUSE_ALWAYS_INLINE inline
#endif

/* A magnetometer whose direction is within about 0.06 degrees of the
   gravity direction has no usable horizontal part: the square of the sine
   threshold of imufuse/tilt.h, for comparing squared norms. */
#define IMUFUSE_MIN_HORIZONTAL_FRACTION \
    (IMUFUSE_MAGNETOMETER_MIN_SIN_FROM_VERTICAL * IMUFUSE_MAGNETOMETER_MIN_SIN_FROM_VERTICAL)

static inline imufuse_vec3 imufuse_vec3_of(imufuse_real x, imufuse_real y, imufuse_real z) {
    imufuse_vec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}

static inline imufuse_real imufuse_squared_norm3(imufuse_vec3 v) {
    return v.x * v.x + v.y * v.y + v.z * v.z;
}

/*
 * The IEEE-754 bit pattern of x as an unsigned integer. For x >= +0 the
 * patterns order exactly as the values, +Inf's is above every finite one
 * and NaN's above +Inf's; negative values (and -0) have the sign bit set and
 * so compare above all of them. A range test lo <= x < hi (lo, hi > 0) is
 * then the single unsigned compare bits(x) - bits(lo) < bits(hi) - bits(lo),
 * false for NaN, Inf and negative x: half the instructions of two FPU
 * compares (each a compare, a status transfer and a branch on the M4).
 */
static inline imufuse_real_bits imufuse_bits_of(imufuse_real x) {
    imufuse_real_bits bits;
    memcpy(&bits, &x, sizeof bits);
    return bits;
}

/* Usable direction: MIN <= squared_norm < MAX (so finite and not zero). */
static inline int imufuse_squared_norm_usable(imufuse_real squared_norm) {
    return imufuse_bits_of(squared_norm) - imufuse_bits_of(IMUFUSE_MIN_SQUARED_NORM) <
           imufuse_bits_of(IMUFUSE_MAX_SQUARED_NORM) - imufuse_bits_of(IMUFUSE_MIN_SQUARED_NORM);
}

/* 0 < dt <= max_dt (max_dt positive and finite, as init ensures); false for
   NaN, +-Inf, -0 and negative dt. */
static inline int imufuse_dt_within(imufuse_real dt, imufuse_real max_dt) {
    return imufuse_bits_of(dt) - 1u < imufuse_bits_of(max_dt);
}

/* The next representable value above a positive finite x. */
static inline imufuse_real imufuse_next_up(imufuse_real x) {
    imufuse_real_bits bits = imufuse_bits_of(x) + 1u;
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* Finite (zero allowed), from its squared norm. */
static inline int imufuse_squared_norm_finite(imufuse_real squared_norm) {
    return imufuse_bits_of(squared_norm) <= imufuse_bits_of(IMUFUSE_REAL_MAX);
}

/*
 * Square root of a squared norm. On an ARM hard-float target in single
 * precision this is the FPU's vsqrt itself: libm's sqrtf must also set errno
 * for negative input, which without -fno-math-errno costs a compare, a
 * status transfer and a branch at every call (the update budget on the
 * Cortex-M4F is about 150 instructions). Same result for every input.
 */
#if defined(__GNUC__) && defined(__ARM_FP) && (__ARM_FP & 4) && !IMUFUSE_REAL_IS_DOUBLE
static inline imufuse_real imufuse_sqrt(imufuse_real x) {
    imufuse_real root;
    __asm__("vsqrt.f32 %0, %1" : "=t"(root) : "t"(x));
    return root;
}
#else
static inline imufuse_real imufuse_sqrt(imufuse_real x) {
    return IMUFUSE_SQRT(x);
}
#endif

/*
 * Loads and stores of consecutive fields with one VLDM/VSTM on an ARM
 * hard-float target in single precision: GCC emits one VLDR/VSTR per field,
 * and VLDM/VSTM of n registers takes 1 + n cycles instead of about 2n. The
 * registers are fixed (the register list is part of the instruction); they
 * are caller-saved ones, s3-s5 being where the accelerometer argument
 * arrives. Elsewhere: plain field accesses.
 */
#if defined(__GNUC__) && defined(__ARM_FP) && (__ARM_FP & 4) && !IMUFUSE_REAL_IS_DOUBLE && \
    defined(__thumb2__)
#define IMUFUSE_ARM_SINGLE_VFP 1
#else
#define IMUFUSE_ARM_SINGLE_VFP 0
#endif

static inline imufuse_quat imufuse_load_quaternion(const imufuse_quat *source) {
    imufuse_quat q;
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real w __asm__("s12");
    register imufuse_real x __asm__("s13");
    register imufuse_real y __asm__("s14");
    register imufuse_real z __asm__("s15");
    __asm__("vldmia %4, {s12-s15}" : "=t"(w), "=t"(x), "=t"(y), "=t"(z) : "r"(source), "m"(*source));
    q.w = w;
    q.x = x;
    q.y = y;
    q.z = z;
#else
    q.w = source->w;
    q.x = source->x;
    q.y = source->y;
    q.z = source->z;
#endif
    return q;
}

static inline void imufuse_store_quaternion(imufuse_quat *target, imufuse_quat q) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real w __asm__("s12") = q.w;
    register imufuse_real x __asm__("s13") = q.x;
    register imufuse_real y __asm__("s14") = q.y;
    register imufuse_real z __asm__("s15") = q.z;
    __asm__("vstmia %5, {s12-s15}" : "=m"(*target) : "t"(w), "t"(x), "t"(y), "t"(z), "r"(target));
#else
    target->w = q.w;
    target->x = q.x;
    target->y = q.y;
    target->z = q.z;
#endif
}

/* The quaternion and the gyro bias that follows it in imufuse_attitude
   (seven consecutive reals, checked below). */
typedef char imufuse_attitude_layout_check[offsetof(imufuse_attitude, gyro_bias) ==
                                                   offsetof(imufuse_attitude, quaternion) +
                                                       4 * sizeof(imufuse_real)
                                               ? 1
                                               : -1];

static inline void imufuse_load_quaternion_and_bias(const imufuse_attitude *source,
                                                    imufuse_quat *q, imufuse_vec3 *bias) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real w __asm__("s9");
    register imufuse_real x __asm__("s10");
    register imufuse_real y __asm__("s11");
    register imufuse_real z __asm__("s12");
    register imufuse_real bx __asm__("s13");
    register imufuse_real by __asm__("s14");
    register imufuse_real bz __asm__("s15");
    __asm__("vldmia %7, {s9-s15}"
            : "=t"(w), "=t"(x), "=t"(y), "=t"(z), "=t"(bx), "=t"(by), "=t"(bz)
            : "r"(&source->quaternion), "m"(*source));
    q->w = w;
    q->x = x;
    q->y = y;
    q->z = z;
    bias->x = bx;
    bias->y = by;
    bias->z = bz;
#else
    q->w = source->quaternion.w;
    q->x = source->quaternion.x;
    q->y = source->quaternion.y;
    q->z = source->quaternion.z;
    bias->x = source->gyro_bias.x;
    bias->y = source->gyro_bias.y;
    bias->z = source->gyro_bias.z;
#endif
}

static inline void imufuse_store_quaternion_and_bias(imufuse_attitude *target, imufuse_quat q,
                                                     imufuse_vec3 bias) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real w __asm__("s9") = q.w;
    register imufuse_real x __asm__("s10") = q.x;
    register imufuse_real y __asm__("s11") = q.y;
    register imufuse_real z __asm__("s12") = q.z;
    register imufuse_real bx __asm__("s13") = bias.x;
    register imufuse_real by __asm__("s14") = bias.y;
    register imufuse_real bz __asm__("s15") = bias.z;
    __asm__("vstmia %8, {s9-s15}"
            : "=m"(*target)
            : "t"(w), "t"(x), "t"(y), "t"(z), "t"(bx), "t"(by), "t"(bz), "r"(&target->quaternion));
#else
    target->quaternion.w = q.w;
    target->quaternion.x = q.x;
    target->quaternion.y = q.y;
    target->quaternion.z = q.z;
    target->gyro_bias.x = bias.x;
    target->gyro_bias.y = bias.y;
    target->gyro_bias.z = bias.z;
#endif
}

static inline void imufuse_store_vec3(imufuse_vec3 *target, imufuse_real vx, imufuse_real vy,
                                      imufuse_real vz) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real x __asm__("s3") = vx;
    register imufuse_real y __asm__("s4") = vy;
    register imufuse_real z __asm__("s5") = vz;
    __asm__("vstmia %4, {s3-s5}" : "=m"(*target) : "t"(x), "t"(y), "t"(z), "r"(target));
#else
    target->x = vx;
    target->y = vy;
    target->z = vz;
#endif
}

/* x and y of a vec3 (a filter's horizontal 2-vector state) with one
   VLDM/VSTM on the M4F, in s6-s7 (caller-saved, not used by the helpers
   above). */
static inline void imufuse_load_xy(const imufuse_vec3 *source, imufuse_real *x,
                                   imufuse_real *y) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real a __asm__("s6");
    register imufuse_real b __asm__("s7");
    __asm__("vldmia %2, {s6-s7}" : "=t"(a), "=t"(b) : "r"(source), "m"(*source));
    *x = a;
    *y = b;
#else
    *x = source->x;
    *y = source->y;
#endif
}

static inline void imufuse_store_xy(imufuse_vec3 *target, imufuse_real x, imufuse_real y) {
#if IMUFUSE_ARM_SINGLE_VFP
    register imufuse_real a __asm__("s6") = x;
    register imufuse_real b __asm__("s7") = y;
    __asm__("vstmia %4, {s6-s7}"
            : "=m"(target->x), "=m"(target->y)
            : "t"(a), "t"(b), "r"(target));
#else
    target->x = x;
    target->y = y;
#endif
}

static inline imufuse_real imufuse_inverse_sqrt(imufuse_real x) {
    return IMUFUSE_R(1.0) / imufuse_sqrt(x);
}

/* All three components finite (cold path: explicit and exact). */
static inline int imufuse_vec3_all_finite(imufuse_vec3 v) {
    return IMUFUSE_IS_FINITE(v.x) && IMUFUSE_IS_FINITE(v.y) && IMUFUSE_IS_FINITE(v.z);
}

/* q (x) (0, v): the quaternion rate 2 dq/dt for a body rate v. */
static inline imufuse_quat imufuse_quat_times_vector(imufuse_quat q, imufuse_vec3 v) {
    imufuse_quat r;
    r.w = -q.x * v.x - q.y * v.y - q.z * v.z;
    r.x = q.w * v.x + q.y * v.z - q.z * v.y;
    r.y = q.w * v.y - q.x * v.z + q.z * v.x;
    r.z = q.w * v.z + q.x * v.y - q.y * v.x;
    return r;
}

/* q scaled by 1/|q|, given |q|^2 (checked usable by the caller). */
static inline imufuse_quat imufuse_quat_scaled_unit(imufuse_quat q, imufuse_real squared_norm) {
    /* sqrt(n) / n = 1 / sqrt(n), without a constant 1 to load */
    imufuse_real inverse_norm = imufuse_sqrt(squared_norm) / squared_norm;
    q.w *= inverse_norm;
    q.x *= inverse_norm;
    q.y *= inverse_norm;
    q.z *= inverse_norm;
    return q;
}

static inline imufuse_real imufuse_quat_squared_norm(imufuse_quat q) {
    return q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
}

/* q + q (x) (0, v): one explicit Euler step of the quaternion for the body
   rate 2 v / dt (v = omega dt / 2), before the normalisation. */
static inline imufuse_quat imufuse_quat_plus_rate(imufuse_quat q, imufuse_vec3 v) {
    imufuse_quat r = imufuse_quat_times_vector(q, v);
    r.w += q.w;
    r.x += q.x;
    r.y += q.y;
    r.z += q.z;
    return r;
}

/* Store next / |next| as the output quaternion. Returns 0 and stores nothing
   when |next|^2 is not finite: a non-finite input (or one so large that q
   overflows) has reached it, and the caller rejects the sample. */
static inline int imufuse_store_unit_quaternion(imufuse_attitude *output, imufuse_quat next) {
    imufuse_real squared_norm = imufuse_quat_squared_norm(next);
    if (!imufuse_squared_norm_finite(squared_norm)) {
        return 0;
    }
    /* not a struct assignment: that makes GCC copy through memory */
    imufuse_store_quaternion(&output->quaternion, imufuse_quat_scaled_unit(next, squared_norm));
    return 1;
}

/* The accelerometer kept in the output, field by field (as above; GCC also
   copies a vec3 argument through memory when a helper stores it whole). */
static inline void imufuse_store_accelerometer(imufuse_attitude *output, imufuse_real x,
                                               imufuse_real y, imufuse_real z) {
    imufuse_store_vec3(&output->accelerometer, x, y, z);
}

/* Third row of the rotation matrix of a unit q: earth's up in sensor
   coordinates, i.e. what a resting accelerometer measures, normalised. */
static inline imufuse_vec3 imufuse_up_in_sensor(imufuse_quat q) {
    imufuse_vec3 up;
    up.x = IMUFUSE_R(2.0) * (q.x * q.z - q.w * q.y);
    up.y = IMUFUSE_R(2.0) * (q.w * q.x + q.y * q.z);
    up.z = IMUFUSE_R(2.0) * (IMUFUSE_R(0.5) - q.x * q.x - q.y * q.y);
    return up;
}

/* Half of it, without the doublings: where a factor 2 can go elsewhere. */
static inline imufuse_vec3 imufuse_half_up_in_sensor(imufuse_quat q) {
    imufuse_vec3 half_up;
    half_up.x = q.x * q.z - q.w * q.y;
    half_up.y = q.w * q.x + q.y * q.z;
    half_up.z = IMUFUSE_R(0.5) - q.x * q.x - q.y * q.y;
    return half_up;
}

/* ---- the bad-input policy (docs/conventions.md), cold paths ---- */

/* How an update treats dt: used as is, as a time gap (no gyro integration,
   corrections applied), or not at all. */
enum { IMUFUSE_DT_NORMAL = 0, IMUFUSE_DT_GAP = 1, IMUFUSE_DT_REJECTED = 2 };

static inline int imufuse_classify_dt(imufuse_real dt, imufuse_real max_dt) {
    if (dt > IMUFUSE_R(0.0) && dt <= max_dt) {
        return IMUFUSE_DT_NORMAL;
    }
    if (dt > IMUFUSE_R(0.0) && IMUFUSE_IS_FINITE(dt)) {
        return IMUFUSE_DT_GAP;
    }
    return IMUFUSE_DT_REJECTED; /* <= 0, NaN or +Inf */
}

/* The flags of an update that did not use its sample; state unchanged. */
static inline uint32_t imufuse_reject_sample(imufuse_attitude *output, int initialised) {
    output->flags = IMUFUSE_FLAG_INPUT_REJECTED | (initialised ? 0u : IMUFUSE_FLAG_INITIALISING);
    return output->flags;
}

/* True when the sample may be used at all (gyro finite, dt usable). */
static inline int imufuse_sample_usable(imufuse_vec3 gyr, imufuse_real dt, imufuse_real max_dt) {
    return imufuse_vec3_all_finite(gyr) && imufuse_classify_dt(dt, max_dt) != IMUFUSE_DT_REJECTED;
}

/*
 * Start a filter from its first usable sample: the orientation from gravity
 * (6D, mag NULL) or from gravity and the magnetometer (9D), as in
 * imufuse/tilt.h. On success output->quaternion is set, the accelerometer
 * stored, and the flags are 0; otherwise the output stays the identity and
 * the flags say what was missing (INITIALISING plus the rejected sensor).
 * Returns 1 when started.
 */
static inline int imufuse_start_from_sample(imufuse_attitude *output, imufuse_vec3 gyr,
                                            imufuse_vec3 acc, const imufuse_vec3 *mag,
                                            imufuse_real dt, imufuse_real max_dt) {
    int ok = 0;
    imufuse_quat start;
    if (!imufuse_sample_usable(gyr, dt, max_dt)) {
        imufuse_reject_sample(output, 0);
        return 0;
    }
    if (imufuse_vec3_all_finite(acc)) {
        output->accelerometer = acc;
    }
    if (mag == NULL) {
        start = imufuse_tilt_quaternion(acc, &ok);
        output->flags = ok ? 0u : IMUFUSE_FLAG_INITIALISING | IMUFUSE_FLAG_ACCELEROMETER_REJECTED;
    } else {
        int acc_ok = 0;
        (void)imufuse_tilt_quaternion(acc, &acc_ok);
        start = imufuse_orientation_from_accelerometer_magnetometer(acc, *mag, &ok);
        output->flags = ok ? 0u
                           : IMUFUSE_FLAG_INITIALISING | IMUFUSE_FLAG_MAGNETOMETER_REJECTED |
                                 (acc_ok ? 0u : IMUFUSE_FLAG_ACCELEROMETER_REJECTED);
    }
    if (ok) {
        output->quaternion = start;
    }
    return ok;
}

/*
 * What every set_quaternion does: q, normalised, becomes the output and the
 * filter counts as started (INITIALISING cleared). Returns 0, or -1 with
 * nothing changed when q is zero or not finite.
 */
static inline int imufuse_start_at_quaternion(imufuse_attitude *output, int *initialised,
                                              imufuse_quat q) {
    int ok = 0;
    imufuse_quat normalised = imufuse_quat_normalized(q, &ok);
    if (!ok) {
        return -1;
    }
    output->quaternion = normalised;
    output->flags &= ~(uint32_t)IMUFUSE_FLAG_INITIALISING;
    *initialised = 1;
    return 0;
}

/* What every set_gyro_bias does: bias becomes the output's estimate.
   Returns 0, or -1 with nothing changed when a component is not finite. */
static inline int imufuse_set_output_gyro_bias(imufuse_attitude *output, imufuse_vec3 bias) {
    if (!imufuse_vec3_all_finite(bias)) {
        return -1;
    }
    output->gyro_bias = bias;
    return 0;
}

#endif /* IMUFUSE_FILTER_INTERNAL_H */
