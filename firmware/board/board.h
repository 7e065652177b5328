/*
 * board/board.h - what the application needs from a board, and nothing more.
 *
 * Two implementations:
 *   board/stm32f3discovery/  the STM32F3 Discovery (STM32F303VC at 72 MHz):
 *                            LSM303DLHC on I2C1, L3GD20 on SPI1, USART1,
 *                            LEDs PE8..PE15, settings in the last flash page;
 *   board/qemu_mps2/         QEMU's mps2-an386 (Cortex-M4F): the "sensors"
 *                            replay a recording read from the host over ARM
 *                            semihosting, the serial link is CMSDK UART0,
 *                            settings are not stored.
 *
 * Threading: board_sensors_read() is called from the sample tick (interrupt)
 * only; everything else from the main loop. The serial functions never
 * block: output is queued and sent by the UART interrupt.
 */
#ifndef BOARD_BOARD_H
#define BOARD_BOARD_H

#include <stddef.h>
#include <stdint.h>

/* ---- identity and life cycle ---- */

/* Clocks, pins, UART, LEDs, sensors. Returns 0, or -1 when a sensor did not
   come up (the board still runs; board_sensor_health() tells which). */
int board_init(void);
/* A short constant name: "stm32f3discovery" or "qemu-mps2-an386". */
const char *board_name(void);
/* Sleep until the next interrupt. */
void board_idle(void);
/* Whether the application streams from power-up (the seed did, on the F3)
   or waits for a start command (QEMU, where the test drives it). */
int board_streams_at_boot(void);
/* Mask / unmask interrupts around a short critical section (PRIMASK). */
uint32_t board_interrupts_disable(void);
void board_interrupts_restore(uint32_t saved);

/* ---- sensors ---- */

/* One sample in SI units (docs/conventions.md), sensor frame of the board. */
typedef struct {
    float gyro[3];          /* rad/s */
    float accelerometer[3]; /* m/s^2 */
    float magnetometer[3];  /* any unit (uT on both boards); NaN if none */
    float temperature;      /* deg C; NaN if none */
    float dt;               /* s since the previous sample */
} board_sample;

/* Health bits: a set bit means that sensor failed on its last access. */
enum {
    BOARD_SENSOR_GYRO_FAILED = 1u << 0,
    BOARD_SENSOR_ACCELEROMETER_FAILED = 1u << 1,
    BOARD_SENSOR_MAGNETOMETER_FAILED = 1u << 2,
    /* The replay has no more samples (QEMU board only). */
    BOARD_SENSOR_END_OF_DATA = 1u << 3,
    /* No temperature reading (the field is NaN); not a failure. */
    BOARD_SENSOR_TEMPERATURE_MISSING = 1u << 4
};

/* 1 when the samples are not from real sensors (the QEMU replay). */
int board_is_simulated(void);

/* Highest sample rate the sensors deliver new data at, Hz. */
uint32_t board_sensors_max_rate_hz(void);
/* (Re)configure the sensors for `rate_hz`; the replay starts over from its
   first sample. Returns the health bits (0 = all fine). */
uint32_t board_sensors_start(uint32_t rate_hz);
/* Read one sample; returns the health bits. A failed sensor's fields are
   NaN, so the filters' bad-input policy takes over (never stale data). */
uint32_t board_sensors_read(board_sample *sample);
/* The health bits of the last start/read. */
uint32_t board_sensor_health(void);

/* ---- the sample tick ---- */

/* Call `on_tick` from a timer interrupt `rate_hz` times per second.
   Returns 0, or -1 when the rate cannot be made. */
int board_tick_start(uint32_t rate_hz, void (*on_tick)(void));
void board_tick_stop(void);

/* ---- serial link ---- */

/* Queue all `length` bytes for sending, or none (returns 0) when the queue
   has no room: a frame is never cut. Never waits. */
int board_serial_write(const uint8_t *data, size_t length);
/* 1 and the next received byte, or 0 when none is waiting. */
int board_serial_read(uint8_t *byte);
/* Received bytes lost because the receive queue was full. */
uint32_t board_serial_receive_overruns(void);

/* ---- time ---- */

/* Milliseconds since board_init(), wrapping. */
uint32_t board_milliseconds(void);
/* Microseconds since board_init(), wrapping after 71.6 minutes. */
uint32_t board_microseconds(void);

/* ---- LEDs ---- */

/* What the LEDs show (the F3 has eight, PE8..PE15, a compass rose). */
typedef enum {
    BOARD_LED_IDLE,        /* one LED: powered, not streaming */
    BOARD_LED_STREAMING,   /* a LED turning with the sample count */
    BOARD_LED_CALIBRATING, /* every other LED */
    BOARD_LED_SENSOR_FAULT /* all LEDs */
} board_led_state;

void board_led_show(board_led_state state, uint32_t sample_count);

/* ---- settings storage ---- */

enum {
    BOARD_SETTINGS_OK = 0,
    BOARD_SETTINGS_NONE = -1,        /* nothing (valid) stored */
    BOARD_SETTINGS_UNSUPPORTED = -2, /* this board has no storage (QEMU) */
    BOARD_SETTINGS_FAILED = -3       /* erase/program/verify error */
};

/* Load `size` bytes saved earlier; BOARD_SETTINGS_* . */
int board_settings_load(void *data, size_t size);
/* Store `size` bytes (<= 1 KiB) so that they survive a reset. */
int board_settings_save(const void *data, size_t size);

#endif /* BOARD_BOARD_H */
