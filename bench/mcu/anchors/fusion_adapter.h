/*
 * bench/mcu/anchors/fusion_adapter.h - x-io Technologies' Fusion AHRS behind
 * the core's update signature, so that the benchmark harness measures it in
 * the same loop as the core's filters. Fusion itself is not in this
 * repository: bench/mcu/run.py fetches the source of the imufusion package
 * (the version installed in the Python it runs with) into the build
 * directory and builds the bench image variant with it (firmware/Makefile,
 * bench-fusion-image).
 *
 * Fusion wants the gyro in deg/s and the accelerometer in g: the harness
 * converts its copy of the samples before Fusion's passes, so the measured
 * call gets them ready (fusion_adapter_convert_sample).
 */
#ifndef BENCH_MCU_FUSION_ADAPTER_H
#define BENCH_MCU_FUSION_ADAPTER_H

#include <stdint.h>

#include "Fusion.h"
#include "imufuse/quaternion.h"

/* Fusion's default settings (FusionAhrsInitialise: gain 0.5, no gyro
   overrange detection, no acceleration or magnetic rejection) with the ENU
   convention, the sample period dt (set once: the recording's rate is
   constant), the start-up gain ramp skipped (so that its steady state is
   measured) and the start orientation `start` (sensor -> ENU, the
   convention of both). With `with_rejection`, the settings of Fusion's
   README example instead: gyro range 2000 deg/s, acceleration and magnetic
   rejection at 10 deg, recovery after 5 s, the features that correspond to
   our filters' gating. */
void fusion_adapter_start(FusionAhrs *ahrs, imufuse_real dt, imufuse_quat start, int with_rejection);
/* gyr deg/s, acc g, mag any unit or NULL (6D); dt is unused (see start). */
uint32_t fusion_adapter_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc, const imufuse_vec3 *mag,
                               imufuse_real dt);
imufuse_quat fusion_adapter_quaternion(const FusionAhrs *ahrs);
/* rad/s -> deg/s and m/s^2 -> g, in place, for one sample's gyro and
   accelerometer. */
void fusion_adapter_convert_sample(float gyr[3], float acc[3]);

#endif /* BENCH_MCU_FUSION_ADAPTER_H */
