/*
 * app/app_internal.h - the application's state, shared by app.c (life
 * cycle, sample tick, main loop), app_commands.c and app_output.c.
 *
 * The tick interrupt writes only the queue, the counters marked (tick) and
 * the filter; the main loop changes the filter only with interrupts masked.
 */
#ifndef APP_APP_INTERNAL_H
#define APP_APP_INTERNAL_H

#include <stdint.h>

#include "filter_runner.h"
#include "gyro_calibration.h"
#include "imufuse/dead_reckoning.h"
#include "output_queue.h"
#include "protocol/protocol.h"
#include "settings.h"

/* Binary frames sent for each sample: RAW_SAMPLE and ORIENTATION, plus a
   POSITION frame every POSITION_FRAME_INTERVAL samples. */
#define POSITION_FRAME_INTERVAL 10u

typedef struct {
    app_settings settings;
    filter_runner runner;
    output_queue queue;
    gyro_calibration calibration;
    protocol_decoder decoder;
    protocol_line_reader line_reader;

    volatile int streaming;
    volatile int calibrating;
    volatile int end_of_data;           /* (tick) the replay ran out */
    volatile uint32_t samples;          /* (tick) since start */
    volatile uint32_t dropped_samples;  /* (tick) not queued: queue full */
    volatile uint32_t last_health;      /* (tick) BOARD_SENSOR_* */
    imufuse_dead_reckoning dead_reckoning; /* (tick) the seed's position and velocity */

    uint16_t frame_sequence;    /* next binary frame's number */
    uint32_t next_sample_to_send; /* a later sample number means drops */
    int binary_started;         /* the extra leading 0x00 was sent since text mode */
    int settings_unsaved;
    int settings_from_flash;
    int sensors_ok_at_boot;
    /* The calibrate command waiting for its final reply. */
    int calibration_reply_binary;
    uint16_t calibration_command_sequence;
} app_state;

extern app_state app;

/* app.c */
int app_start_streaming(void);
void app_stop_streaming(void);
/* Calibration shares the sample tick: start it unless streaming runs it. */
int app_start_calibration_tick(void);
void app_reset_filter(void);
uint32_t app_health_bits(void);

/* app_output.c */
/* Send the queued samples that fit in the serial queue. */
void app_output_drain(void);
/* A reply to a command, in binary (a COMMAND_REPLY frame) or as a text line. */
void app_output_reply(int binary, uint16_t command_sequence, uint8_t command, uint8_t result,
                      const char *text);
/* The status, as a STATUS frame or as a text reply line. A STATUS frame
   carries no command's sequence number: a binary status command's
   COMMAND_REPLY (sent by the caller) does. */
void app_output_status(int binary);
void app_output_text(const char *line);
void app_fill_status(protocol_status *status);

/* app_commands.c */
/* Execute one command and reply in the form it came in. */
void app_execute_command(const protocol_command *command, int binary, uint16_t command_sequence);
/* Send the calibration's final reply once it has finished. */
void app_finish_calibration(void);

#endif /* APP_APP_INTERNAL_H */
