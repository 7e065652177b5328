/*
 * lsm303dlhc.h - driver for the ST LSM303DLHC accelerometer + magnetometer
 * (I2C1 of the STM32F3 Discovery), written from its datasheet, ST DocID018771
 * Rev 2 ("the datasheet" below; register names are the authority, section
 * numbers refer to that revision).
 *
 * Outputs are in imufuse's units and types: acceleration in m/s^2 (specific
 * force: at rest +g along up, docs/conventions.md), magnetic field in
 * microtesla, as imufuse_vec3 of imufuse_real (float in the firmware build).
 * Axes are the chip's own (as printed on the package).
 *
 * Typical use, once per 10 ms tick:
 *     lsm303dlhc chip;
 *     lsm303dlhc_settings settings = lsm303dlhc_default_settings(100);
 *     if (lsm303dlhc_init(&chip, &bus, &settings) != IMUFUSE_SENSOR_OK) ...
 *     ...
 *     lsm303dlhc_read_mean_acceleration(&chip, &acceleration, &report);
 *     lsm303dlhc_read_magnetic_field(&chip, &field);   (NO_DATA: nothing new)
 *
 * ---- Register map used (datasheet section 6, Table 17) ----
 * Accelerometer, 7-bit I2C address 0011001b = 0x19 (SA0_A tied high on the
 * Discovery; 5.1.2). Multi-byte transfers set bit 7 of the sub-address to
 * auto-increment (5.1.1); without it the same register repeats.
 *   20h CTRL_REG1_A   ODR[7:4] LPen[3] Zen Yen Xen            (7.1.1)
 *   21h CTRL_REG2_A   high-pass filter (we write 0: off)       (7.1.2)
 *   22h CTRL_REG3_A   INT1 routing (we write 0)                (7.1.3)
 *   23h CTRL_REG4_A   BDU[7] BLE[6] FS[5:4] HR[3] 0 0 SIM[0]    (7.1.4)
 *   24h CTRL_REG5_A   BOOT[7] FIFO_EN[6] ...                   (7.1.5)
 *   27h STATUS_REG_A  ZYXOR[7] .. ZYXDA[3] ..                  (7.1.8)
 *   28h-2Dh OUT_X_L_A .. OUT_Z_H_A: 16-bit two's complement, low byte
 *         first (BLE = 0), LEFT-justified: 12 significant bits in high-
 *         resolution mode, the low 4 bits read 0 (see the scaling note)
 *   2Eh FIFO_CTRL_REG_A FM[7:6] (00 bypass, 01 FIFO, 10 stream, 11 trigger)
 *         TR[5] FTH[4:0] (watermark)                           (7.1.12)
 *   2Fh FIFO_SRC_REG_A  WTM OVRN_FIFO EMPTY FSS[4:0]           (7.1.13)
 * Magnetometer, 7-bit I2C address 0011110b = 0x1E (5.1.3). Its address
 * pointer increments by itself with a twist: after 08h it returns to 03h, and
 * after any address >= 12 (0Ch) it goes to 00h (5.1.3).
 *   00h CRA_REG_M  TEMP_EN[7] 0 0 DO[4:2] 0 0 (output rate)    (7.2.1)
 *   01h CRB_REG_M  GN[7:5] 00000 (gain / full scale)           (7.2.2)
 *   02h MR_REG_M   000000 MD[1:0] (00 continuous, 11 sleep)    (7.2.3)
 *   03h-08h OUT_X_H_M, OUT_X_L_M, OUT_Z_H_M, OUT_Z_L_M, OUT_Y_H_M, OUT_Y_L_M:
 *         BIG-endian (high byte first) and ordered X, Z, Y - not X, Y, Z.
 *         This is the address map of Table 17; the register descriptions in
 *         7.2.4-7.2.6 list them as X, Y, Z, but X, Z, Y is what users of
 *         the parts report measuring (docs/drivers.md). Range -2048..+2047;
 *         -4096 (F000h) is reported for an overflowed axis.
 *   09h SR_REG_M   LOCK[1] DRDY[0]                             (7.2.7)
 *   0Ah-0Ch IRA_REG_M, IRB_REG_M, IRC_REG_M: 'H' (48h), '4' (34h), '3' (33h)
 *   31h-32h TEMP_OUT_H_M, TEMP_OUT_L_M: 12-bit two's complement, high byte
 *         first, LEFT-justified (TEMP11..TEMP4 | TEMP3..TEMP0 0000), 8 LSB
 *         per degC; the datasheet gives no zero point (7.2.9, Table 3).
 *
 * ---- Identity ----
 * The accelerometer has no WHO_AM_I in the datasheet (some parts answer 33h
 * at 0Fh, undocumented, so we do not rely on it). The identity check is:
 *  1. the magnetometer at 0x1E answers 'H','4','3' in IRA..IRC (datasheet
 *     7.2.8). This proves an LSM303DLH/DLM/DLHC-family magnetometer; it does
 *     not tell the DLHC from its predecessors (they answer the same);
 *  2. the accelerometer at 0x19 acknowledges and every control register
 *     written during init reads back as written.
 * An LSM303AGR (which replaced the DLHC on later boards) answers differently
 * at 0Ah-0Ch and is refused (IMUFUSE_SENSOR_WRONG_IDENTITY).
 */
