/*
 * bench/mcu/anchors/fusion_adapter.c - see fusion_adapter.h.
 */
#include "fusion_adapter.h"

#include <stddef.h>

#include "imufuse/config.h"

static FusionVector fusion_vector(imufuse_vec3 v)
{
    FusionVector out;
    out.axis.x = v.x;
    out.axis.y = v.y;
    out.axis.z = v.z;
    return out;
}

void fusion_adapter_start(FusionAhrs *ahrs, imufuse_real dt, imufuse_quat start, int with_rejection)
{
    FusionAhrsSettings settings = fusionAhrsDefaultSettings;
    FusionQuaternion q;
    settings.convention = FusionConventionEnu;
    settings.sampleRate = 1.0f / dt;
    if (with_rejection) {
        settings.gyroscopeRange = 2000.0f;
        settings.accelerationRejection = 10.0f;
        settings.magneticRejection = 10.0f;
        settings.rejectionTimeout = 5.0f;
    }
    FusionAhrsInitialise(ahrs);
    FusionAhrsSetSettings(ahrs, &settings);
    FusionAhrsSetSamplePeriod(ahrs, dt);
    FusionAhrsSkipStartup(ahrs);
    q.element.w = start.w;
    q.element.x = start.x;
    q.element.y = start.y;
    q.element.z = start.z;
    FusionAhrsSetQuaternion(ahrs, q);
}

uint32_t fusion_adapter_update(void *filter, imufuse_vec3 gyr, imufuse_vec3 acc, const imufuse_vec3 *mag,
                               imufuse_real dt)
{
    (void)dt;
    if (mag == NULL) {
        FusionAhrsUpdateNoMagnetometer(filter, fusion_vector(gyr), fusion_vector(acc));
    } else {
        FusionAhrsUpdate(filter, fusion_vector(gyr), fusion_vector(acc), fusion_vector(*mag));
    }
    return 0u;
}

imufuse_quat fusion_adapter_quaternion(const FusionAhrs *ahrs)
{
    const FusionQuaternion q = FusionAhrsGetQuaternion(ahrs);
    imufuse_quat out;
    out.w = q.element.w;
    out.x = q.element.x;
    out.y = q.element.y;
    out.z = q.element.z;
    return out;
}

void fusion_adapter_convert_sample(float gyr[3], float acc[3])
{
    const float degrees_per_radian = 57.29577951308232f;
    int i;
    for (i = 0; i < 3; i++) {
        gyr[i] *= degrees_per_radian;
        acc[i] /= IMUFUSE_STANDARD_GRAVITY;
    }
}
