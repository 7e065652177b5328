/*
 * bench/mcu/anchors/textbook_madgwick.c - Madgwick's IMU (6D) update as the
 * paper states it, for the instruction-count benchmark (see textbook.h).
 *
 * S. O. H. Madgwick, "An efficient orientation filter for inertial and
 * inertial/magnetic sensor arrays", report, University of Bristol, 2010,
 * the IMU case:
 *   qdot_omega = 1/2 q (x) (0, gyr)                       (rate from the gyro)
 *   f  = [2(xz - wy) - ax, 2(wx + yz) - ay, 2(1/2 - x^2 - y^2) - az]
 *        with a the normalised accelerometer              (objective function)
 *   grad = J^T f, J = df/dq                               (its gradient)
 *   qdot = qdot_omega - beta grad / |grad|                (one descent step)
 *   q <- normalise(q + qdot dt)
 * The accelerometer step is skipped when a = 0 (its direction is undefined).
 *
 * J^T f expanded by hand (q = [w x y z]); with
 *   J = [ -2y  2z -2w  2x ]
 *       [  2x  2w  2z  2y ]
 *       [   0 -4x -4y   0 ]
 * the products collect into
 *   grad_w = 4w x^2 + 4w y^2 + 2y ax - 2x ay
 *   grad_x = 4x z^2 + 4w^2 x - 4x + 8x x^2 + 8x y^2 - 2z ax - 2w ay + 4x az
 *   grad_y = 4w^2 y + 4y z^2 - 4y + 8y x^2 + 8y y^2 + 2w ax - 2z ay + 4y az
 *   grad_z = 4x^2 z + 4y^2 z - 2x ax - 2y ay
 * (no use made of |q| = 1, as in the report's implementation), evaluated
 * with the doubled and squared components computed once.
 *
 * A second form, textbook_madgwick_unit_norm_update, uses w^2 + z^2 =
 * 1 - x^2 - y^2 (q is unit at every step, up to rounding) and drops the
 * common factor 2, which the normalisation of grad removes anyway: with
 * s = x^2 + y^2,
 *   grad_w / 2 = 2w s + y ax - x ay
 *   grad_x / 2 = 2x (s + az) - z ax - w ay
 *   grad_y / 2 = 2y (s + az) + w ax - z ay
 *   grad_z / 2 = 2z s - x ax - y ay
 * The same filter (the same step up to rounding) in far fewer operations:
 * the benchmark prints both, to show what the form alone costs.
 */
#include "textbook.h"

/* Every helper is inlined, in one pass: left to itself, GCC shares a helper
   with two callers and inlines the rest later, and the register allocation
   (so the count: 10 more instructions here) then depends on how the file
   is laid out rather than on the algorithm. */
#define INLINED static inline __attribute__((always_inline))

/* 1/2 q (x) (0, gyr): the quaternion rate the gyro alone gives. */
INLINED imufuse_quat gyro_rate(imufuse_quat q, imufuse_vec3 gyr)
{
    imufuse_quat rate;
    rate.w = 0.5f * (-q.x * gyr.x - q.y * gyr.y - q.z * gyr.z);
    rate.x = 0.5f * (q.w * gyr.x + q.y * gyr.z - q.z * gyr.y);
    rate.y = 0.5f * (q.w * gyr.y - q.x * gyr.z + q.z * gyr.x);
    rate.z = 0.5f * (q.w * gyr.z + q.x * gyr.y - q.y * gyr.x);
    return rate;
}

/* J^T f for the unit accelerometer a, normalised to a unit step: the
   report's expansion. */
INLINED imufuse_quat report_gradient(imufuse_quat q, imufuse_vec3 a)
{
    const float two_w = 2.0f * q.w, two_x = 2.0f * q.x, two_y = 2.0f * q.y, two_z = 2.0f * q.z;
    const float four_w = 4.0f * q.w, four_x = 4.0f * q.x, four_y = 4.0f * q.y;
    const float eight_x = 8.0f * q.x, eight_y = 8.0f * q.y;
    const float ww = q.w * q.w, xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
    imufuse_quat g;
    g.w = four_w * xx + four_w * yy + two_y * a.x - two_x * a.y;
    g.x = four_x * zz + 4.0f * ww * q.x - four_x + eight_x * xx + eight_x * yy - two_z * a.x - two_w * a.y
          + four_x * a.z;
    g.y = 4.0f * ww * q.y + four_y * zz - four_y + eight_y * xx + eight_y * yy + two_w * a.x - two_z * a.y
          + four_y * a.z;
    g.z = 4.0f * xx * q.z + 4.0f * yy * q.z - two_x * a.x - two_y * a.y;
    return textbook_normalised(g);
}

/* The same direction from the |q| = 1 form (see the top of the file). */
INLINED imufuse_quat unit_norm_gradient(imufuse_quat q, imufuse_vec3 a)
{
    const float s = q.x * q.x + q.y * q.y;
    const float t = s + a.z;
    imufuse_quat g;
    g.w = 2.0f * q.w * s + q.y * a.x - q.x * a.y;
    g.x = 2.0f * q.x * t - q.z * a.x - q.w * a.y;
    g.y = 2.0f * q.y * t + q.w * a.x - q.z * a.y;
    g.z = 2.0f * q.z * s - q.x * a.x - q.y * a.y;
    return textbook_normalised(g);
}

/* One update; `unit_norm_form` is a constant in each caller, so that each
   public function below is one textbook update with one gradient form. */
INLINED uint32_t madgwick_step(textbook_madgwick *f, imufuse_vec3 gyr, imufuse_vec3 acc, imufuse_real dt,
                                     int unit_norm_form)
{
    imufuse_quat q = f->quaternion;
    imufuse_quat rate = gyro_rate(q, gyr);
    if (!(acc.x == 0.0f && acc.y == 0.0f && acc.z == 0.0f)) {
        const float scale = textbook_inverse_sqrt(acc.x * acc.x + acc.y * acc.y + acc.z * acc.z);
        imufuse_vec3 a;
        imufuse_quat step;
        a.x = acc.x * scale;
        a.y = acc.y * scale;
        a.z = acc.z * scale;
        step = unit_norm_form ? unit_norm_gradient(q, a) : report_gradient(q, a);
        rate.w -= f->beta * step.w;
        rate.x -= f->beta * step.x;
        rate.y -= f->beta * step.y;
        rate.z -= f->beta * step.z;
    }
    q.w += rate.w * dt;
    q.x += rate.x * dt;
    q.y += rate.y * dt;
    q.z += rate.z * dt;
    f->quaternion = textbook_normalised(q);
    return 0u;
}

uint32_t textbook_madgwick_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc, const imufuse_vec3 *mag,
                                  imufuse_real dt)
{
    (void)mag;
    return madgwick_step(filter, gyr, acc, dt, 0);
}

uint32_t textbook_madgwick_unit_norm_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc,
                                            const imufuse_vec3 *mag, imufuse_real dt)
{
    (void)mag;
    return madgwick_step(filter, gyr, acc, dt, 1);
}