#ifndef IMUFUSE_DRIVERS_LSM303DLHC_H
#define IMUFUSE_DRIVERS_LSM303DLHC_H

#include <stddef.h>
#include <stdint.h>

#include "bus.h"
#include "st_mems.h"
#include "imufuse/quaternion.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LSM303DLHC_ACCELEROMETER_ADDRESS 0x19u
#define LSM303DLHC_MAGNETOMETER_ADDRESS 0x1Eu

/* Accelerometer output data rate: the ODR[3:0] code of CTRL_REG1_A
 * (datasheet Table 20, normal / high-resolution mode, LPen = 0). */
typedef enum {
    LSM303DLHC_ACCELEROMETER_1_HZ = 1,
    LSM303DLHC_ACCELEROMETER_10_HZ = 2,
    LSM303DLHC_ACCELEROMETER_25_HZ = 3,
    LSM303DLHC_ACCELEROMETER_50_HZ = 4,
    LSM303DLHC_ACCELEROMETER_100_HZ = 5,
    LSM303DLHC_ACCELEROMETER_200_HZ = 6,
    LSM303DLHC_ACCELEROMETER_400_HZ = 7,
    LSM303DLHC_ACCELEROMETER_1344_HZ = 9
} lsm303dlhc_accelerometer_rate;

/* Accelerometer full scale: the FS[1:0] code of CTRL_REG4_A. Sensitivity
 * (datasheet Table 3, 12-bit values): 1, 2, 4 and 12 mg/LSB - note that
 * +-16 g is 12, not 8. */
typedef enum {
    LSM303DLHC_ACCELEROMETER_2_G = 0,
    LSM303DLHC_ACCELEROMETER_4_G = 1,
    LSM303DLHC_ACCELEROMETER_8_G = 2,
    LSM303DLHC_ACCELEROMETER_16_G = 3
} lsm303dlhc_accelerometer_range;

/* Magnetometer output rate: the DO[2:0] code of CRA_REG_M (Table 72). */
typedef enum {
    LSM303DLHC_MAGNETOMETER_0_75_HZ = 0,
    LSM303DLHC_MAGNETOMETER_1_5_HZ = 1,
    LSM303DLHC_MAGNETOMETER_3_HZ = 2,
    LSM303DLHC_MAGNETOMETER_7_5_HZ = 3,
    LSM303DLHC_MAGNETOMETER_15_HZ = 4,
    LSM303DLHC_MAGNETOMETER_30_HZ = 5,
    LSM303DLHC_MAGNETOMETER_75_HZ = 6,
    LSM303DLHC_MAGNETOMETER_220_HZ = 7
} lsm303dlhc_magnetometer_rate;

/* Magnetometer full scale: the GN[2:0] code of CRB_REG_M (Table 75). Gains
 * in LSB/gauss, X and Y / Z (Z is less sensitive): 1100/980, 855/760,
 * 670/600, 450/400, 400/355, 330/295, 230/205. 1 gauss = 100 uT. */
