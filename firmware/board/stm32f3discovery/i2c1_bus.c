/*
 * board/stm32f3discovery/i2c1_bus.c - imufuse_bus over I2C1, polled, with
 * timeouts. Transfers follow RM0316 section 28.4.8 (master mode): CR2 holds
 * the slave address, direction and byte count; START begins, TXIS asks for
 * the next byte, RXNE delivers one, TC ends a transfer without AUTOEND,
 * STOPF reports the STOP. A NACK ends the transfer (the peripheral sends
 * STOP itself); any error or timeout resets the peripheral so that the next
 * transfer starts clean.
 */
#include <stddef.h>

#include "clock.h"
#include "sensor_buses.h"
#include "stm32f303_registers.h"

static void configure_pins(void)
{
    /* PB6, PB7: alternate function 4, open drain, pull-up (the board has
       external pull-ups as well), high speed. */
    RCC->AHBENR |= RCC_AHBENR_IOPB;
    GPIOB->AFR[0] = (GPIOB->AFR[0] & ~((0xFu << 24) | (0xFu << 28))) | (4u << 24) | (4u << 28);
    GPIOB->OTYPER |= BIT(6) | BIT(7);
    GPIOB->PUPDR = (GPIOB->PUPDR & ~((3u << 12) | (3u << 14))) | (GPIO_PULL_UP << 12) | (GPIO_PULL_UP << 14);
    GPIOB->OSPEEDR |= (GPIO_SPEED_HIGH << 12) | (GPIO_SPEED_HIGH << 14);
    GPIOB->MODER = (GPIOB->MODER & ~((3u << 12) | (3u << 14))) | (GPIO_MODE_ALTERNATE << 12) |
                   (GPIO_MODE_ALTERNATE << 14);
}

static void peripheral_reset(void)
{
    /* Clearing PE resets the state machine and the flags (RM0316 28.4.5,
       "software reset"); PE must stay low for 3 APB cycles. */
    I2C1->CR1 &= ~I2C_CR1_PE;
    (void)I2C1->CR1;
    (void)I2C1->CR1;
    (void)I2C1->CR1;
    I2C1->ICR = I2C_ICR_ALL;
    I2C1->CR1 |= I2C_CR1_PE;
}

static void peripheral_init(void)
{
    RCC->APB1ENR |= RCC_APB1ENR_I2C1;
    RCC->APB1RSTR |= RCC_APB1RSTR_I2C1;
    RCC->APB1RSTR &= ~RCC_APB1RSTR_I2C1;
    /* I2C1 keeps its reset clock, the 8 MHz HSI (CFGR3.I2C1SW = 0), which
       the timing value below is for, whatever SYSCLK is. */
    I2C1->CR1 = 0u;
    I2C1->TIMINGR = I2C_TIMING_400KHZ_FROM_8MHZ;
    I2C1->CR1 = I2C_CR1_PE;
}

/* Wait for any of `flags`; NACK and bus errors end the wait early. */
static imufuse_bus_status wait_for(uint32_t flags)
{
    const uint32_t start = clock_microseconds();
    for (;;) {
        const uint32_t isr = I2C1->ISR;
        if (isr & flags) {
            return IMUFUSE_BUS_OK;
        }
        if (isr & I2C_ISR_NACKF) {
            return IMUFUSE_BUS_NACK;
        }
        if (isr & (I2C_ISR_BERR | I2C_ISR_ARLO)) {
            return IMUFUSE_BUS_ERROR;
        }
        if ((uint32_t)(clock_microseconds() - start) > BUS_TIMEOUT_US) {
            return IMUFUSE_BUS_TIMEOUT;
        }
    }
}

/* After a failed transfer: let the automatic STOP go out, or force one,
   then start from a clean peripheral. */
static imufuse_bus_status recover(imufuse_bus_status status)
{
    if (status == IMUFUSE_BUS_NACK && wait_for(I2C_ISR_STOPF) != IMUFUSE_BUS_OK) {
        I2C1->CR2 |= I2C_CR2_STOP;
    }
    peripheral_reset();
    return status;
}

static imufuse_bus_status finish_with_stop(void)
{
    const imufuse_bus_status status = wait_for(I2C_ISR_STOPF);
    if (status != IMUFUSE_BUS_OK) {
        return recover(status);
    }
    I2C1->ICR = I2C_ICR_STOPCF;
    return IMUFUSE_BUS_OK;
}

/* START with the slave address and `count_and_end` (NBYTES, AUTOEND) in
   CR2, then the register address as the first byte; both transfers begin
   so. A peripheral left busy by an earlier failure is reset first. */
static imufuse_bus_status start_with_register(uint8_t device, uint8_t register_address, uint32_t count_and_end)
{
    imufuse_bus_status status;
    if (I2C1->ISR & I2C_ISR_BUSY) {
        peripheral_reset();
    }
    I2C1->CR2 = I2C_CR2_SADD(device) | count_and_end | I2C_CR2_START;
    if ((status = wait_for(I2C_ISR_TXIS)) != IMUFUSE_BUS_OK) {
        return recover(status);
    }
    I2C1->TXDR = register_address;
    return IMUFUSE_BUS_OK;
}

static imufuse_bus_status i2c1_read(void *context, uint8_t device, uint8_t register_address, uint8_t *data,
                                    size_t length)
{
    imufuse_bus_status status;
    size_t i;
    (void)context;
    if (data == NULL || length == 0u || length > 255u) {
        return IMUFUSE_BUS_ERROR;
    }
    /* Address phase: one byte, no STOP, then a repeated START to read. */
    status = start_with_register(device, register_address, I2C_CR2_NBYTES(1u));
    if (status != IMUFUSE_BUS_OK) {
        return status;
    }
    if ((status = wait_for(I2C_ISR_TC)) != IMUFUSE_BUS_OK) {
        return recover(status);
    }
    I2C1->CR2 = I2C_CR2_SADD(device) | I2C_CR2_RD_WRN | I2C_CR2_NBYTES(length) | I2C_CR2_AUTOEND | I2C_CR2_START;
    for (i = 0; i < length; i++) {
        if ((status = wait_for(I2C_ISR_RXNE)) != IMUFUSE_BUS_OK) {
            return recover(status);
        }
        data[i] = (uint8_t)I2C1->RXDR;
    }
    return finish_with_stop();
}

static imufuse_bus_status i2c1_write(void *context, uint8_t device, uint8_t register_address, const uint8_t *data,
                                     size_t length)
{
    imufuse_bus_status status;
    size_t i;
    (void)context;
    if (data == NULL || length == 0u || length > 254u) {
        return IMUFUSE_BUS_ERROR;
    }
    status = start_with_register(device, register_address, I2C_CR2_NBYTES(length + 1u) | I2C_CR2_AUTOEND);
    if (status != IMUFUSE_BUS_OK) {
        return status;
    }
    for (i = 0; i < length; i++) {
        if ((status = wait_for(I2C_ISR_TXIS)) != IMUFUSE_BUS_OK) {
            return recover(status);
        }
        I2C1->TXDR = data[i];
    }
    return finish_with_stop();
}

void i2c1_bus_init(imufuse_bus *bus)
{
    configure_pins();
    peripheral_init();
    bus->read = i2c1_read;
    bus->write = i2c1_write;
    bus->delay_ms = bus_delay_ms;
    bus->context = NULL;
}
