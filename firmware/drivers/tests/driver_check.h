/*
 * driver_check.h - what the driver tests share on top of tests/c/check.h:
 * the tolerance for a scaled sample against its hand-computed value, and
 * the check of a whole vector with it.
 */
#ifndef DRIVER_CHECK_H
#define DRIVER_CHECK_H

#include "check.h"

/* Relative to the expected value (the rounding of the real type's scale
   factors), with a 1e-12 floor for an expected 0. */
static inline double relative_tolerance(double expected) {
    return TOL(1e-6, 1e-12) * fabs(expected) + 1e-12;
}

/* Each component of an imufuse_vec3 within relative_tolerance of its
   expected value (a macro, so that a failure names the caller's line). */
#define CHECK_VECTOR_NEAR(vector, expected_x, expected_y, expected_z)              \
    do {                                                                         \
        CHECK_NEAR((vector).x, (expected_x), relative_tolerance(expected_x));    \
        CHECK_NEAR((vector).y, (expected_y), relative_tolerance(expected_y));    \
        CHECK_NEAR((vector).z, (expected_z), relative_tolerance(expected_z));    \
    } while (0)

#endif
