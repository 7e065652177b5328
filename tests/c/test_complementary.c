/*
 * test_complementary.c - imufuse's complementary filter against closed
 * forms: exact integration of a constant rate, the second-order
 * (Butterworth) inclination response and the first-order heading response
 * with their time constants, rate independence, the gyro bias at rest,
 * magnetic disturbance rejection and acceptance of a new field, averaging
 * of linear accelerations, accelerometer rejection.
 */
#include "check.h"
#include "test_support.h"
#include "imufuse/complementary.h"

static const imufuse_vec3 ZERO = {0, 0, 0};

static imufuse_vec3 field_at(imufuse_quat q, double norm, double dip_deg, double bearing_deg) {
    double horizontal = norm * cos(dip_deg * DEG);
    return imufuse_quat_rotate_inverse(q, vec(horizontal * sin(bearing_deg * DEG),
                                              horizontal * cos(bearing_deg * DEG),
                                              -norm * sin(dip_deg * DEG)));
}

static void init_default(imufuse_complementary *f) {
    CHECK(imufuse_complementary_init(f, NULL) == 0);
}

/* The step is exact to 5th order in the angle per step: a constant rate
   about the vertical gives the continuous closed form q_z(w t). */
static void test_constant_rate_closed_form(void) {
    imufuse_complementary f;
    const double rate = 3.0, dt = 0.005;
    const int steps = 400;
    imufuse_quat expected;
    int i;
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < steps; i++) {
        imufuse_complementary_update(&f, vec(0, 0, rate), vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    expected = imufuse_quat_make((imufuse_real)cos(rate * dt * steps / 2), 0, 0,
                                 (imufuse_real)sin(rate * dt * steps / 2));
    /* per step the angle is short by 4/15 (w dt/2)^5 */
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, expected), 0,
               TOL(2e-5, 1e-12 + steps * 0.27 * pow(rate * dt / 2, 5)));
    /* large steps (half angle 0.6 rad) take the cos/sin path: exact too */
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 5; i++) {
        imufuse_complementary_update(&f, vec(0, 0, rate), vec(0, 0, 9.81), NULL, (imufuse_real)0.4);
    }
    expected = imufuse_quat_make((imufuse_real)cos(rate * 2.0 / 2), 0, 0, (imufuse_real)sin(rate * 2.0 / 2));
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, expected), 0, TOL(2e-5, 1e-12));
}

/* Irregular sampling: each update integrates its own dt. */
static void test_variable_dt(void) {
    imufuse_complementary f;
    const double rate = -1.7;
    double t = 0, bound = 1e-12;
    imufuse_quat expected;
    int i;
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 500; i++) {
        double dt = 0.001 + 0.0007 * (i % 13); /* 1 .. 9.4 ms */
        imufuse_complementary_update(&f, vec(0, 0, rate), vec(0, 0, 9.81), NULL, (imufuse_real)dt);
        t += dt;
        bound += 0.27 * pow(fabs(rate) * dt / 2, 5); /* the step's 5th-order term */
    }
    expected = imufuse_quat_make((imufuse_real)cos(rate * t / 2), 0, 0, (imufuse_real)sin(rate * t / 2));
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, expected), 0, TOL(2e-5, bound));
}

/*
 * A small tilt error theta0 decays as the Butterworth step response with
 * time constant tau (damping 1/sqrt 2, natural frequency sqrt 2 / tau):
 *     theta(t) = theta0 exp(-t/tau) (cos(t/tau) + sin(t/tau)),
 * 0.508 theta0 at tau, 0.067 at 2 tau, an overshoot of -0.042 at 3 tau.
 */
static double butterworth_response(double t_over_tau) {
    return exp(-t_over_tau) * (cos(t_over_tau) + sin(t_over_tau));
}

