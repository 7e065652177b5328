/*
 * app/output_queue.h - the samples the tick interrupt has computed and the
 * main loop has not yet sent.
 *
 * One producer (the sample tick) and one consumer (the main loop), no locks:
 * the same free-running-counter scheme as board/byte_ring.h, one record per
 * slot. The tick fills its record straight into the queue's slot (no copy
 * in the interrupt). A full queue has no slot to give; the caller counts the
 * sample as dropped and the host sees the gap in the sequence numbers.
 */
#ifndef APP_OUTPUT_QUEUE_H
#define APP_OUTPUT_QUEUE_H

#include <stdint.h>

typedef struct {
    uint32_t sequence;      /* counts every sample since start, sent or dropped */
    uint32_t time_us;       /* board_microseconds() at the tick */
    float quaternion[4];    /* w x y z, sensor -> ENU */
    float gyro[3];          /* rad/s, bias removed */
    float accelerometer[3]; /* m/s^2 */
    float magnetometer[3];  /* as read; NaN if none */
    float temperature;      /* deg C; NaN if none */
    float position[3];      /* seed's xweg, yweg (and z): doubly integrated
                               earth-frame linear acceleration, m (drifts, as
                               in the seed) */
    float velocity[3];      /* m/s, ENU */
    uint32_t filter_flags;  /* IMUFUSE_FLAG_* */
    uint32_t sensor_health; /* BOARD_SENSOR_* */
} output_record;

#define OUTPUT_QUEUE_RECORDS 32u /* a power of two */

typedef struct {
    output_record records[OUTPUT_QUEUE_RECORDS];
    volatile uint32_t head;
    volatile uint32_t tail;
} output_queue;

void output_queue_init(output_queue *queue);
/* Producer: the free slot to fill in place, or NULL when the queue is full;
   output_queue_commit() then hands the filled slot to the consumer (call
   it only after a reserve that gave a slot). */
output_record *output_queue_reserve(output_queue *queue);
void output_queue_commit(output_queue *queue);
/* Consumer: the oldest record, or NULL when empty; release it with
   output_queue_pop() once it has been sent. */
const output_record *output_queue_peek(const output_queue *queue);
void output_queue_pop(output_queue *queue);
uint32_t output_queue_used(const output_queue *queue);

#endif /* APP_OUTPUT_QUEUE_H */
