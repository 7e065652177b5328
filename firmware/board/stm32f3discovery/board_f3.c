/*
 * board/stm32f3discovery/board_f3.c - board.h on the STM32F3 Discovery.
 *
 * Sensors through the drivers (firmware/drivers/): LSM303DLHC accelerometer
 * + magnetometer on I2C1, L3GD20 gyro (and its temperature) on SPI1. The
 * sample tick is TIM3, time is TIM2 (microseconds) and SysTick
 * (milliseconds), the serial link USART1 (usart1_serial.c), settings the
 * last flash page (flash_settings.c), LEDs PE8..PE15.
 *
 * The sensor axes are reported as the chips give them; the drivers scale
 * to SI units. Gyro and accelerometer run faster than the tick into their
 * FIFOs (the drivers' defaults) and each tick takes the mean of what
 * arrived since the previous one; the magnetometer is read by data-ready.
 */
#include <math.h>
#include <string.h>

#include "board/board.h"
#include "board/cortex_m.h"
#include "clock.h"
#include "drivers/l3gd20.h"
#include "drivers/lsm303dlhc.h"
#include "sensor_buses.h"
#include "stm32f303_registers.h"
#include "usart1_serial.h"

#define PRIORITY_MILLISECONDS 0u
#define PRIORITY_SERIAL 1u
#define PRIORITY_TICK 2u
/* The L3GD20's highest output data rate (datasheet Table 21). */
#define GYRO_MAX_RATE_HZ 760u

static imufuse_bus i2c_bus;
static imufuse_bus spi_bus;
static lsm303dlhc accelerometer_magnetometer;
static l3gd20 gyro;
static int accelerometer_magnetometer_ready;
static int gyro_ready;
static uint32_t health;
static float sample_period;
static uint32_t configured_rate_hz;
/* Ticks until a failed chip is configured again. A chip that stops
   answering costs a bus timeout (a few ms); retrying it on every tick could
   fill the whole tick period, so it is retried twice a second only. */
static uint32_t gyro_retry_ticks;
static uint32_t accelerometer_magnetometer_retry_ticks;
/* The magnetometer delivers at most 220 Hz: above that it is read on every
   n-th tick only, which keeps the I2C time per tick short. */
static uint32_t magnetometer_divider;
static uint32_t tick_count;
static board_sample previous; /* repeated when a sensor has nothing new */
static volatile uint32_t milliseconds;
static void (*tick_callback)(void);

/* ---- time ---- */

void systick_handler(void);
void systick_handler(void)
{
    milliseconds++;
}

uint32_t board_milliseconds(void)
{
    return milliseconds;
}

uint32_t board_microseconds(void)
{
    return clock_microseconds();
}

/* ---- sample tick: TIM3 ---- */

void tim3_handler(void);
void tim3_handler(void)
{
    TIM3->SR = ~TIM_SR_UIF;
    if (tick_callback) {
        tick_callback();
    }
}

int board_tick_start(uint32_t rate_hz, void (*on_tick)(void))
{
    /* TIM3 counts at 2 x PCLK1 = SYSCLK. A 10 kHz count gives every rate
       from 1 Hz (ARR 9999) up; rates that do not divide 10 kHz are rounded
       to the nearest period. */
    const uint32_t count_hz = 10000u;
    uint32_t period;
    if (rate_hz == 0u || rate_hz > GYRO_MAX_RATE_HZ || on_tick == NULL) {
        return -1;
    }
    period = (count_hz + rate_hz / 2u) / rate_hz;
    board_tick_stop();
    tick_callback = on_tick;
    RCC->APB1ENR |= RCC_APB1ENR_TIM3;
    TIM3->PSC = clock_system_hz() / count_hz - 1u;
    TIM3->ARR = period - 1u;
    TIM3->CR1 = TIM_CR1_URS;
    TIM3->EGR = TIM_EGR_UG;
    TIM3->SR = 0u;
    TIM3->DIER = TIM_DIER_UIE;
    TIM3->CR1 = TIM_CR1_URS | TIM_CR1_CEN;
    nvic_enable(IRQ_TIM3, PRIORITY_TICK);
    return 0;
}

void board_tick_stop(void)
{
    TIM3->CR1 = 0u;
    TIM3->DIER = 0u;
    nvic_disable(IRQ_TIM3);
    TIM3->SR = 0u;
}

/* ---- sensors ---- */

static void set_not_a_number(float values[3])
{
    values[0] = NAN;
    values[1] = NAN;
    values[2] = NAN;
}

static int configure_gyro(uint32_t rate_hz)
{
    l3gd20_settings settings = l3gd20_default_settings(rate_hz);
    settings.chip_select = SPI_DEVICE_GYRO;
    return l3gd20_init(&gyro, &spi_bus, &settings) == IMUFUSE_SENSOR_OK;
}

static int configure_accelerometer_magnetometer(uint32_t rate_hz)
{
    lsm303dlhc_settings settings = lsm303dlhc_default_settings(rate_hz);
    return lsm303dlhc_init(&accelerometer_magnetometer, &i2c_bus, &settings) == IMUFUSE_SENSOR_OK;
}

