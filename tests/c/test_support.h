/*
 * test_support.h - small constructors shared by the C tests: vectors and
 * orientations written in double, converted to the build's real type; the
 * inclination error; and a componentwise vector check.
 */
#ifndef IMUFUSE_TEST_SUPPORT_H
#define IMUFUSE_TEST_SUPPORT_H

#include "check.h"
#include "imufuse/quaternion.h"

static const double PI = 3.14159265358979323846;
static const double DEG = 3.14159265358979323846 / 180.0;

static inline imufuse_vec3 vec(double x, double y, double z) {
    return imufuse_vec3_make((imufuse_real)x, (imufuse_real)y, (imufuse_real)z);
}

/* The orientation of ZYX Euler angles in radians. */
static inline imufuse_quat euler(double roll, double pitch, double yaw) {
    imufuse_euler e;
    e.roll = (imufuse_real)roll;
    e.pitch = (imufuse_real)pitch;
    e.yaw = (imufuse_real)yaw;
    return imufuse_quat_from_euler(e);
}

/* What a resting accelerometer at orientation q measures: 9.81 m/s^2 up. */
static inline imufuse_vec3 resting_accelerometer(imufuse_quat q) {
    return imufuse_quat_rotate_inverse(q, vec(0, 0, 9.81));
}

/* Angle between the estimated and the true up (the inclination error), rad;
   atan2 of |a x b| and a . b stays accurate near zero, where acos would not. */
static inline double inclination_error(imufuse_quat estimate, imufuse_quat truth) {
    imufuse_vec3 a = imufuse_quat_rotate_inverse(estimate, vec(0, 0, 1));
    imufuse_vec3 b = imufuse_quat_rotate_inverse(truth, vec(0, 0, 1));
    imufuse_vec3 c = imufuse_vec3_cross(a, b);
    return atan2(sqrt((double)c.x * c.x + (double)c.y * c.y + (double)c.z * c.z),
                 (double)a.x * b.x + (double)a.y * b.y + (double)a.z * b.z);
}

/* Each component of v within tol of (x, y, z). */
static inline void check_vec(imufuse_vec3 v, double x, double y, double z, double tol) {
    CHECK_NEAR(v.x, x, tol);
    CHECK_NEAR(v.y, y, tol);
    CHECK_NEAR(v.z, z, tol);
}

#endif /* IMUFUSE_TEST_SUPPORT_H */
