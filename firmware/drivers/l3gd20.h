/*
 * l3gd20.h - driver for the ST L3GD20 three-axis gyroscope (SPI1 of the
 * STM32F3 Discovery), written from its datasheet, ST DocID022116 Rev 2
 * ("the datasheet"; register names are the authority, section numbers refer
 * to that revision), and the application note AN4505.
 *
 * Output: angular rate in rad/s as imufuse_vec3 of imufuse_real (float in the
 * firmware build), the chip's own axes.
 *
 * Typical use, once per 10 ms tick (the seed read the gyro in a 10 ms timer
 * interrupt):
 *     l3gd20 gyro;
 *     l3gd20_settings settings = l3gd20_default_settings(100);
 *     settings.chip_select = BOARD_GYRO_CHIP_SELECT;
 *     if (l3gd20_init(&gyro, &bus, &settings) != IMUFUSE_SENSOR_OK) ...
 *     ...
 *     l3gd20_sample samples[32];
 *     st_mems_fifo_report report;
 *     l3gd20_read_fifo(&gyro, samples, 32, &report);
 *     for each of report.samples_read: integrate with dt = 1 / l3gd20_rate_hz(&gyro)
 *
 * ---- SPI framing (datasheet 5.2) ----
 * The first byte is RW (bit 7: 1 = read), MS (bit 6: 1 = increment the
 * address after each byte; 0 = the same register repeats) and the 6-bit
 * address. The driver builds that byte; the bus sends it as it is (bus.h).
 * SPI mode 3 (clock idles high, data sampled on the rising edge), MSB first,
 * at most 10 MHz.
 *
 * ---- Register map used (datasheet section 6, Table 17) ----
 *   0Fh WHO_AM_I     D4h (7.1)
 *   20h CTRL_REG1    DR[7:6] BW[5:4] PD[3] and the three axis enables [2:0]
 *                    (7.2; DR/BW: Table 21, see l3gd20_rate)
 *   21h CTRL_REG2    high-pass filter mode / cut-off (we write 0) (7.3)
 *   22h CTRL_REG3    interrupt routing; bit 2 I2_WTM = FIFO watermark on
 *                    the INT2/DRDY pin (7.4)
 *   23h CTRL_REG4    BDU[7] BLE[6] FS[5:4] 0 0 0 SIM[0] (7.5)
 *   24h CTRL_REG5    BOOT[7] FIFO_EN[6] -[5] HPen[4] INT1_Sel[3:2]
 *                    Out_Sel[1:0] (7.6)
 *   26h OUT_TEMP     temperature, 8-bit two's complement (7.8)
 *   27h STATUS_REG   ZYXOR[7] .. ZYXDA[3] .. (7.9)
 *   28h-2Dh OUT_X_L .. OUT_Z_H: 16-bit two's complement, low byte first
 *                    (BLE = 0) (7.10-7.12)
 *   2Eh FIFO_CTRL_REG FM[7:5] (000 bypass, 001 FIFO, 010 stream, ...)
 *                    WTM[4:0] (7.13)
 *   2Fh FIFO_SRC_REG WTM OVRN EMPTY FSS[4:0] (7.14; st_mems.h)
 *
 * ---- Filters ----
 * The signal runs ADC -> LPF1 (fixed by the rate) -> HPF -> LPF2 (cut-off
 * chosen by BW) and Out_Sel picks the tap (the datasheet's block diagram of
 * the INT1_Sel / Out_Sel paths and the Out_Sel table of 7.6; AN4505's
 * filter section). The power-on Out_Sel = 00
 * takes the LPF1 output, where the BW bits do nothing; the driver writes
 * Out_Sel = 10 with HPen = 0: LPF1 + LPF2, high-pass off, so that the chosen
 * bandwidth applies. We take it from the block diagram that the FIFO stores
 * the same selected signal; docs/drivers.md lists this as a point to check
 * on the board.
 *
 * ---- WHO_AM_I and the L3GD20H ----
 * D4h is the L3GD20. Its successor L3GD20H answers D7h; for everything this
 * driver touches (CTRL_REG1 DR/BW/PD, CTRL_REG4 FS and BDU, CTRL_REG5
 * FIFO_EN/Out_Sel, STATUS, OUT, FIFO) its registers are laid out the same and
 * the sensitivities are the same (8.75/17.5/70 mdps/digit; it names the
 * lowest range +-245 dps). What differs is the rate table: with its LOW_ODR
 * register (39h) at its reset value 0, DR = 00..11 means 100/200/400/800 Hz,
 * and its BW cut-offs differ. The driver accepts D7h when `accept_l3gd20h`
 * is set (default), records the chip and reports the H's rates from
 * l3gd20_rate_hz so that dt stays right; l3gd20_bandwidth_hz then returns 0
 * (not tabulated here). Any other value (e.g. D3h, the I3G4250D) is refused.
 *
 * ---- OUT_TEMP ----
 * The datasheet (Table 5 / 7.8) gives -1 LSB/degC (the count FALLS as the
 * chip warms) and no zero point; it is meant for temperature changes (drift
 * compensation), not absolute temperature. l3gd20_read_temperature returns
 * temperature_offset_celsius - count; with the default offset 0 that is a
 * relative temperature. An offset must come from a calibration of the board
 * (one ST forum answer suggests 50 degC; unverified, so we do not use it).
 */
#ifndef IMUFUSE_DRIVERS_L3GD20_H
#define IMUFUSE_DRIVERS_L3GD20_H

#include <stddef.h>
#include <stdint.h>

#include "bus.h"
#include "st_mems.h"
#include "imufuse/quaternion.h"

