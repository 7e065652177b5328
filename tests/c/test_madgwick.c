/*
 * test_madgwick.c - Madgwick's filter against closed forms: the
 * discretised integration of a constant rate, static tilts, a known
 * magnetic heading, convergence from a wrong start, variable dt, and the
 * magnetic reference b (not b/2, the mistake of the much-copied C code).
 */
#include "check.h"
#include "test_support.h"
#include "imufuse/madgwick.h"
#include "imufuse/tilt.h"

/* What a resting sensor at orientation q measures: gravity 9.81 up and a
   field of 50 uT with 60 deg dip toward north. */
static imufuse_vec3 mag_at(imufuse_quat q) {
    return imufuse_quat_rotate_inverse(q, vec(0, 25, -43.30127));
}

static void init_with_beta(imufuse_madgwick *f, double beta) {
    imufuse_madgwick_settings s;
    imufuse_madgwick_default_settings(&s);
    s.beta = (imufuse_real)beta;
    CHECK(imufuse_madgwick_init(f, &s) == 0);
}

/*
 * One step q + 1/2 q (x) (0, w) dt, normalised, is a rotation by
 * 2 atan(|w| dt / 2) about w: after n steps of a constant rate about z the
 * quaternion is [cos(n atan(w dt/2)), 0, 0, sin(n atan(w dt/2))], exactly,
 * and within n (w dt)^3 / 12 of the continuous rotation w t.
 */
static void test_constant_rate_closed_form(void) {
    imufuse_madgwick f;
    const double rate = 1.3, dt = 0.01;
    const int steps = 500;
    double half_angle = steps * atan(rate * dt / 2);
    int i;
    init_with_beta(&f, 0.0);
    CHECK(imufuse_madgwick_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < steps; i++) {
        /* accelerometer along the rotation axis: consistent all the way */
        imufuse_madgwick_update(&f, vec(0, 0, rate), vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    CHECK_NEAR(f.output.quaternion.w, cos(half_angle), TOL(2e-5, 1e-12));
    CHECK_NEAR(f.output.quaternion.z, sin(half_angle), TOL(2e-5, 1e-12));
    CHECK_NEAR(f.output.quaternion.x, 0, TOL(1e-6, 1e-14));
    CHECK_NEAR(2 * half_angle, rate * dt * steps, steps * pow(rate * dt, 3) / 12 * 1.01);
}

/* With beta > 0 and sensors consistent with the a-priori estimate (the
   gradient is taken at q before the step, report eq. 42-44) the gradient is
   zero along the way: the same closed form about the vertical, in 9D. */
static void test_rotation_about_vertical_with_correction(void) {
    imufuse_madgwick f;
    const double rate = -0.7, dt = 0.005;
    const int steps = 1000;
    double half_angle = steps * atan(rate * dt / 2);
    int i;
    init_with_beta(&f, 0.1);
    CHECK(imufuse_madgwick_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < steps; i++) {
        imufuse_quat truth = imufuse_quat_make((imufuse_real)cos(i * atan(rate * dt / 2)), 0, 0,
                                               (imufuse_real)sin(i * atan(rate * dt / 2)));
        imufuse_vec3 mag = mag_at(truth);
        imufuse_madgwick_update(&f, vec(0, 0, rate), resting_accelerometer(truth), &mag, (imufuse_real)dt);
    }
    /* the normalised gradient of rounding noise still takes steps of
       beta dt, so allow a few of those */
    CHECK_NEAR(imufuse_quat_angle_between(
                   f.output.quaternion,
                   imufuse_quat_make((imufuse_real)cos(half_angle), 0, 0, (imufuse_real)sin(half_angle))),
               0, TOL(4 * 0.1 * dt, 4 * 0.1 * dt));
}

static void test_variable_dt(void) {
    imufuse_madgwick f;
    const double rate = 2.0;
    double half_angle = 0, t = 0;
    int i;
    init_with_beta(&f, 0.0);
    CHECK(imufuse_madgwick_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 300; i++) {
        double dt = 0.001 + 0.0005 * (i % 17); /* 1 .. 9 ms */
        imufuse_madgwick_update(&f, vec(rate, 0, 0), vec(9.81, 0, 0), NULL, (imufuse_real)dt);
        half_angle += atan(rate * dt / 2);
        t += dt;
    }
    CHECK_NEAR(f.output.quaternion.w, cos(half_angle), TOL(2e-5, 1e-12));
    CHECK_NEAR(f.output.quaternion.x, sin(half_angle), TOL(2e-5, 1e-12));
    CHECK_NEAR(2 * half_angle, rate * t, 1e-3);
}

static void test_static_tilts(void) {
    static const double tilts[][2] = {{0, 0}, {30, 0}, {0, -40}, {-60, 25}, {150, 10}, {-120, -70}};
    unsigned i;
    for (i = 0; i < sizeof tilts / sizeof tilts[0]; i++) {
        imufuse_madgwick f;
        imufuse_quat truth = euler(tilts[i][0] * DEG, tilts[i][1] * DEG, 0);
        int k;
        init_with_beta(&f, 0.1);
        /* first sample: the tilt, no integration */
        CHECK(imufuse_madgwick_update(&f, vec(1, 2, 3), resting_accelerometer(truth), NULL, (imufuse_real)0.01) == 0);
        CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, truth), 0, TOL(1e-5, 1e-12));
        /* from level (upside down for the 150 deg case is far): converge */
        CHECK(imufuse_madgwick_set_quaternion(&f, euler(0, 0, 0.3)) == 0);
        for (k = 0; k < 3000; k++) {
            imufuse_madgwick_update(&f, vec(0, 0, 0), resting_accelerometer(truth), NULL, (imufuse_real)0.01);
        }
        /* the roll/pitch of the estimate, heading aside */
        CHECK(inclination_error(f.output.quaternion, truth) < 0.2 * DEG);
    }
}

