/*
 * settings_internal.h - the range checks every init applies to its settings
 * (filters, smoothing, calibration, dead reckoning): private to core/src.
 */
#ifndef IMUFUSE_SETTINGS_INTERNAL_H
#define IMUFUSE_SETTINGS_INTERNAL_H

#include "imufuse/config.h"

/* A gain, time constant or rate must be finite and >= 0 (or > 0); NaN fails
   both comparisons. */
static inline int imufuse_setting_nonnegative(imufuse_real value) {
    return value >= IMUFUSE_R(0.0) && value <= IMUFUSE_REAL_MAX;
}

static inline int imufuse_setting_positive(imufuse_real value) {
    return value > IMUFUSE_R(0.0) && value <= IMUFUSE_REAL_MAX;
}

#endif /* IMUFUSE_SETTINGS_INTERNAL_H */