/* Half a second of ticks: the delay before a failed chip is tried again. */
static uint32_t retry_delay_ticks(void)
{
    return configured_rate_hz / 2u + 1u;
}

static void start_sensors(uint32_t rate_hz)
{
    configured_rate_hz = rate_hz;
    accelerometer_magnetometer_ready = configure_accelerometer_magnetometer(rate_hz);
    gyro_ready = configure_gyro(rate_hz);
    gyro_retry_ticks = retry_delay_ticks();
    accelerometer_magnetometer_retry_ticks = retry_delay_ticks();
    magnetometer_divider = (rate_hz + 219u) / 220u;
    tick_count = 0u;
    health = 0u;
    if (!gyro_ready) {
        health |= BOARD_SENSOR_GYRO_FAILED | BOARD_SENSOR_TEMPERATURE_MISSING;
    }
    if (!accelerometer_magnetometer_ready) {
        health |= BOARD_SENSOR_ACCELEROMETER_FAILED | BOARD_SENSOR_MAGNETOMETER_FAILED;
    }
    sample_period = 1.0f / (float)rate_hz;
    set_not_a_number(previous.gyro);
    set_not_a_number(previous.accelerometer);
    set_not_a_number(previous.magnetometer);
    previous.temperature = NAN;
}

/* Count down a failed chip's retry; 1 when it is time to configure it again. */
static int retry_due(uint32_t *ticks)
{
    if (*ticks > 0u) {
        (*ticks)--;
        return 0;
    }
    *ticks = retry_delay_ticks();
    return 1;
}

uint32_t board_sensors_max_rate_hz(void)
{
    return GYRO_MAX_RATE_HZ;
}

uint32_t board_sensors_start(uint32_t rate_hz)
{
    start_sensors(rate_hz);
    return health;
}

/* 1 when the chip is configured, or was configured again just now. */
static int gyro_available(void)
{
    if (!gyro_ready && retry_due(&gyro_retry_ticks)) {
        gyro_ready = configure_gyro(configured_rate_hz);
    }
    return gyro_ready;
}

static int accelerometer_magnetometer_available(void)
{
    if (!accelerometer_magnetometer_ready && retry_due(&accelerometer_magnetometer_retry_ticks)) {
        accelerometer_magnetometer_ready = configure_accelerometer_magnetometer(configured_rate_hz);
    }
    return accelerometer_magnetometer_ready;
}

/* The mean of the gyro samples the FIFO collected since the last tick
   (l3gd20_read with the FIFO on, the drivers' default): the average rate
   over the tick, which is what integrating over dt needs (and a boxcar
   anti-alias filter matched to the tick; drivers/l3gd20.h). NO_DATA when
   nothing arrived; `mean` is written only on success. */
static imufuse_sensor_status read_gyro_mean(float mean[3])
{
    l3gd20_sample sample;
    const imufuse_sensor_status status = l3gd20_read(&gyro, &sample, NULL);
    if (status == IMUFUSE_SENSOR_OK) {
        mean[0] = sample.angular_rate.x;
        mean[1] = sample.angular_rate.y;
        mean[2] = sample.angular_rate.z;
    }
    return status;
}

/* NO_DATA (no new conversion since the last read: the sensor runs slower
   than the tick, as the magnetometer does above 220 Hz) repeats the last
   reading; any other failure gives NaN and the health bit. */
static uint32_t read_gyro(board_sample *sample)
{
    imufuse_real celsius;
    imufuse_sensor_status status;
    int failed;
    if (!gyro_available()) {
        set_not_a_number(sample->gyro);
        sample->temperature = NAN;
        return BOARD_SENSOR_GYRO_FAILED | BOARD_SENSOR_TEMPERATURE_MISSING;
    }
    status = read_gyro_mean(previous.gyro);
    failed = status != IMUFUSE_SENSOR_OK && status != IMUFUSE_SENSOR_NO_DATA;
    if (failed) {
        set_not_a_number(previous.gyro);
    }
    memcpy(sample->gyro, previous.gyro, sizeof sample->gyro);
    sample->temperature = l3gd20_read_temperature(&gyro, &celsius, NULL) == IMUFUSE_SENSOR_OK ? celsius : NAN;
    if (failed) {
        gyro_ready = 0; /* configured again after the retry delay */
        return BOARD_SENSOR_GYRO_FAILED | BOARD_SENSOR_TEMPERATURE_MISSING;
    }
    return isfinite(sample->temperature) ? 0u : BOARD_SENSOR_TEMPERATURE_MISSING;
}