typedef enum {
    LSM303DLHC_MAGNETOMETER_1_3_GAUSS = 1,
    LSM303DLHC_MAGNETOMETER_1_9_GAUSS = 2,
    LSM303DLHC_MAGNETOMETER_2_5_GAUSS = 3,
    LSM303DLHC_MAGNETOMETER_4_0_GAUSS = 4,
    LSM303DLHC_MAGNETOMETER_4_7_GAUSS = 5,
    LSM303DLHC_MAGNETOMETER_5_6_GAUSS = 6,
    LSM303DLHC_MAGNETOMETER_8_1_GAUSS = 7
} lsm303dlhc_magnetometer_range;

typedef struct {
    lsm303dlhc_accelerometer_rate accelerometer_rate;
    lsm303dlhc_accelerometer_range accelerometer_range;
    int high_resolution;     /* HR: 12-bit output (else fewer bits, same scale) */
    int block_data_update;   /* BDU: low and high byte always of one sample */
    int accelerometer_fifo;  /* FIFO in stream mode (read it with the _fifo/_mean calls) */
    uint8_t accelerometer_fifo_watermark; /* FTH, 0..31 */
    lsm303dlhc_magnetometer_rate magnetometer_rate;
    lsm303dlhc_magnetometer_range magnetometer_range;
    int temperature_sensor;  /* TEMP_EN of CRA_REG_M */
    /* Added to the (zero-point-less) temperature reading; 0 = relative degC. */
    imufuse_real temperature_offset_celsius;
} lsm303dlhc_settings;

/* One accelerometer sample. */
typedef struct {
    imufuse_vec3 acceleration; /* m/s^2 */
    int16_t raw[3];            /* OUT_X/Y/Z_A words as read (left-justified) */
} lsm303dlhc_acceleration;

/* One magnetometer sample, already reordered to X, Y, Z. */
typedef struct {
    imufuse_vec3 field; /* microtesla */
    int16_t raw[3];     /* X, Y, Z counts (-2048..2047, -4096 = overflow) */
    int saturated;      /* an axis overflowed: its value is not the field */
} lsm303dlhc_magnetic_field;

/* The driver's state. Fill it with lsm303dlhc_init; treat it as read-only. */
typedef struct {
    st_mems_port accelerometer;
    st_mems_port magnetometer;
    lsm303dlhc_settings settings;
    imufuse_real acceleration_per_count; /* m/s^2 per count of the 16-bit word */
    imufuse_real field_per_count_xy;     /* microtesla per count, X and Y */
    imufuse_real field_per_count_z;      /* microtesla per count, Z */
    /* What init wrote, checked again on every read (a chip reset shows). */
    st_mems_configuration configuration;
    uint8_t mode_register;
    /* The last magnetometer output bytes delivered (see read_magnetic_field). */
    uint8_t last_magnetometer_bytes[6];
    int magnetometer_delivered;
    int initialised;
} lsm303dlhc;

/*
 * Defaults for a robot whose filter loop runs at `loop_rate_hz` (the seed:
 * 100 Hz, a 10 ms timer interrupt; 0 is taken as 100):
 *  - accelerometer: the lowest rate >= 4 x the loop (400 Hz for 100 Hz),
 *    +-4 g, high resolution, BDU, FIFO in stream mode; each tick reads every
 *    new sample and averages them (lsm303dlhc_read_mean_acceleration).
 *    Why not the loop rate or below: the seed read a 50 Hz accelerometer in
 *    a 100 Hz loop. Every other tick then saw the sample it had already used
 *    (the filter applied the same correction twice, and the sample's age
 *    jumped between 0 and 20 ms), and everything the chip passed above
 *    25 Hz (motor vibration) folded down into the band the filter uses.
 *    Even at an equal nominal rate the two clocks drift apart (the chip's
 *    ODR is not locked to the MCU's timer), so ticks would now and then get
 *    a repeated or a skipped sample. A faster rate through the FIFO gives
 *    every tick fresh samples, and their mean is an anti-alias (boxcar)
 *    filter matched to the tick;
 *  - magnetometer: the highest rate not above the loop rate (75 Hz for
 *    100 Hz): it has no FIFO, so a faster rate would only be skipped; the
 *    tick reads it when DRDY says a new sample is there. +-1.9 gauss: the
 *    earth's field is 0.25-0.65 gauss, and a robot's motors and steel add
 *    offsets that +-1.3 gauss (whose Y axis is reported to clip early)
 *    would not hold;
 *  - temperature sensor on, offset 0 (relative degC).
 */
