/*
 * app/app.c - life cycle, the sample tick and the main loop (see app.h).
 */
#include "app.h"

#include <stddef.h>
#include <string.h>

#include "app_internal.h"
#include "board/board.h"
#include "text_builder.h"

app_state app;

/* ---- the sample tick (interrupt) ---- */

static void subtract_bias(float gyro[3], const float bias[3])
{
    gyro[0] -= bias[0];
    gyro[1] -= bias[1];
    gyro[2] -= bias[2];
}

static void fill_record(output_record *record, const board_sample *sample, const imufuse_attitude *attitude,
                        uint32_t filter_flags, uint32_t health)
{
    record->sequence = app.samples;
    record->time_us = board_microseconds();
    record->quaternion[0] = attitude->quaternion.w;
    record->quaternion[1] = attitude->quaternion.x;
    record->quaternion[2] = attitude->quaternion.y;
    record->quaternion[3] = attitude->quaternion.z;
    memcpy(record->gyro, sample->gyro, sizeof record->gyro);
    memcpy(record->accelerometer, sample->accelerometer, sizeof record->accelerometer);
    memcpy(record->magnetometer, sample->magnetometer, sizeof record->magnetometer);
    record->temperature = sample->temperature;
    record->position[0] = app.dead_reckoning.position.x;
    record->position[1] = app.dead_reckoning.position.y;
    record->position[2] = app.dead_reckoning.position.z;
    record->velocity[0] = app.dead_reckoning.velocity.x;
    record->velocity[1] = app.dead_reckoning.velocity.y;
    record->velocity[2] = app.dead_reckoning.velocity.z;
    record->filter_flags = filter_flags;
    record->sensor_health = health;
}

static void filter_and_queue(board_sample *sample, uint32_t health)
{
    const float *magnetometer = (health & BOARD_SENSOR_MAGNETOMETER_FAILED) ? NULL : sample->magnetometer;
    const imufuse_vec3 accelerometer = {sample->accelerometer[0], sample->accelerometer[1],
                                        sample->accelerometer[2]};
    const imufuse_attitude *attitude;
    output_record *record;
    uint32_t filter_flags;

    subtract_bias(sample->gyro, app.settings.gyro_bias);
    filter_flags =
        filter_runner_update(&app.runner, sample->gyro, sample->accelerometer, magnetometer, sample->dt);
    attitude = filter_runner_output(&app.runner);
    /* The seed's position: the core's dead reckoning (imufuse/dead_reckoning.h:
       earth-frame linear acceleration integrated twice, trapezoidal, nothing
       integrated over a gap). It drifts within seconds; it is kept because
       the seed's text line carries it. */
    (void)imufuse_dead_reckoning_update(&app.dead_reckoning, attitude->quaternion, accelerometer, sample->dt);

    /* The record is written into the queue's slot itself: no copy, and no
       record at all for a sample the full queue drops. */
    record = output_queue_reserve(&app.queue);
    if (record == NULL) {
        app.dropped_samples++;
    } else {
        fill_record(record, sample, attitude, filter_flags, health);
        output_queue_commit(&app.queue);
    }
    app.samples++;
}

static void on_sample_tick(void)
{
    board_sample sample;
    const uint32_t health = board_sensors_read(&sample);
    app.last_health = health;
    if (health & BOARD_SENSOR_END_OF_DATA) {
        /* The replay is over: stop here rather than feed NaN forever. */
        board_tick_stop();
        app.end_of_data = 1;
        if (app.calibrating) {
            app.calibration.state = CALIBRATION_NO_DATA;
        }
        return;
    }
    if (app.calibrating) {
        gyro_calibration_add(&app.calibration, sample.gyro, sample.accelerometer);
        return;
    }
    if (app.streaming) {
        filter_and_queue(&sample, health);
    }
}

/* ---- start / stop ---- */

void app_reset_filter(void)
{
    const uint32_t saved = board_interrupts_disable();
    filter_runner_reset(&app.runner);
    imufuse_dead_reckoning_reset(&app.dead_reckoning);
    board_interrupts_restore(saved);
}

/* Start the tick if streaming or calibrating needs it: the sensors (and the
   replay) start over. */
static int start_tick(void)
{
    app.end_of_data = 0;
    app.last_health = board_sensors_start(app.settings.rate_hz);
    return board_tick_start(app.settings.rate_hz, on_sample_tick);
}

int app_start_streaming(void)
{
    if (app.streaming) {
        return 0;
    }
    app_reset_filter();
    /* The tick is not queueing now: drop what a previous run left. */
    output_queue_init(&app.queue);
    app.samples = 0;
    app.next_sample_to_send = 0;
    /* Streaming before the tick starts: its first sample must not be read
       and thrown away. */
    app.streaming = 1;
    if (!app.calibrating && start_tick() != 0) {
        app.streaming = 0;
        return -1;
    }
    return 0;
}

void app_stop_streaming(void)
{
    app.streaming = 0;
    if (!app.calibrating) {
        board_tick_stop();
    }
}

int app_start_calibration_tick(void)
{
    if (app.streaming) {
        return 0;
    }
    return start_tick();
}

