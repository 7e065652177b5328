/*
 * smoothing.c - compensated sum, moving average, exponential smoothing
 * (imufuse/smoothing.h).
 */
#include "imufuse/smoothing.h"

#include "settings_internal.h"

/* ---- compensated sum ---- */

/* Knuth's TwoSum: *sum + *error == a + b exactly, *sum = fl(a + b). No
   assumption on the magnitudes of a and b (unlike Dekker's FastTwoSum). */
static void two_sum(imufuse_real a, imufuse_real b, imufuse_real *sum, imufuse_real *error) {
    imufuse_real s = a + b;
    imufuse_real b_virtual = s - a;
    imufuse_real a_virtual = s - b_virtual;
    *sum = s;
    *error = (a - a_virtual) + (b - b_virtual);
}

static void compensated_reset(imufuse_compensated_sum *s) {
    s->high = 0;
    s->low = 0;
}

/*
 * The rounding error of every addition is collected in low (Neumaier's
 * variant of Kahan's compensated summation, with Knuth's branch-free TwoSum).
 * The loop-carried work is one addition to high and one to low, so this
 * costs about as much time as a plain sum in a tight loop.
 */
static void compensated_add(imufuse_compensated_sum *s, imufuse_real value) {
    imufuse_real error;
    two_sum(s->high, value, &s->high, &error);
    s->low += error;
}

static imufuse_real compensated_value(const imufuse_compensated_sum *s) {
    return s->high + s->low;
}

/* The public entry points wrap the static versions, which the compiler may
   inline into the per-sample code below (an exported function in a
   position-independent build may not be). */
void imufuse_compensated_sum_reset(imufuse_compensated_sum *s) {
    compensated_reset(s);
}

void imufuse_compensated_sum_add(imufuse_compensated_sum *s, imufuse_real value) {
    compensated_add(s, value);
}

imufuse_real imufuse_compensated_sum_value(const imufuse_compensated_sum *s) {
    return compensated_value(s);
}

void imufuse_compensated_sum3_reset(imufuse_compensated_sum sums[3]) {
    compensated_reset(&sums[0]);
    compensated_reset(&sums[1]);
    compensated_reset(&sums[2]);
}

void imufuse_compensated_sum3_add(imufuse_compensated_sum sums[3], imufuse_vec3 value) {
    compensated_add(&sums[0], value.x);
    compensated_add(&sums[1], value.y);
    compensated_add(&sums[2], value.z);
}

imufuse_vec3 imufuse_compensated_sum3_value(const imufuse_compensated_sum sums[3]) {
    return imufuse_vec3_make(compensated_value(&sums[0]), compensated_value(&sums[1]),
                             compensated_value(&sums[2]));
}

/* ---- moving average ---- */

/*
 * Slide one sample into a window: window += x - old (old = 0 while the
 * window fills) and lap += x. x - old is split exactly into a rounded
 * difference and its error, so that the window's high part takes a single
 * addition per sample (the step every later sample waits for).
 */
static void slide_sums(imufuse_compensated_sum *window, imufuse_compensated_sum *lap, imufuse_real old,
                       imufuse_real x) {
    imufuse_real difference, difference_error, error;
    two_sum(x, -old, &difference, &difference_error);
    two_sum(window->high, difference, &window->high, &error);
    window->low += error + difference_error;
    compensated_add(lap, x);
}

/*
 * Once the ring wraps, the buffer holds exactly the samples of the lap just
 * finished: their sum, accumulated fresh, replaces the running sum so that
 * rounding errors from samples long gone cannot build up.
 */
static void close_lap(imufuse_compensated_sum *window, imufuse_compensated_sum *lap) {
    *window = *lap;
    compensated_reset(lap);
}

/* Counts the stored sample and moves to the next slot; 1 when it wrapped. */
static int advance_ring(size_t *next, size_t *count, size_t length) {
    if (*count < length) (*count)++;
    (*next)++;
    if (*next < length) return 0;
    *next = 0;
    return 1;
}

int imufuse_moving_average_init(imufuse_moving_average *m, imufuse_real *buffer, size_t length) {
    if (!m || !buffer || length == 0) return -1;
    m->buffer = buffer;
    m->length = length;
    imufuse_moving_average_reset(m);
    return 0;
}

void imufuse_moving_average_reset(imufuse_moving_average *m) {
    m->count = 0;
    m->next = 0;
    compensated_reset(&m->window_sum);
    compensated_reset(&m->lap_sum);
    m->skipped_samples = 0;
    m->mean = 0;
}

imufuse_real imufuse_moving_average_update(imufuse_moving_average *m, imufuse_real x) {
    imufuse_real old;
    if (!IMUFUSE_IS_FINITE(x)) {
        m->skipped_samples++;
        return m->mean;
    }
    old = m->count == m->length ? m->buffer[m->next] : 0;
    slide_sums(&m->window_sum, &m->lap_sum, old, x);
    m->buffer[m->next] = x;
    if (advance_ring(&m->next, &m->count, m->length)) close_lap(&m->window_sum, &m->lap_sum);
    m->mean = compensated_value(&m->window_sum) / (imufuse_real)m->count;
    return m->mean;
}

int imufuse_moving_average_vec3_init(imufuse_moving_average_vec3 *m, imufuse_vec3 *buffer, size_t length) {
    if (!m || !buffer || length == 0) return -1;
    m->buffer = buffer;
    m->length = length;
    imufuse_moving_average_vec3_reset(m);
    return 0;
}