static double tilt_error_after(double rate_hz, double seconds) {
    imufuse_complementary f;
    const double theta0 = 1.0 * DEG;
    double dt = 1.0 / rate_hz;
    int i, steps = (int)(seconds * rate_hz + 0.5);
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, euler(theta0, 0, 0)) == 0);
    for (i = 0; i < steps; i++) {
        imufuse_complementary_update(&f, ZERO, vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    return inclination_error(f.output.quaternion, imufuse_quat_identity()) / theta0;
}

static void test_inclination_time_constant(void) {
    const double tau = 3.0; /* the default tau_accelerometer */
    CHECK_NEAR(tilt_error_after(500, tau), butterworth_response(1), 0.01);
    CHECK_NEAR(tilt_error_after(500, 2 * tau), butterworth_response(2), 0.01);
    CHECK_NEAR(tilt_error_after(500, 3 * tau), fabs(butterworth_response(3)), 0.01);
}

/* Gains are time constants: the response does not depend on the rate. */
static void test_rate_independence(void) {
    double at_50 = tilt_error_after(50, 3.0), at_1000 = tilt_error_after(1000, 3.0);
    CHECK_NEAR(at_50, at_1000, 0.01);
    CHECK_NEAR(at_1000, butterworth_response(1), 0.01);
}

/*
 * The low-pass state lives in the earth frame, so turning does not disturb
 * it: a tilt error with the sensor spinning about the vertical at 3 rad/s
 * decays as the same Butterworth response as at rest. (A sensor-frame state
 * not turned with the gyro would point the correction the wrong way within
 * a fraction of a turn.)
 */
static void test_inclination_response_while_turning(void) {
    imufuse_complementary f;
    const double theta0 = 1.0 * DEG, rate = 3.0, dt = 0.002, tau = 3.0;
    int i, steps = (int)(tau / dt + 0.5);
    imufuse_quat truth;
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, euler(theta0, 0, 0)) == 0);
    for (i = 0; i < steps; i++) {
        imufuse_complementary_update(&f, vec(0, 0, rate), vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    truth = imufuse_quat_make((imufuse_real)cos(rate * dt * steps / 2), 0, 0,
                              (imufuse_real)sin(rate * dt * steps / 2));
    CHECK_NEAR(inclination_error(f.output.quaternion, truth) / theta0, butterworth_response(1), 0.01);
}

/* Heading: first order, exp(-t / tau_m); the magnetometer never tilts. */
static void test_heading_time_constant_and_no_tilt(void) {
    imufuse_complementary f;
    imufuse_complementary_settings s;
    imufuse_quat truth = euler(0, 0, 0);
    imufuse_vec3 mag = field_at(truth, 50, 60, 0);
    const double theta0 = 2.0 * DEG, dt = 0.005, tau = 9.0;
    int i;
    init_default(&f);
    CHECK(imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &mag, (imufuse_real)dt) == 0);
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, truth), 0, TOL(2e-5, 1e-12));
    CHECK(imufuse_complementary_set_quaternion(&f, euler(0, 0, theta0)) == 0);
    for (i = 0; i < (int)(tau / dt); i++) {
        imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &mag, (imufuse_real)dt);
    }
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, truth) / theta0, exp(-1.0), 0.01);
    CHECK(inclination_error(f.output.quaternion, truth) < TOL(1e-5, 1e-9));

    /* a field with the wrong dip (tests off) still only turns the heading */
    imufuse_complementary_default_settings(&s);
    s.magnetic_dip_threshold = 0;
    s.magnetic_norm_threshold = 0;
    CHECK(imufuse_complementary_init(&f, &s) == 0);
    truth = euler(10 * DEG, -20 * DEG, 50 * DEG);
    mag = field_at(truth, 50, 85, 0);
    CHECK(imufuse_complementary_set_quaternion(&f, euler(10 * DEG, -20 * DEG, 0)) == 0);
    for (i = 0; i < 12000; i++) {
        imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &mag, (imufuse_real)dt);
        if (inclination_error(f.output.quaternion, truth) > TOL(1e-4, 1e-8)) {
            CHECK(!"the magnetometer tilted the estimate");
            return;
        }
    }
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, truth), 0, 0.01);
}

/* The bias is learned at rest only, after rest_time, with time constant
   bias_tau (defaults 1.5 s and 2 s). */
static void test_gyro_bias_at_rest(void) {
    imufuse_complementary f;
    imufuse_vec3 bias = vec(0.01, -0.02, 0.015);
    const double dt = 0.01;
    int i;
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 100; i++) { /* 1 s: not yet at rest long enough */
        imufuse_complementary_update(&f, bias, vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    CHECK(f.output.gyro_bias.x == 0 && f.output.gyro_bias.z == 0);
    for (i = 0; i < 2200; i++) { /* 22 s more: > 10 bias_tau at rest */
        imufuse_complementary_update(&f, bias, vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    CHECK_NEAR(f.output.gyro_bias.x, bias.x, 1e-5);
    CHECK_NEAR(f.output.gyro_bias.y, bias.y, 1e-5);
    CHECK_NEAR(f.output.gyro_bias.z, bias.z, 1e-5);
    /* turning at 0.1 rad/s (above the 2 deg/s rest threshold): not rest */
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 1000; i++) {
        imufuse_complementary_update(&f, vec(0, 0, 0.1), vec(0, 0, 9.81), NULL, (imufuse_real)dt);
    }
    CHECK(f.output.gyro_bias.z == 0);
    CHECK(imufuse_complementary_set_gyro_bias(&f, vec(1, 2, 3)) == 0 && f.output.gyro_bias.y == 2);
}

/*
 * Magnetic disturbance: the norm grows by half and the field turns 30 deg.
 * It is rejected (flag, heading kept) until it has stayed steady for
 * magnetic_new_field_time (20 s), then accepted as the new field. A dip
 * change beyond 10 deg is rejected too.
 */
static void test_magnetic_disturbance(void) {
    imufuse_complementary f;
    imufuse_quat truth = euler(0, 0, 0);
    imufuse_vec3 field = field_at(truth, 50, 60, 0), disturbed = field_at(truth, 75, 60, 30);
    imufuse_vec3 steep = field_at(truth, 50, 75, 0);
    const double dt = 0.01;
    int i;
    uint32_t flags = 0;
    init_default(&f);
    CHECK(imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &field, (imufuse_real)dt) == 0);
    for (i = 0; i < 100; i++) {
        CHECK(imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &field, (imufuse_real)dt) == 0);
    }
    CHECK(imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &steep, (imufuse_real)dt) ==
          IMUFUSE_FLAG_MAGNETOMETER_REJECTED);
    for (i = 0; i < 1990; i++) { /* 19.9 s */
        flags |= imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &disturbed, (imufuse_real)dt);
        if (!(flags & IMUFUSE_FLAG_MAGNETOMETER_REJECTED)) {
            break;
        }
    }
    CHECK(flags == IMUFUSE_FLAG_MAGNETOMETER_REJECTED);
    CHECK(imufuse_quat_angle_between(f.output.quaternion, truth) < TOL(1e-5, 1e-9));
    for (i = 0; i < 200; i++) {
        flags = imufuse_complementary_update(&f, ZERO, resting_accelerometer(truth), &disturbed, (imufuse_real)dt);
    }
    CHECK(flags == 0); /* accepted as the new field */
    CHECK(imufuse_quat_angle_between(f.output.quaternion, truth) > 0.1 * DEG); /* and followed */
}

