/*
 * app/app_commands.c - what each command of the serial link does
 * (protocol_command_id, firmware/protocol/protocol.h).
 */
#include <string.h>

#include "app.h"
#include "app_internal.h"
#include "board/board.h"
#include "text_builder.h"

typedef struct {
    int binary;
    uint16_t sequence;
    uint8_t command;
} reply_to;

static void reply(const reply_to *to, protocol_result result, const char *text)
{
    app_output_reply(to->binary, to->sequence, to->command, (uint8_t)result, text);
}

/* Change the filter (and gain) with the tick masked, so that the interrupt
   never sees a half-initialised filter. */
static int switch_filter(filter_kind kind, float gain)
{
    const uint32_t saved = board_interrupts_disable();
    const int result = filter_runner_init(&app.runner, kind, gain);
    board_interrupts_restore(saved);
    if (result == 0) {
        app.settings.filter = (uint8_t)kind;
        app.settings.gain = filter_runner_gain(&app.runner);
        app.settings_unsaved = 1;
    }
    return result;
}

static void command_filter(const reply_to *to, uint8_t filter)
{
    if (filter >= FILTER_KIND_COUNT) {
        reply(to, PROTOCOL_RESULT_BAD_ARGUMENT, "unknown filter");
    } else if (switch_filter((filter_kind)filter, -1.0f) != 0) {
        reply(to, PROTOCOL_RESULT_FAILED, "filter refused its default settings");
    } else {
        reply(to, PROTOCOL_RESULT_OK, filter_kind_name((filter_kind)filter));
    }
}

static void command_gain(const reply_to *to, float gain)
{
    if (!(gain >= 0.0f) || switch_filter(app.runner.kind, gain) != 0) {
        reply(to, PROTOCOL_RESULT_BAD_ARGUMENT, "gain out of range for this filter");
    } else {
        reply(to, PROTOCOL_RESULT_OK, NULL);
    }
}

static void command_rate(const reply_to *to, uint16_t rate_hz)
{
    const uint16_t previous = app.settings.rate_hz;
    if (rate_hz == 0u || rate_hz > board_sensors_max_rate_hz()) {
        reply(to, PROTOCOL_RESULT_BAD_ARGUMENT, "rate must be 1 .. the gyro's rate");
        return;
    }
    if (app.calibrating) {
        reply(to, PROTOCOL_RESULT_BUSY, "calibrating");
        return;
    }
    app.settings.rate_hz = rate_hz;
    if (app.streaming) {
        /* Restart the tick (and reconfigure the sensors) at the new rate. */
        app_stop_streaming();
        if (app_start_streaming() != 0) {
            app.settings.rate_hz = previous;
            (void)app_start_streaming();
            reply(to, PROTOCOL_RESULT_FAILED, "the timer cannot make this rate");
            return;
        }
    }
    app.settings_unsaved = 1;
    reply(to, PROTOCOL_RESULT_OK, NULL);
}

static void command_format(const reply_to *to, uint8_t format)
{
    if (format > PROTOCOL_FORMAT_BINARY) {
        reply(to, PROTOCOL_RESULT_BAD_ARGUMENT, "unknown format");
        return;
    }
    if (format == PROTOCOL_FORMAT_BINARY && app.settings.format != PROTOCOL_FORMAT_BINARY) {
        /* Text went out since the last frame: start the binary stream with
           a fresh delimiter again, so that the host's decoder drops the text
           rather than the first frame. */
        app.binary_started = 0;
    }
    app.settings.format = format;
    app.settings_unsaved = 1;
    /* The reply already speaks the new format. */
    app_output_reply(format == PROTOCOL_FORMAT_BINARY, to->sequence, to->command, PROTOCOL_RESULT_OK,
                     protocol_format_name(format));
    if (format == PROTOCOL_FORMAT_TEXT && app.streaming) {
        app_output_text(PROTOCOL_TEXT_HEADER);
    }
}

static void command_start(const reply_to *to)
{
    if (app.calibrating) {
        reply(to, PROTOCOL_RESULT_BUSY, "calibrating");
        return;
    }
    if (app.streaming) {
        reply(to, PROTOCOL_RESULT_OK, "already streaming");
        return;
    }
    if (app_start_streaming() != 0) {
        reply(to, PROTOCOL_RESULT_FAILED, "the sample timer did not start");
        return;
    }
    reply(to, PROTOCOL_RESULT_OK, NULL);
    if (app.settings.format == PROTOCOL_FORMAT_TEXT) {
        app_output_text(PROTOCOL_TEXT_HEADER);
    }
}

static void command_stop(const reply_to *to)
{
    app_stop_streaming();
    reply(to, PROTOCOL_RESULT_OK, NULL);
}

