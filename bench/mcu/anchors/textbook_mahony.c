/*
 * bench/mcu/anchors/textbook_mahony.c - Mahony's explicit complementary
 * filter, IMU (6D) case with the proportional gain only, as the paper states
 * it, for the instruction-count benchmark (see textbook.h).
 *
 * R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear complementary filters on
 * the special orthogonal group", IEEE Trans. Automatic Control 53(5), 2008,
 * the explicit complementary filter with one vector measurement (gravity):
 *   a = acc / |acc|                       (measured up direction, sensor frame)
 *   v = R^T e3 = the third row of R(q)    (estimated up direction)
 *   e = a x v                             (the correction term omega_mes)
 *   omega = gyr + kp e
 *   q <- normalise(q + 1/2 q (x) (0, omega) dt)
 * No test for a = 0: the approximate inverse square root of 0 is finite, so a
 * zero accelerometer gives a zero e (no correction) by itself.
 */
#include "textbook.h"

uint32_t textbook_mahony_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc,
                                const imufuse_vec3 *mag, imufuse_real dt)
{
    textbook_mahony *f = filter;
    const imufuse_quat q = f->quaternion;
    const float scale = textbook_inverse_sqrt(acc.x * acc.x + acc.y * acc.y + acc.z * acc.z);
    const float ax = acc.x * scale, ay = acc.y * scale, az = acc.z * scale;
    const float vx = 2.0f * (q.x * q.z - q.w * q.y);
    const float vy = 2.0f * (q.w * q.x + q.y * q.z);
    const float vz = q.w * q.w - q.x * q.x - q.y * q.y + q.z * q.z;
    /* omega dt / 2: the half angle step the quaternion product needs. */
    const float half_dt = 0.5f * dt;
    const float hx = (gyr.x + f->kp * (ay * vz - az * vy)) * half_dt;
    const float hy = (gyr.y + f->kp * (az * vx - ax * vz)) * half_dt;
    const float hz = (gyr.z + f->kp * (ax * vy - ay * vx)) * half_dt;
    imufuse_quat next;
    (void)mag;
    next.w = q.w - q.x * hx - q.y * hy - q.z * hz;
    next.x = q.x + q.w * hx + q.y * hz - q.z * hy;
    next.y = q.y + q.w * hy - q.x * hz + q.z * hx;
    next.z = q.z + q.w * hz + q.x * hy - q.y * hx;
    f->quaternion = textbook_normalised(next);
    return 0u;
}