void imufuse_moving_average_vec3_reset(imufuse_moving_average_vec3 *m) {
    m->count = 0;
    m->next = 0;
    imufuse_compensated_sum3_reset(m->window_sum);
    imufuse_compensated_sum3_reset(m->lap_sum);
    m->skipped_samples = 0;
    m->mean = imufuse_vec3_make(0, 0, 0);
}

imufuse_vec3 imufuse_moving_average_vec3_update(imufuse_moving_average_vec3 *m, imufuse_vec3 x) {
    imufuse_vec3 old = imufuse_vec3_make(0, 0, 0);
    imufuse_real count;
    int axis;
    if (!imufuse_vec3_is_finite(x)) {
        m->skipped_samples++;
        return m->mean;
    }
    if (m->count == m->length) old = m->buffer[m->next];
    slide_sums(&m->window_sum[0], &m->lap_sum[0], old.x, x.x);
    slide_sums(&m->window_sum[1], &m->lap_sum[1], old.y, x.y);
    slide_sums(&m->window_sum[2], &m->lap_sum[2], old.z, x.z);
    m->buffer[m->next] = x;
    if (advance_ring(&m->next, &m->count, m->length))
        for (axis = 0; axis < 3; axis++) close_lap(&m->window_sum[axis], &m->lap_sum[axis]);
    count = (imufuse_real)m->count;
    m->mean = imufuse_vec3_make(compensated_value(&m->window_sum[0]) / count,
                                compensated_value(&m->window_sum[1]) / count,
                                compensated_value(&m->window_sum[2]) / count);
    return m->mean;
}

/* ---- exponential smoothing ---- */

/*
 * 1 - exp(-u) for u >= 0 without the cancellation of 1 - exp(-u) at small u
 * (which would cost alpha most of its digits when tau spans many samples):
 * there, the Taylor series u (1 - u/2 (1 - u/3 (1 - ...))) to 12 terms,
 * whose first dropped term u^13 / 13! is far below one ulp for u < 0.1.
 */
static imufuse_real one_minus_exp_negative(imufuse_real u) {
    imufuse_real nested = 1;
    int k;
    if (u >= IMUFUSE_R(0.1)) return 1 - IMUFUSE_EXP(-u);
    for (k = 12; k >= 2; k--) nested = 1 - u / (imufuse_real)k * nested;
    return u * nested;
}

imufuse_real imufuse_smoothing_alpha_from_time_constant(imufuse_real time_constant, imufuse_real sample_rate) {
    imufuse_real alpha;
    if (!imufuse_setting_positive(time_constant) || !imufuse_setting_positive(sample_rate)) return -1;
    alpha = one_minus_exp_negative(1 / (time_constant * sample_rate));
    /* A time constant far above the sample period rounds alpha to 0 (no
       response at all): keep the smallest positive step instead. */
    return alpha > 0 ? alpha : IMUFUSE_REAL_EPSILON;
}

imufuse_real imufuse_smoothing_alpha_from_cutoff(imufuse_real cutoff_frequency, imufuse_real sample_rate) {
    if (!imufuse_setting_positive(cutoff_frequency) || !imufuse_setting_positive(sample_rate)) return -1;
    if (cutoff_frequency > sample_rate / 2) return -1;
    return imufuse_smoothing_alpha_from_time_constant(1 / (2 * IMUFUSE_PI * cutoff_frequency), sample_rate);
}

static int valid_alpha(imufuse_real alpha) {
    return alpha > 0 && alpha <= 1;
}

int imufuse_exponential_smoothing_init(imufuse_exponential_smoothing *s, imufuse_real alpha) {
    if (!s || !valid_alpha(alpha)) return -1;
    s->alpha = alpha;
    imufuse_exponential_smoothing_reset(s);
    return 0;
}

void imufuse_exponential_smoothing_reset(imufuse_exponential_smoothing *s) {
    s->initialised = 0;
    s->skipped_samples = 0;
    s->value = 0;
}

imufuse_real imufuse_exponential_smoothing_update(imufuse_exponential_smoothing *s, imufuse_real x) {
    if (!IMUFUSE_IS_FINITE(x)) {
        s->skipped_samples++;
    } else if (!s->initialised) {
        s->value = x;
        s->initialised = 1;
    } else {
        s->value += s->alpha * (x - s->value);
    }
    return s->value;
}

int imufuse_exponential_smoothing_vec3_init(imufuse_exponential_smoothing_vec3 *s, imufuse_real alpha) {
    if (!s || !valid_alpha(alpha)) return -1;
    s->alpha = alpha;
    imufuse_exponential_smoothing_vec3_reset(s);
    return 0;
}

void imufuse_exponential_smoothing_vec3_reset(imufuse_exponential_smoothing_vec3 *s) {
    s->initialised = 0;
    s->skipped_samples = 0;
    s->value = imufuse_vec3_make(0, 0, 0);
}

imufuse_vec3 imufuse_exponential_smoothing_vec3_update(imufuse_exponential_smoothing_vec3 *s, imufuse_vec3 x) {
    if (!imufuse_vec3_is_finite(x)) {
        s->skipped_samples++;
    } else if (!s->initialised) {
        s->value = x;
        s->initialised = 1;
    } else {
        s->value = imufuse_vec3_add(s->value, imufuse_vec3_scale(imufuse_vec3_sub(x, s->value), s->alpha));
    }
    return s->value;
}