/*
 * A resting sensor, a known field: started from the first sample the
 * estimate is the true orientation; from a heading 20 deg off it converges
 * at the rate the normalised gradient allows (2 beta rad/s): within 0.5 deg
 * after 3 s. With the reference b/2 of the much-copied C code, the magnetic
 * residual at the optimum is -m/2, whose gradient is radial: normalising
 * the total gradient then shrinks the useful (tangential) step, and the
 * error after 3 s is about 4 deg (measured with a model of that variant).
 */
static void test_known_heading_and_reference_b(void) {
    imufuse_madgwick f;
    imufuse_quat truth = euler(20 * DEG, -10 * DEG, 30 * DEG);
    imufuse_vec3 acc = resting_accelerometer(truth), mag = mag_at(truth);
    int k;
    init_with_beta(&f, 0.1);
    CHECK(imufuse_madgwick_update(&f, vec(0, 0, 0), acc, &mag, (imufuse_real)0.01) == 0);
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, truth), 0, TOL(2e-5, 1e-12));
    /* at the optimum it stays (jitter of a few beta dt) */
    for (k = 0; k < 500; k++) {
        imufuse_madgwick_update(&f, vec(0, 0, 0), acc, &mag, (imufuse_real)0.01);
    }
    CHECK(imufuse_quat_angle_between(f.output.quaternion, truth) < 4 * 0.1 * 0.01);
    CHECK(imufuse_madgwick_set_quaternion(&f, euler(20 * DEG, -10 * DEG, 50 * DEG)) == 0);
    for (k = 0; k < 300; k++) {
        imufuse_madgwick_update(&f, vec(0, 0, 0), acc, &mag, (imufuse_real)0.01);
    }
    CHECK(imufuse_quat_angle_between(f.output.quaternion, truth) < 0.5 * DEG);
}

/* Convergence from far away (and from upside down) in 9D. */
static void test_convergence_from_a_wrong_start(void) {
    static const double starts[][3] = {{0, 0, 0}, {170, 0, 0}, {0, 80, -150}, {-90, -30, 100}};
    unsigned i;
    for (i = 0; i < sizeof starts / sizeof starts[0]; i++) {
        imufuse_madgwick f;
        imufuse_quat truth = euler(-35 * DEG, 15 * DEG, -120 * DEG);
        imufuse_vec3 acc = resting_accelerometer(truth), mag = mag_at(truth);
        int k;
        init_with_beta(&f, 0.5);
        CHECK(imufuse_madgwick_set_quaternion(&f, euler(starts[i][0] * DEG, starts[i][1] * DEG,
                                                        starts[i][2] * DEG)) == 0);
        for (k = 0; k < 2000; k++) {
            imufuse_madgwick_update(&f, vec(0, 0, 0), acc, &mag, (imufuse_real)0.01);
        }
        CHECK(imufuse_quat_angle_between(f.output.quaternion, truth) < 0.5 * DEG);
    }
}

/* The magnetometer's unit does not matter, nor does the accelerometer's. */
static void test_units_do_not_matter(void) {
    imufuse_madgwick a, b;
    imufuse_quat truth = euler(5 * DEG, 10 * DEG, 15 * DEG);
    imufuse_vec3 acc = resting_accelerometer(truth), mag = mag_at(truth);
    imufuse_vec3 acc_g = imufuse_vec3_scale(acc, (imufuse_real)(1 / 9.81));
    imufuse_vec3 mag_gauss = imufuse_vec3_scale(mag, (imufuse_real)0.01);
    int k;
    init_with_beta(&a, 0.1);
    init_with_beta(&b, 0.1);
    imufuse_madgwick_set_quaternion(&a, imufuse_quat_identity());
    imufuse_madgwick_set_quaternion(&b, imufuse_quat_identity());
    for (k = 0; k < 200; k++) {
        imufuse_madgwick_update(&a, vec(0.1, 0, 0), acc, &mag, (imufuse_real)0.01);
        imufuse_madgwick_update(&b, vec(0.1, 0, 0), acc_g, &mag_gauss, (imufuse_real)0.01);
    }
    CHECK_NEAR(imufuse_quat_angle_between(a.output.quaternion, b.output.quaternion), 0, TOL(1e-4, 1e-10));
}

int main(void) {
    RUN(test_constant_rate_closed_form);
    RUN(test_rotation_about_vertical_with_correction);
    RUN(test_variable_dt);
    RUN(test_static_tilts);
    RUN(test_known_heading_and_reference_b);
    RUN(test_convergence_from_a_wrong_start);
    RUN(test_units_do_not_matter);
    return check_summary();
}