static void command_calibrate(const reply_to *to, uint16_t duration_ms)
{
    const uint32_t milliseconds = duration_ms ? duration_ms : PROTOCOL_CALIBRATE_DEFAULT_MS;
    if (app.calibrating) {
        reply(to, PROTOCOL_RESULT_BUSY, "already calibrating");
        return;
    }
    if (gyro_calibration_start(&app.calibration, (float)milliseconds / 1000.0f, app.settings.rate_hz) != 0) {
        reply(to, PROTOCOL_RESULT_BAD_ARGUMENT, "duration too short for the sample rate");
        return;
    }
    app.calibration_reply_binary = to->binary;
    app.calibration_command_sequence = to->sequence;
    app.calibrating = 1;
    if (app_start_calibration_tick() != 0) {
        app.calibrating = 0;
        reply(to, PROTOCOL_RESULT_FAILED, "the sample timer did not start");
        return;
    }
    reply(to, PROTOCOL_RESULT_IN_PROGRESS, "hold the board still");
}

void app_finish_calibration(void)
{
    const reply_to to = {app.calibration_reply_binary, app.calibration_command_sequence,
                         PROTOCOL_COMMAND_CALIBRATE};
    char buffer[120];
    text_builder text;
    const gyro_calibration *c = &app.calibration;
    app.calibrating = 0;
    if (!app.streaming) {
        board_tick_stop();
    }
    if (c->state == CALIBRATION_DONE) {
        int i;
        for (i = 0; i < 3; i++) {
            app.settings.gyro_bias[i] = c->bias[i];
        }
        app.settings.gyro_bias_calibrated = 1;
        app.settings_unsaved = 1;
        app_reset_filter();
        text_builder_init(&text, buffer, sizeof buffer);
        text_append(&text, "bias");
        for (i = 0; i < 3; i++) {
            text_append(&text, " ");
            text_append_fixed(&text, c->bias[i], 5);
        }
        text_append(&text, " rad/s deviation ");
        text_append_fixed(&text, c->spread, 5);
        text_append(&text, " gravity ");
        text_append_fixed(&text, c->gravity_norm, 3);
        reply(&to, PROTOCOL_RESULT_OK, buffer);
    } else {
        text_builder_init(&text, buffer, sizeof buffer);
        text_append(&text, calibration_state_name(c->state));
        text_append(&text, ": bias unchanged");
        reply(&to, PROTOCOL_RESULT_FAILED, buffer);
    }
}

static void command_save(const reply_to *to)
{
    int result;
    settings_seal(&app.settings);
    result = board_settings_save(&app.settings, sizeof app.settings);
    if (result == BOARD_SETTINGS_OK) {
        app.settings_unsaved = 0;
        reply(to, PROTOCOL_RESULT_OK, "saved to flash");
    } else if (result == BOARD_SETTINGS_UNSUPPORTED) {
        reply(to, PROTOCOL_RESULT_UNSUPPORTED, "this board has no settings storage: nothing saved");
    } else {
        reply(to, PROTOCOL_RESULT_FAILED, "flash erase/program/verify failed");
    }
}

static void command_help(const reply_to *to)
{
    reply(to, PROTOCOL_RESULT_OK,
          "filter classic|complementary|madgwick|mahony, gain G, rate HZ, format text|binary, "
          "start, stop, calibrate [S], save, status, reset, help");
}

void app_execute_command(const protocol_command *command, int binary, uint16_t command_sequence)
{
    const reply_to to = {binary, command_sequence, command->id};
    switch (command->id) {
    case PROTOCOL_COMMAND_FILTER: command_filter(&to, command->filter); break;
    case PROTOCOL_COMMAND_GAIN: command_gain(&to, command->gain); break;
    case PROTOCOL_COMMAND_RATE: command_rate(&to, command->rate_hz); break;
    case PROTOCOL_COMMAND_FORMAT: command_format(&to, command->format); break;
    case PROTOCOL_COMMAND_START: command_start(&to); break;
    case PROTOCOL_COMMAND_STOP: command_stop(&to); break;
    case PROTOCOL_COMMAND_CALIBRATE: command_calibrate(&to, command->duration_ms); break;
    case PROTOCOL_COMMAND_SAVE: command_save(&to); break;
    case PROTOCOL_COMMAND_STATUS:
        app_output_status(binary);
        if (binary) {
            reply(&to, PROTOCOL_RESULT_OK, NULL);
        }
        break;
    case PROTOCOL_COMMAND_RESET:
        app_reset_filter();
        reply(&to, PROTOCOL_RESULT_OK, NULL);
        break;
    case PROTOCOL_COMMAND_HELP: command_help(&to); break;
    default: reply(&to, PROTOCOL_RESULT_UNKNOWN_COMMAND, NULL); break;
    }
}