/*
 * A level sensor shaken horizontally at 2 Hz with 2 g (x) and 1 g (y): the inclination
 * error is linear in the acceleration, so the Butterworth loop attenuates
 * it by (w0/w)^2 = (0.471/12.57)^2: 2.24 rad * 1/711 = 0.18 deg amplitude.
 */
static void test_linear_acceleration_averages_out(void) {
    imufuse_complementary f;
    const double dt = 0.002;
    double worst = 0;
    int i;
    init_default(&f);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    for (i = 0; i < 15000; i++) {
        double t = i * dt, shake = 2 * 9.81 * sin(2 * PI * 2 * t);
        double error;
        imufuse_complementary_update(&f, ZERO, vec(shake, 0.5 * shake, 9.81), NULL, (imufuse_real)dt);
        error = inclination_error(f.output.quaternion, imufuse_quat_identity());
        if (t > 20 && error > worst) { /* after the start transient (7 tau) */
            worst = error;
        }
    }
    /* |H(jw)| = 1 / |1 - tau tau/2 w^2 + j tau w| at w = 4 pi */
    {
        double w = 4 * PI, tau = 3.0, re = 1 - tau * tau / 2 * w * w, im = tau * w;
        CHECK_NEAR(worst, sqrt(1 + 0.25) * 2 / sqrt(re * re + im * im), 0.01 * DEG);
    }
}

static void test_accelerometer_rejection_and_units(void) {
    imufuse_complementary f, g;
    imufuse_complementary_settings s;
    imufuse_quat truth = euler(20 * DEG, 30 * DEG, 0);
    int i;
    imufuse_complementary_default_settings(&s);
    s.accelerometer_rejection = (imufuse_real)0.1;
    CHECK(imufuse_complementary_init(&f, &s) == 0);
    CHECK(imufuse_complementary_set_quaternion(&f, imufuse_quat_identity()) == 0);
    CHECK(imufuse_complementary_update(&f, ZERO, vec(0, 0, 1.5 * 9.81), NULL, (imufuse_real)0.01) ==
          IMUFUSE_FLAG_ACCELEROMETER_REJECTED);
    CHECK(imufuse_complementary_update(&f, ZERO, vec(0, 0, 1.05 * 9.81), NULL, (imufuse_real)0.01) == 0);
    /* accelerometer in g with gravity_norm 1 is the same filter */
    imufuse_complementary_default_settings(&s);
    s.gravity_norm = 1;
    CHECK(imufuse_complementary_init(&f, &s) == 0);
    s.gravity_norm = (imufuse_real)9.81;
    CHECK(imufuse_complementary_init(&g, &s) == 0);
    imufuse_complementary_set_quaternion(&f, imufuse_quat_identity());
    imufuse_complementary_set_quaternion(&g, imufuse_quat_identity());
    for (i = 0; i < 1000; i++) {
        imufuse_vec3 acc = resting_accelerometer(truth);
        imufuse_complementary_update(&f, vec(0.1, 0, 0), imufuse_vec3_scale(acc, (imufuse_real)(1 / 9.81)),
                                     NULL, (imufuse_real)0.01);
        imufuse_complementary_update(&g, vec(0.1, 0, 0), acc, NULL, (imufuse_real)0.01);
    }
    CHECK_NEAR(imufuse_quat_angle_between(f.output.quaternion, g.output.quaternion), 0, TOL(1e-4, 1e-10));
}

int main(void) {
    RUN(test_constant_rate_closed_form);
    RUN(test_variable_dt);
    RUN(test_inclination_time_constant);
    RUN(test_rate_independence);
    RUN(test_inclination_response_while_turning);
    RUN(test_heading_time_constant_and_no_tilt);
    RUN(test_gyro_bias_at_rest);
    RUN(test_magnetic_disturbance);
    RUN(test_linear_acceleration_averages_out);
    RUN(test_accelerometer_rejection_and_units);
    return check_summary();
}
