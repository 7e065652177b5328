/*
 * bench/mcu/anchors/textbook.h - the textbook 6D Madgwick and Mahony updates,
 * written from the papers for the instruction-count benchmark only: what the
 * plain algorithms cost on the Cortex-M4F, with none of the core's input
 * checks, flags, time-gap handling or initialisation. They are anchors for
 * bench/mcu/run.py, not part of imufuse.
 *
 * Both take the core's update signature (filter pointer, gyro rad/s,
 * accelerometer any unit, magnetometer pointer, dt s) so that the harness's
 * measured loop around them is the same code as around the core's updates;
 * the magnetometer is ignored (6D) and they return 0 (no flags), as the
 * loop adds up the returned flags. check_textbook.py (beside this file)
 * compares them on the host with the papers' formulas written in numpy.
 */
#ifndef BENCH_MCU_TEXTBOOK_H
#define BENCH_MCU_TEXTBOOK_H

#include <stdint.h>
#include <string.h>

#include "imufuse/quaternion.h"

#if IMUFUSE_REAL_IS_DOUBLE
#error "the textbook anchors are the float (Cortex-M4F) forms: build with IMUFUSE_DOUBLE=0"
#endif

typedef struct {
    imufuse_quat quaternion; /* sensor -> earth, [w x y z] */
    imufuse_real beta;       /* gradient-descent step, rad/s */
} textbook_madgwick;

typedef struct {
    imufuse_quat quaternion; /* sensor -> earth, [w x y z] */
    imufuse_real kp;         /* proportional gain, rad/s */
} textbook_mahony;

uint32_t textbook_madgwick_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc,
                                  const imufuse_vec3 *mag, imufuse_real dt);
/* The same filter with the gradient in its |q| = 1 form (textbook_madgwick.c). */
uint32_t textbook_madgwick_unit_norm_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc,
                                            const imufuse_vec3 *mag, imufuse_real dt);
uint32_t textbook_mahony_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc,
                                const imufuse_vec3 *mag, imufuse_real dt);

/*
 * 1/sqrt(x) for float x > 0 without VSQRT or VDIV, as the textbook
 * implementations do it: the bit-level first guess of C. Lomont, "Fast
 * inverse square root", Purdue University report, 2003 (halving the exponent
 * by a shift of the integer image, his constant 0x5f375a86), then one Newton
 * step for y = 1/sqrt(x): y <- y (3/2 - x/2 y^2), relative error below 0.2 %.
 * memcpy is the C99-clean way to reinterpret the bits (GCC makes it a VMOV).
 * x = 0 gives a large finite value, so 0 times it is 0, not NaN.
 */
static inline float textbook_inverse_sqrt(float x)
{
    uint32_t bits;
    float y;
    memcpy(&bits, &x, sizeof bits);
    bits = 0x5f375a86u - (bits >> 1);
    memcpy(&y, &bits, sizeof y);
    return y * (1.5f - 0.5f * x * y * y);
}

/* q scaled to unit length with the approximate inverse square root: the
   last step of both updates. */
static inline imufuse_quat textbook_normalised(imufuse_quat q)
{
    const float scale = textbook_inverse_sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    q.w *= scale;
    q.x *= scale;
    q.y *= scale;
    q.z *= scale;
    return q;
}

#endif /* BENCH_MCU_TEXTBOOK_H */