uint32_t app_health_bits(void)
{
    const uint32_t health = app.last_health;
    uint32_t bits = 0;
    if (!(health & BOARD_SENSOR_GYRO_FAILED)) {
        bits |= PROTOCOL_HEALTH_GYRO_OK;
    }
    if (!(health & BOARD_SENSOR_ACCELEROMETER_FAILED)) {
        bits |= PROTOCOL_HEALTH_ACCELEROMETER_OK;
    }
    if (!(health & BOARD_SENSOR_MAGNETOMETER_FAILED)) {
        bits |= PROTOCOL_HEALTH_MAGNETOMETER_OK;
    }
    if (!(health & BOARD_SENSOR_GYRO_FAILED) && !(health & BOARD_SENSOR_TEMPERATURE_MISSING)) {
        bits |= PROTOCOL_HEALTH_TEMPERATURE_OK;
    }
    if (app.settings.gyro_bias_calibrated) {
        bits |= PROTOCOL_HEALTH_GYRO_BIAS_CALIBRATED;
    }
    if (app.settings_from_flash) {
        bits |= PROTOCOL_HEALTH_SETTINGS_FROM_FLASH;
    }
    if (board_is_simulated()) {
        bits |= PROTOCOL_HEALTH_SIMULATED;
    }
    return bits;
}

/* ---- life cycle ---- */

static void load_settings(void)
{
    app_settings stored;
    app.settings_from_flash = 0;
    settings_defaults(&app.settings);
    if (board_settings_load(&stored, sizeof stored) == BOARD_SETTINGS_OK &&
        settings_valid(&stored, board_sensors_max_rate_hz())) {
        app.settings = stored;
        app.settings_from_flash = 1;
    }
    if (filter_runner_init(&app.runner, (filter_kind)app.settings.filter, app.settings.gain) != 0) {
        /* A gain that passed settings_valid but not the filter: defaults. */
        settings_defaults(&app.settings);
        app.settings_from_flash = 0;
        (void)filter_runner_init(&app.runner, (filter_kind)app.settings.filter, app.settings.gain);
    }
}

static void greet(void)
{
    char buffer[96];
    text_builder text;
    text_builder_init(&text, buffer, sizeof buffer);
    text_append(&text, "# imufuse firmware on ");
    text_append(&text, board_name());
    if (!app.sensors_ok_at_boot) {
        text_append(&text, " (sensor fault, see status)");
    }
    text_append(&text, "; type help\r\n");
    app_output_text(buffer);
}

void app_init(int board_status)
{
    imufuse_dead_reckoning_settings dead_reckoning_settings;
    memset(&app, 0, sizeof app);
    output_queue_init(&app.queue);
    protocol_decoder_init(&app.decoder);
    protocol_line_reader_init(&app.line_reader);
    app.sensors_ok_at_boot = board_status == 0;
    app.last_health = board_sensor_health();
    app.calibration.state = CALIBRATION_IDLE;
    /* The default settings: standard gravity, and no integration over a gap
       longer than 1 s. */
    imufuse_dead_reckoning_default_settings(&dead_reckoning_settings);
    (void)imufuse_dead_reckoning_init(&app.dead_reckoning, &dead_reckoning_settings);
    load_settings();
    if (app.settings.format == PROTOCOL_FORMAT_TEXT) {
        greet();
    }
    if (board_streams_at_boot()) {
        if (app.settings.format == PROTOCOL_FORMAT_TEXT) {
            app_output_text(PROTOCOL_TEXT_HEADER);
        }
        (void)app_start_streaming();
    }
}

/* ---- the main loop ---- */

static void handle_received_byte(uint8_t byte)
{
    protocol_frame frame;
    protocol_command command;
    /* Every byte goes to both readers: a text line ends at CR/LF, a binary
       frame at 0x00, and each reader drops what is not its own. */
    if (protocol_decoder_feed(&app.decoder, byte, &frame) == PROTOCOL_DECODE_FRAME &&
        frame.type == PROTOCOL_FRAME_COMMAND) {
        const protocol_result result = protocol_read_command(&frame, &command);
        if (result == PROTOCOL_RESULT_OK) {
            app_execute_command(&command, 1, frame.sequence);
        } else {
            app_output_reply(1, frame.sequence, command.id, (uint8_t)result, NULL);
        }
    }
    if (protocol_line_reader_feed(&app.line_reader, byte) == PROTOCOL_LINE_READY) {
        const protocol_result result =
            protocol_parse_text_command(app.line_reader.line, app.line_reader.length, &command);
        if (result != PROTOCOL_RESULT_OK) {
            app_output_reply(app.settings.format == PROTOCOL_FORMAT_BINARY, 0, command.id, (uint8_t)result,
                             app.line_reader.line);
        } else if (command.id != PROTOCOL_COMMAND_NONE) {
            app_execute_command(&command, app.settings.format == PROTOCOL_FORMAT_BINARY, 0);
        }
    }
}

static void show_leds(void)
{
    board_led_state state = BOARD_LED_IDLE;
    if (app.last_health & (BOARD_SENSOR_GYRO_FAILED | BOARD_SENSOR_ACCELEROMETER_FAILED)) {
        state = BOARD_LED_SENSOR_FAULT;
    } else if (app.calibrating) {
        state = BOARD_LED_CALIBRATING;
    } else if (app.streaming) {
        state = BOARD_LED_STREAMING;
    }
    board_led_show(state, app.samples);
}

void app_poll(void)
{
    uint8_t byte;
    int budget = 64; /* bytes per pass, so that output keeps flowing */
    while (budget-- > 0 && board_serial_read(&byte)) {
        handle_received_byte(byte);
    }
    app_output_drain();
    if (app.calibrating && app.calibration.state != CALIBRATION_RUNNING) {
        app_finish_calibration();
    }
    if (app.end_of_data && output_queue_peek(&app.queue) == NULL) {
        /* Everything queued went out: tell the host that the replay ended. */
        app.end_of_data = 0;
        app.streaming = 0;
        app_output_status(app.settings.format == PROTOCOL_FORMAT_BINARY);
    }
    show_leds();
}
