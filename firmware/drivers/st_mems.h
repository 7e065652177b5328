/*
 * st_mems.h - what the ST chips on the STM32F3 Discovery have in common.
 *
 * The LSM303DLHC accelerometer and the L3GD20 gyroscope come from one ST
 * family: the same control-register block at 20h-24h, STATUS at 27h, the
 * output registers at 28h-2Dh (16-bit two's complement, low byte first when
 * BLE = 0), and the same 32-level FIFO with FIFO_CTRL at 2Eh and FIFO_SRC at
 * 2Fh. Only the way a multi-byte transfer asks for address auto-increment
 * differs (I2C: bit 7 of the sub-address; SPI: bit 6 of the address byte,
 * with bit 7 = read). This file holds that shared part once:
 *
 *  - st_mems_port: one chip on a bus, with its address flag bits;
 *  - register read / write / write-and-verify through the port;
 *  - the control block CTRL_REG1-5 and FIFO_CTRL written in one safe order,
 *    and the registers every read checks again (st_mems_configuration);
 *  - decoding of little- and big-endian 16-bit words, portably;
 *  - draining the FIFO: FIFO_SRC decoding and reading every stored sample.
 *
 * References: LSM303DLHC datasheet, ST DocID018771 Rev 2; L3GD20 datasheet,
 * ST DocID022116 Rev 2; L3GD20 application note AN4505 (DocID026441).
 * Register NAMES are the authority; the section numbers next to them follow
 * those revisions' layout (section 7 "Register description") as far as we
 * could check, and may be off by one in other revisions (docs/drivers.md).
 */
#ifndef IMUFUSE_DRIVERS_ST_MEMS_H
#define IMUFUSE_DRIVERS_ST_MEMS_H

#include <stddef.h>
#include <stdint.h>

#include "bus.h"
#include "imufuse/quaternion.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Both FIFOs hold 32 samples of X, Y, Z (LSM303DLHC 4.1 / L3GD20 4.2). */
#define ST_MEMS_FIFO_DEPTH 32u

/* Shared register addresses (same in both chips' register maps). */
#define ST_MEMS_REGISTER_CTRL_REG1 0x20u
#define ST_MEMS_REGISTER_CTRL_REG2 0x21u
#define ST_MEMS_REGISTER_CTRL_REG3 0x22u
#define ST_MEMS_REGISTER_CTRL_REG4 0x23u
#define ST_MEMS_REGISTER_CTRL_REG5 0x24u
#define ST_MEMS_REGISTER_STATUS 0x27u
#define ST_MEMS_REGISTER_OUT_X_L 0x28u
#define ST_MEMS_REGISTER_FIFO_CTRL 0x2Eu
#define ST_MEMS_REGISTER_FIFO_SRC 0x2Fu

/* Control bits both chips share (LSM303DLHC 7.1.1/7.1.4/7.1.5; L3GD20
 * 7.2/7.5/7.6): CTRL_REG1 Zen Yen Xen, CTRL_REG4 BDU, CTRL_REG5 FIFO_EN. */
#define ST_MEMS_CTRL_REG1_ALL_AXES 0x07u
#define ST_MEMS_CTRL_REG4_BLOCK_DATA_UPDATE 0x80u
#define ST_MEMS_CTRL_REG5_FIFO_ENABLE 0x40u

/*
 * FIFO_SRC bits (LSM303DLHC 7.1.13 FIFO_SRC_REG_A; L3GD20 7.14 FIFO_SRC_REG):
 *   bit 7 WTM: the FIFO level is at or above the watermark;
 *   bit 6 OVRN: the FIFO is completely filled (32 samples). In stream mode
 *         the next sample overwrites the oldest, so OVRN means samples may
 *         have been lost since the last read;
 *   bit 5 EMPTY: no unread sample;
 *   bits 4-0 FSS: the number of unread samples. Five bits cannot hold 32:
 *         with OVRN set the FIFO holds 32 whatever FSS reads (we do not rely
 *         on FSS then; parts are reported to show 31).
 */
#define ST_MEMS_FIFO_SRC_WATERMARK 0x80u
#define ST_MEMS_FIFO_SRC_OVERRUN 0x40u
#define ST_MEMS_FIFO_SRC_EMPTY 0x20u
#define ST_MEMS_FIFO_SRC_LEVEL_MASK 0x1Fu

/* One chip on a bus and how its address byte asks for read / increment. */
typedef struct {
    imufuse_bus bus;             /* a copy: a port stays valid when copied */
    uint8_t device;              /* I2C address or SPI chip select */
    uint8_t read_flag;           /* OR-ed into the address of a read (SPI: 0x80) */
    uint8_t auto_increment_flag; /* OR-ed in when more than one byte moves */
} st_mems_port;

/*
 * The control registers init writes that every read checks again: a chip
 * that was reset (brown-out) or stopped answering reads back otherwise.
 */
typedef struct {
    uint8_t control4;     /* CTRL_REG4: scale, BDU, byte order */
    uint8_t control5;     /* CTRL_REG5: FIFO_EN among others */
    uint8_t fifo_control; /* FIFO_CTRL: mode and watermark */
} st_mems_configuration;

/* What one drain of the FIFO found. */
typedef struct {
    size_t samples_read; /* samples written to the caller's buffer */
    size_t samples_left; /* samples that did not fit and stay in the FIFO */
    int overrun;         /* FIFO was full: samples before the oldest read may be lost */
    int watermark;       /* the level had reached the watermark */
} st_mems_fifo_report;

/* A bus the drivers can talk through: not NULL, with read and write functions. */
int st_mems_bus_is_usable(const imufuse_bus *bus);

