/*
 * app/output_queue.c - see output_queue.h.
 */
#include "output_queue.h"

#include <stddef.h>

void output_queue_init(output_queue *queue)
{
    queue->head = 0;
    queue->tail = 0;
}

uint32_t output_queue_used(const output_queue *queue)
{
    return queue->head - queue->tail;
}

output_record *output_queue_reserve(output_queue *queue)
{
    const uint32_t head = queue->head;
    if (head - queue->tail >= OUTPUT_QUEUE_RECORDS) {
        return NULL;
    }
    return &queue->records[head & (OUTPUT_QUEUE_RECORDS - 1u)];
}

void output_queue_commit(output_queue *queue)
{
    /* Publish only after the slot is filled: the consumer reads head first. */
    __asm__ volatile("" ::: "memory");
    queue->head = queue->head + 1u;
}

const output_record *output_queue_peek(const output_queue *queue)
{
    const uint32_t tail = queue->tail;
    if (tail == queue->head) {
        return NULL;
    }
    return &queue->records[tail & (OUTPUT_QUEUE_RECORDS - 1u)];
}

void output_queue_pop(output_queue *queue)
{
    if (queue->tail != queue->head) {
        __asm__ volatile("" ::: "memory");
        queue->tail = queue->tail + 1u;
    }
}