lsm303dlhc_settings lsm303dlhc_default_settings(uint32_t loop_rate_hz);

/* Check the identity, write and verify the configuration, compute the
 * scales. Any failure leaves the device unusable (reads return
 * IMUFUSE_SENSOR_INVALID_ARGUMENT) and returns the cause. */
imufuse_sensor_status lsm303dlhc_init(lsm303dlhc *device, const imufuse_bus *bus,
                                      const lsm303dlhc_settings *settings);

/* The identity check alone (see above); does not change any register. */
imufuse_sensor_status lsm303dlhc_check_identity(const imufuse_bus *bus);

/*
 * The accelerometer's value for this tick.
 *  FIFO off: the newest sample; IMUFUSE_SENSOR_NO_DATA when STATUS_REG_A
 *    has no new one; *overrun (may be NULL) set when a sample was
 *    overwritten unread (ZYXOR).
 *  FIFO on: the mean of every sample that arrived since the last read (the
 *    FIFO is drained; raw[] is the newest sample's words); NO_DATA when the
 *    FIFO was empty; *overrun set when it had filled up (samples lost).
 */
imufuse_sensor_status lsm303dlhc_read_acceleration(lsm303dlhc *device,
                                                   lsm303dlhc_acceleration *sample, int *overrun);

/* Every sample in the FIFO (FIFO on), oldest first, up to `capacity`. */
imufuse_sensor_status lsm303dlhc_read_acceleration_fifo(lsm303dlhc *device,
                                                        lsm303dlhc_acceleration *samples,
                                                        size_t capacity,
                                                        st_mems_fifo_report *report);

/* Drain the FIFO (up to 32 samples) and return their mean: one value per
 * tick. IMUFUSE_SENSOR_NO_DATA when the FIFO was empty. */
imufuse_sensor_status lsm303dlhc_read_mean_acceleration(lsm303dlhc *device,
                                                        imufuse_vec3 *mean_acceleration,
                                                        st_mems_fifo_report *report);

/*
 * The newest magnetometer sample; IMUFUSE_SENSOR_NO_DATA when DRDY is clear,
 * or when the six output bytes are exactly those delivered last time. The
 * second rule is a guard: users report that on some LSM303DLHC parts DRDY in
 * SR_REG_M stays set nearly all the time, which would hand the loop the same
 * sample again on every tick. A genuine new sample equal to the last in all
 * three axes (possible at rest) is then skipped, which costs nothing: the
 * value is the same.
 */
imufuse_sensor_status lsm303dlhc_read_magnetic_field(lsm303dlhc *device,
                                                     lsm303dlhc_magnetic_field *sample);

/* The magnetometer's temperature: offset + counts / 8 degC. The datasheet
 * gives 8 LSB/degC and no zero point, so without a calibrated offset this is
 * a temperature CHANGE, good for drift compensation, not an absolute value.
 * *raw (may be NULL) gets the 12-bit count. Needs temperature_sensor on. */
imufuse_sensor_status lsm303dlhc_read_temperature(lsm303dlhc *device, imufuse_real *celsius,
                                                  int16_t *raw);

/* Rates in Hz of the codes above (0 for an unknown code). */
imufuse_real lsm303dlhc_accelerometer_rate_hz(lsm303dlhc_accelerometer_rate rate);
imufuse_real lsm303dlhc_magnetometer_rate_hz(lsm303dlhc_magnetometer_rate rate);

#ifdef __cplusplus
}
#endif

#endif /* IMUFUSE_DRIVERS_LSM303DLHC_H */