static uint32_t read_accelerometer_magnetometer(board_sample *sample)
{
    imufuse_vec3 acceleration;
    lsm303dlhc_magnetic_field field;
    st_mems_fifo_report report;
    imufuse_sensor_status status;
    uint32_t bits = 0u;
    if (!accelerometer_magnetometer_available()) {
        set_not_a_number(sample->accelerometer);
        set_not_a_number(sample->magnetometer);
        return BOARD_SENSOR_ACCELEROMETER_FAILED | BOARD_SENSOR_MAGNETOMETER_FAILED;
    }
    /* The mean of the FIFO's samples since the last tick (drivers/lsm303dlhc.h). */
    status = lsm303dlhc_read_mean_acceleration(&accelerometer_magnetometer, &acceleration, &report);
    if (status == IMUFUSE_SENSOR_OK) {
        previous.accelerometer[0] = acceleration.x;
        previous.accelerometer[1] = acceleration.y;
        previous.accelerometer[2] = acceleration.z;
    } else if (status != IMUFUSE_SENSOR_NO_DATA) {
        set_not_a_number(previous.accelerometer);
        bits |= BOARD_SENSOR_ACCELEROMETER_FAILED;
    }
    status = (tick_count % magnetometer_divider == 0u)
                 ? lsm303dlhc_read_magnetic_field(&accelerometer_magnetometer, &field)
                 : IMUFUSE_SENSOR_NO_DATA;
    if (status == IMUFUSE_SENSOR_OK && !field.saturated) {
        previous.magnetometer[0] = field.field.x;
        previous.magnetometer[1] = field.field.y;
        previous.magnetometer[2] = field.field.z;
    } else if (status != IMUFUSE_SENSOR_NO_DATA) {
        /* A failed read, or an axis overflowed: this reading is not the field. */
        set_not_a_number(previous.magnetometer);
        bits |= BOARD_SENSOR_MAGNETOMETER_FAILED;
    }
    if (bits & BOARD_SENSOR_ACCELEROMETER_FAILED) {
        accelerometer_magnetometer_ready = 0; /* configured again after the retry delay */
    }
    memcpy(sample->accelerometer, previous.accelerometer, sizeof sample->accelerometer);
    memcpy(sample->magnetometer, previous.magnetometer, sizeof sample->magnetometer);
    return bits;
}

uint32_t board_sensors_read(board_sample *sample)
{
    health = read_gyro(sample) | read_accelerometer_magnetometer(sample);
    sample->dt = sample_period;
    tick_count++;
    return health;
}

uint32_t board_sensor_health(void)
{
    return health;
}

int board_is_simulated(void)
{
    return 0;
}

/* ---- LEDs: PE8..PE15, a compass rose (UM1570 section 6.4) ---- */

/* Clockwise from north: LD3 PE9, LD5 PE10, LD7 PE11, LD9 PE12, LD10 PE13,
   LD8 PE14, LD6 PE15, LD4 PE8. */
static const uint8_t compass_pins[8] = {9, 10, 11, 12, 13, 14, 15, 8};

static void leds_init(void)
{
    uint32_t pin;
    RCC->AHBENR |= RCC_AHBENR_IOPE;
    for (pin = 8u; pin <= 15u; pin++) {
        GPIOE->MODER = (GPIOE->MODER & ~(3u << (2u * pin))) | (GPIO_MODE_OUTPUT << (2u * pin));
    }
    GPIOE->BSRR = 0xFF00u << 16; /* all off */
}

void board_led_show(board_led_state state, uint32_t sample_count)
{
    uint32_t on = 0u;
    uint32_t i;
    switch (state) {
    case BOARD_LED_IDLE: on = BIT(compass_pins[0]); break;
    case BOARD_LED_STREAMING: on = BIT(compass_pins[(sample_count / 25u) % 8u]); break;
    case BOARD_LED_CALIBRATING:
        for (i = 0; i < 8u; i += 2u) {
            on |= BIT(compass_pins[i]);
        }
        break;
    case BOARD_LED_SENSOR_FAULT: on = 0xFF00u; break;
    }
    GPIOE->BSRR = on | ((0xFF00u & ~on) << 16);
}

/* ---- life cycle ---- */

int board_init(void)
{
    clock_init();
    clock_start_microseconds();
    SYSTICK->reload = clock_system_hz() / 1000u - 1u;
    SYSTICK->current = 0u;
    SYSTICK->control = SYSTICK_ENABLE | SYSTICK_INTERRUPT | SYSTICK_PROCESSOR_CLOCK;
    SCB_SYSTICK_PRIORITY = (uint8_t)(PRIORITY_MILLISECONDS << 4);
    leds_init();
    usart1_serial_init(PRIORITY_SERIAL);
    i2c1_bus_init(&i2c_bus);
    spi1_bus_init(&spi_bus);
    start_sensors(100u);
    return (health & (BOARD_SENSOR_GYRO_FAILED | BOARD_SENSOR_ACCELEROMETER_FAILED)) ? -1 : 0;
}

const char *board_name(void)
{
    return "stm32f3discovery";
}

void board_idle(void)
{
    wait_for_interrupt();
}

int board_streams_at_boot(void)
{
    return 1;
}

uint32_t board_interrupts_disable(void)
{
    return interrupts_save_disable();
}

void board_interrupts_restore(uint32_t saved)
{
    interrupts_restore(saved);
}
