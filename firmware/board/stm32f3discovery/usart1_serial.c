/*
 * board/stm32f3discovery/usart1_serial.c - the serial link: USART1 on PC4
 * (TX) / PC5 (RX), AF7, 8N1, 115200 baud by default (SERIAL_BAUD). On the STM32F3 Discovery rev. D
 * (MB1035D, ST-LINK/V2-B) these pins are the ST-LINK's virtual COM port,
 * so the USB cable is the serial link; on older boards wire a 3.3 V
 * USB-serial adapter to PC4/PC5/GND.
 *
 * Interrupt-driven both ways (RM0316 29.8): TXE asks for the next byte from
 * the transmit queue, and the interrupt is switched off when it is empty;
 * RXNE puts each received byte into the receive queue. The sampling never
 * waits for the link: a full queue refuses new output (board.h).
 */
#include "board/board.h"
#include "board/byte_ring.h"
#include "board/cortex_m.h"
#include "clock.h"
#include "stm32f303_registers.h"
#include "usart1_serial.h"

/* make SERIAL_BAUD=... changes it (docs/firmware.md). */
#ifndef SERIAL_BAUD
#define SERIAL_BAUD 115200u
#endif
#define BAUD_RATE ((uint32_t)(SERIAL_BAUD))
#define TX_QUEUE_BYTES 2048u
#define RX_QUEUE_BYTES 128u

static uint8_t tx_storage[TX_QUEUE_BYTES];
static uint8_t rx_storage[RX_QUEUE_BYTES];
static byte_ring tx_queue;
static byte_ring rx_queue;
static volatile uint32_t rx_overruns;

void usart1_serial_init(uint8_t priority)
{
    byte_ring_init(&tx_queue, tx_storage, TX_QUEUE_BYTES);
    byte_ring_init(&rx_queue, rx_storage, RX_QUEUE_BYTES);
    RCC->AHBENR |= RCC_AHBENR_IOPC;
    RCC->APB2ENR |= RCC_APB2ENR_USART1;
    GPIOC->AFR[0] = (GPIOC->AFR[0] & ~((0xFu << 16) | (0xFu << 20))) | (7u << 16) | (7u << 20);
    GPIOC->PUPDR = (GPIOC->PUPDR & ~(3u << 10)) | (GPIO_PULL_UP << 10); /* RX idles high */
    GPIOC->MODER = (GPIOC->MODER & ~((3u << 8) | (3u << 10))) | (GPIO_MODE_ALTERNATE << 8) |
                   (GPIO_MODE_ALTERNATE << 10);
    /* USART1 is clocked by PCLK2 = SYSCLK (CFGR3.USART1SW = 00); with
       16x oversampling BRR = f / baud (RM0316 29.5.4). */
    USART1->CR1 = 0u;
    USART1->BRR = (clock_system_hz() + BAUD_RATE / 2u) / BAUD_RATE;
    USART1->CR1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
    nvic_enable(IRQ_USART1, priority);
}

void usart1_handler(void);
void usart1_handler(void)
{
    const uint32_t status = USART1->ISR;
    if (status & (USART_ISR_ORE | USART_ISR_FE | USART_ISR_NF)) {
        /* An overrun loses a byte in hardware: count it like a full queue. */
        if (status & USART_ISR_ORE) {
            rx_overruns++;
        }
        USART1->ICR = USART_ICR_ORECF | USART_ICR_FECF | USART_ICR_NCF;
    }
    if (status & USART_ISR_RXNE) {
        const uint8_t byte = (uint8_t)USART1->RDR;
        if (!byte_ring_put(&rx_queue, &byte, 1)) {
            rx_overruns++;
        }
    }
    if ((USART1->CR1 & USART_CR1_TXEIE) && (status & USART_ISR_TXE)) {
        uint8_t byte;
        if (byte_ring_get(&tx_queue, &byte)) {
            USART1->TDR = byte;
        } else {
            USART1->CR1 &= ~USART_CR1_TXEIE;
        }
    }
}

int board_serial_write(const uint8_t *data, size_t length)
{
    uint32_t saved;
    if (!byte_ring_put(&tx_queue, data, length)) {
        return 0;
    }
    /* TXE is set whenever the data register is free: enabling its interrupt
       starts (or continues) the chain. */
    saved = interrupts_save_disable();
    USART1->CR1 |= USART_CR1_TXEIE;
    interrupts_restore(saved);
    return 1;
}

int board_serial_read(uint8_t *byte)
{
    return byte_ring_get(&rx_queue, byte);
}

uint32_t board_serial_receive_overruns(void)
{
    return rx_overruns;
}