#ifdef __cplusplus
extern "C" {
#endif

#define L3GD20_WHO_AM_I_VALUE 0xD4u
#define L3GD20H_WHO_AM_I_VALUE 0xD7u

/* Output data rate: the DR[1:0] code of CTRL_REG1 (datasheet Table 21).
 * Names are the L3GD20's rates; an L3GD20H runs the same codes at
 * 100/200/400/800 Hz. */
typedef enum {
    L3GD20_RATE_95_HZ = 0,
    L3GD20_RATE_190_HZ = 1,
    L3GD20_RATE_380_HZ = 2,
    L3GD20_RATE_760_HZ = 3
} l3gd20_rate;

/* Full scale: the FS[1:0] code of CTRL_REG4 (datasheet Table 4: sensitivity
 * 8.75, 17.5 and 70 mdps/digit). */
typedef enum {
    L3GD20_RANGE_250_DPS = 0,
    L3GD20_RANGE_500_DPS = 1,
    L3GD20_RANGE_2000_DPS = 2
} l3gd20_range;

typedef enum {
    L3GD20_CHIP_L3GD20 = 0,
    L3GD20_CHIP_L3GD20H = 1
} l3gd20_chip;

typedef struct {
    l3gd20_rate rate;
    /* The BW[1:0] code of CTRL_REG1, 0..3. LPF2 cut-off in Hz (Table 21):
     *   95 Hz:  12.5  25  25  25      380 Hz: 20  25  50  100
     *   190 Hz: 12.5  25  50  70      760 Hz: 30  35  50  100 */
    uint8_t bandwidth;
    l3gd20_range range;
    int block_data_update;   /* BDU: low and high byte always of one sample */
    int fifo;                /* FIFO in stream mode (read it with l3gd20_read_fifo) */
    uint8_t fifo_watermark;  /* WTM, 0..31 */
    int watermark_interrupt; /* route the watermark to INT2 (I2_WTM) */
    int accept_l3gd20h;      /* accept WHO_AM_I = D7h (see above) */
    uint8_t chip_select;     /* passed to the bus as `device` */
    imufuse_real temperature_offset_celsius; /* see OUT_TEMP above */
} l3gd20_settings;

typedef struct {
    imufuse_vec3 angular_rate; /* rad/s */
    int16_t raw[3];            /* OUT_X/Y/Z as read */
} l3gd20_sample;

/* The driver's state. Fill it with l3gd20_init; treat it as read-only. */
typedef struct {
    st_mems_port port;
    l3gd20_settings settings;
    l3gd20_chip chip;
    imufuse_real rate_per_count; /* rad/s per count */
    /* What init wrote, checked again on every read (a chip reset shows). */
    st_mems_configuration configuration;
    int initialised;
} l3gd20;

/*
 * Defaults for a robot whose loop runs at `loop_rate_hz` (0 is taken as 100):
 * 380 Hz (760 Hz for loops above 380 Hz) with a 50 Hz LPF2 cut-off, +-500 dps (a robot turning on the spot
 * passes 250 dps), BDU, FIFO in stream mode with a watermark of two ticks'
 * worth of samples (8 at 100 Hz; it only matters if the interrupt is
 * routed), watermark interrupt off, L3GD20H accepted, offset 0. Every tick
 * reads all samples in the FIFO, so none is repeated or lost however the
 * chip's clock drifts against the MCU's; at 380 Hz the 32-level FIFO covers
 * 84 ms of late ticks before samples are lost (and the overrun flag says so).
 */
l3gd20_settings l3gd20_default_settings(uint32_t loop_rate_hz);

/* Check WHO_AM_I, write and verify the configuration, compute the scale.
 * Any failure leaves the device unusable and returns the cause. */
imufuse_sensor_status l3gd20_init(l3gd20 *device, const imufuse_bus *bus,
                                  const l3gd20_settings *settings);

/*
 * The gyro's value for this tick.
 *  FIFO off: the newest sample; IMUFUSE_SENSOR_NO_DATA when STATUS_REG has
 *    no new one; *overrun (may be NULL) set when one was overwritten unread.
 *  FIFO on: the mean of every sample that arrived since the last read (the
 *    FIFO is drained; raw[] is the newest sample's words): for a filter
 *    stepped once per tick, mean rate x tick period is the rotation over the
 *    tick, with no sample used twice or skipped. NO_DATA when the FIFO was
 *    empty; *overrun set when it had filled up (samples lost).
 * For per-sample integration (dt = 1 / l3gd20_rate_hz) use l3gd20_read_fifo.
 */
imufuse_sensor_status l3gd20_read(l3gd20 *device, l3gd20_sample *sample, int *overrun);

/* Every sample in the FIFO (FIFO on), oldest first, up to `capacity`;
 * report->overrun says the FIFO had filled up, so samples may be lost. */
imufuse_sensor_status l3gd20_read_fifo(l3gd20 *device, l3gd20_sample *samples, size_t capacity,
                                       st_mems_fifo_report *report);

/* offset - OUT_TEMP in degC (see above); *raw (may be NULL) gets OUT_TEMP. */
imufuse_sensor_status l3gd20_read_temperature(l3gd20 *device, imufuse_real *celsius, int8_t *raw);

/* The output data rate in Hz of the chip found (L3GD20 or L3GD20H). */
imufuse_real l3gd20_rate_hz(const l3gd20 *device);
/* The LPF2 cut-off in Hz (L3GD20 Table 21), 0 for an L3GD20H. */
imufuse_real l3gd20_bandwidth_hz(const l3gd20 *device);

#ifdef __cplusplus
}
#endif

#endif /* IMUFUSE_DRIVERS_L3GD20_H */