/* The status of a bus call as a driver status (unknown values: bus error). */
imufuse_sensor_status st_mems_status_from_bus(imufuse_bus_status status);

/* Read `length` registers from `first_register` (flags added here). */
imufuse_sensor_status st_mems_read(const st_mems_port *port, uint8_t first_register,
                                   uint8_t *data, size_t length);
imufuse_sensor_status st_mems_write(const st_mems_port *port, uint8_t first_register,
                                    const uint8_t *data, size_t length);
/* Write one register and read it back: IMUFUSE_SENSOR_VERIFY_FAILED if it differs. */
imufuse_sensor_status st_mems_write_verified(const st_mems_port *port, uint8_t register_address,
                                             uint8_t value);

/* Two bytes as a signed 16-bit two's-complement value (no implementation-defined casts). */
int16_t st_mems_int16_from_little_endian(const uint8_t bytes[2]);
int16_t st_mems_int16_from_big_endian(const uint8_t bytes[2]);

/*
 * The drivers' default FIFO watermark: two loop ticks' worth of samples of a
 * chip running at `rate_hz` read by a loop at `loop_hz`, rounded up, 1..31
 * (the WTM / FTH field). A loop of 0 Hz gets 31.
 */
uint8_t st_mems_watermark(uint32_t rate_hz, uint32_t loop_hz);

/* Number of unread samples that a FIFO_SRC value announces (0..32). */
size_t st_mems_fifo_level(uint8_t fifo_source);

/*
 * Read every sample the FIFO holds, up to `capacity`, oldest first, into
 * raw[i][0..2] (X, Y, Z as the chip gives them, little-endian words).
 * First reads FIFO_CTRL and FIFO_SRC in one transfer: a FIFO_CTRL that is
 * not `expected_fifo_control` means the chip was reset or is not answering
 * (IMUFUSE_SENSOR_VERIFY_FAILED, nothing read). Then one 6-byte transfer per
 * sample (each read of OUT_X_L..OUT_Z_H pops one FIFO level); the loop is
 * bounded by the level read and by `capacity`, never by polling. On a bus
 * failure mid-way the report still counts the samples already read.
 */
imufuse_sensor_status st_mems_read_fifo(const st_mems_port *port, uint8_t expected_fifo_control,
                                        int16_t (*raw)[3], size_t capacity,
                                        st_mems_fifo_report *report);

/*
 * The whole FIFO drained (at most 32 samples, bounded by the level read) and
 * averaged without a sample buffer: *mean = sum / count x scale (the
 * driver's units per count), newest = the last sample's words.
 * IMUFUSE_SENSOR_NO_DATA when the FIFO was empty; failures as
 * st_mems_read_fifo.
 */
imufuse_sensor_status st_mems_read_fifo_mean(const st_mems_port *port, uint8_t expected_fifo_control,
                                             imufuse_real scale, imufuse_vec3 *mean,
                                             int16_t newest[3], st_mems_fifo_report *report);

/* raw[axis] x scale: a sample in the driver's units. */
imufuse_vec3 st_mems_scaled(const int16_t raw[3], imufuse_real scale);

/*
 * FIFO off: the newest sample, by one transfer of CTRL_REG4..OUT_Z_H (23h-
 * 2Dh, 11 bytes; the layout both chips share: CTRL_REG4, CTRL_REG5, two
 * chip-specific registers, STATUS, OUT_X_L..OUT_Z_H). CTRL_REG4/5 come
 * along and must equal `expected` (else IMUFUSE_SENSOR_VERIFY_FAILED:
 * a reset chip would be read with the wrong scale). *overrun = ZYXOR;
 * IMUFUSE_SENSOR_NO_DATA when ZYXDA says there is no new sample.
 */
imufuse_sensor_status st_mems_read_newest(const st_mems_port *port,
                                          const st_mems_configuration *expected, int16_t raw[3],
                                          int *overrun);

/*
 * A sensor's value for this tick, in the driver's units (`scale` per count);
 * raw gets the newest sample's words. FIFO on (FIFO_EN in expected->control5):
 * the mean of every sample that arrived since the last read
 * (st_mems_read_fifo_mean), so that for a filter stepped once per tick mean x
 * tick period covers the samples' span with none used twice or skipped;
 * *overrun = the FIFO had filled up. FIFO off: the newest sample
 * (st_mems_read_newest), *overrun = ZYXOR. *overrun may be NULL.
 */
imufuse_sensor_status st_mems_read_per_tick(const st_mems_port *port,
                                            const st_mems_configuration *expected,
                                            imufuse_real scale, imufuse_vec3 *value,
                                            int16_t raw[3], int *overrun);

/*
 * Write and verify the shared control block in the order both chips need,
 * so that no sample is taken with half a configuration: CTRL_REG1 = 07h
 * first (axes on, no output rate: the LSM303DLHC's ODR = 0 and the L3GD20's
 * PD = 0 both mean powered down), CTRL_REG2 = 0 (high-pass filter off),
 * CTRL_REG3 = `control3`, CTRL_REG4, FIFO_CTRL = 0 (bypass mode resets the
 * FIFO), CTRL_REG5, FIFO_CTRL, and CTRL_REG1 = `control1` (the output rate)
 * last. Stops at the first failure and returns it.
 */
imufuse_sensor_status st_mems_configure(const st_mems_port *port, uint8_t control1,
                                        uint8_t control3,
                                        const st_mems_configuration *configuration);

#ifdef __cplusplus
}
#endif

#endif /* IMUFUSE_DRIVERS_ST_MEMS_H */
