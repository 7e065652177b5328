/*
 * app/app_output.c - what goes out over the serial link: the queued samples
 * (text lines or binary frames), command replies and the status.
 */
#include <math.h>
#include <string.h>

#include "app.h"
#include "app_internal.h"
#include "board/board.h"
#include "imufuse/quaternion.h"

#define RADIANS_TO_DEGREES 57.29577951308232f
/* A reply waits at most this long for room in the serial queue. */
#define REPLY_WAIT_MS 200u

static uint8_t wire[3u * PROTOCOL_MAX_WIRE_SIZE];

/* Queue bytes that must not be lost (replies): wait for room, bounded. */
static void write_waiting(const uint8_t *data, size_t length)
{
    const uint32_t start = board_milliseconds();
    while (!board_serial_write(data, length)) {
        if ((uint32_t)(board_milliseconds() - start) > REPLY_WAIT_MS) {
            return; /* the link is stuck: give up rather than hang */
        }
        board_idle();
    }
}

/* Before the first binary frame, one extra delimiter, so that the host's
   decoder starts clean after whatever text came before (docs/protocol.md). */
static size_t binary_preamble(uint8_t *out)
{
    if (app.binary_started) {
        return 0;
    }
    app.binary_started = 1;
    out[0] = 0x00;
    return 1;
}

static int sample_has_position_frame(uint32_t sample)
{
    return sample % POSITION_FRAME_INTERVAL == 0u;
}

/* Frames that the samples [first, end) would have produced: dropped samples
   leave this gap in the frame numbers, so that the host sees every loss. */
static uint16_t frames_of_samples(uint32_t first, uint32_t end)
{
    uint32_t frames = 0;
    uint32_t sample;
    for (sample = first; sample != end; sample++) {
        frames += sample_has_position_frame(sample) ? 3u : 2u;
    }
    return (uint16_t)frames;
}

static uint32_t raw_flags(const output_record *record)
{
    uint32_t flags = 0;
    if (!isfinite(record->gyro[0]) || !isfinite(record->gyro[1]) || !isfinite(record->gyro[2])) {
        flags |= PROTOCOL_RAW_GYRO_INVALID;
    }
    if (!isfinite(record->accelerometer[0]) || !isfinite(record->accelerometer[1]) ||
        !isfinite(record->accelerometer[2])) {
        flags |= PROTOCOL_RAW_ACCELEROMETER_INVALID;
    }
    if ((record->sensor_health & BOARD_SENSOR_MAGNETOMETER_FAILED) || !isfinite(record->magnetometer[0])) {
        flags |= PROTOCOL_RAW_MAGNETOMETER_INVALID;
    }
    if (!isfinite(record->temperature)) {
        flags |= PROTOCOL_RAW_TEMPERATURE_INVALID;
    }
    if (app.settings.gyro_bias_calibrated) {
        flags |= PROTOCOL_RAW_GYRO_BIAS_REMOVED;
    }
    if (board_is_simulated()) {
        flags |= PROTOCOL_RAW_SIMULATED;
    }
    return flags;
}

static size_t encode_binary_record(const output_record *record, uint8_t *out, size_t capacity)
{
    protocol_raw_sample raw;
    protocol_orientation orientation;
    size_t n = binary_preamble(out);
    size_t written;

    memcpy(raw.gyro, record->gyro, sizeof raw.gyro);
    memcpy(raw.accelerometer, record->accelerometer, sizeof raw.accelerometer);
    memcpy(raw.magnetometer, record->magnetometer, sizeof raw.magnetometer);
    raw.temperature = record->temperature;
    raw.flags = raw_flags(record);
    written = protocol_encode_raw_sample(out + n, capacity - n, app.frame_sequence, record->time_us, &raw);
    n += written;
    app.frame_sequence++;

    memcpy(orientation.quaternion, record->quaternion, sizeof orientation.quaternion);
    orientation.flags = record->filter_flags;
    orientation.filter = (uint8_t)app.runner.kind;
    n += protocol_encode_orientation(out + n, capacity - n, app.frame_sequence, record->time_us, &orientation);
    app.frame_sequence++;

    if (sample_has_position_frame(record->sequence)) {
        protocol_position position;
        memcpy(position.position, record->position, sizeof position.position);
        memcpy(position.velocity, record->velocity, sizeof position.velocity);
        position.flags = 0;
        n += protocol_encode_position(out + n, capacity - n, app.frame_sequence, record->time_us, &position);
        app.frame_sequence++;
    }
    return n;
}

static size_t encode_text_record(const output_record *record, uint8_t *out, size_t capacity)
{
    const imufuse_quat q = {record->quaternion[0], record->quaternion[1], record->quaternion[2],
                            record->quaternion[3]};
    const imufuse_euler angles = imufuse_quat_to_euler(q);
    protocol_text_sample text;
    text.roll_deg = angles.roll * RADIANS_TO_DEGREES;
    text.pitch_deg = angles.pitch * RADIANS_TO_DEGREES;
    text.yaw_deg = angles.yaw * RADIANS_TO_DEGREES;
    text.temperature_c = record->temperature;
    text.x_m = record->position[0];
    text.y_m = record->position[1];
    return protocol_format_text_line((char *)out, capacity, &text);
}

void app_output_drain(void)
{
    const output_record *record;
    while ((record = output_queue_peek(&app.queue)) != NULL) {
        const int binary = app.settings.format == PROTOCOL_FORMAT_BINARY;
        const uint16_t sequence_before = app.frame_sequence;
        const int started_before = app.binary_started;
        size_t n;
        if (binary) {
            app.frame_sequence =
                (uint16_t)(app.frame_sequence + frames_of_samples(app.next_sample_to_send, record->sequence));
            n = encode_binary_record(record, wire, sizeof wire);
        } else {
            n = encode_text_record(record, wire, sizeof wire);
        }
        if (n > 0u && !board_serial_write(wire, n)) {
            /* No room in the serial queue yet: undo the numbering and keep
               the record; it goes out when the UART has made room. */
            app.frame_sequence = sequence_before;
            app.binary_started = started_before;
            return;
        }
        if (!binary && n > 0u) {
            app.binary_started = 0;
        }
        app.next_sample_to_send = record->sequence + 1u;
        output_queue_pop(&app.queue);
    }
}

/* Text on the wire: the next binary frame needs its leading delimiter again,
   or the host's decoder would take text + frame for one damaged frame. */
static void write_text_waiting(const char *text, size_t length)
{
    write_waiting((const uint8_t *)text, length);
    app.binary_started = 0;
}

void app_output_text(const char *line)
{
    write_text_waiting(line, strlen(line));
}

void app_output_reply(int binary, uint16_t command_sequence, uint8_t command, uint8_t result,
                      const char *text)
{
    if (binary) {
        static protocol_command_reply reply;
        size_t n = binary_preamble(wire);
        protocol_make_reply(&reply, command_sequence, command, result, text ? text : "");
        n += protocol_encode_command_reply(wire + n, sizeof wire - n, app.frame_sequence, board_microseconds(),
                                           &reply);
        app.frame_sequence++;
        write_waiting(wire, n);
    } else {
        char line[PROTOCOL_MAX_PAYLOAD + 8u];
        const size_t n = protocol_format_reply_line(line, sizeof line, result, command, text);
        write_text_waiting(line, n);
    }
}

void app_fill_status(protocol_status *status)
{
    int i;
    memset(status, 0, sizeof *status);
    status->firmware_major = FIRMWARE_VERSION_MAJOR;
    status->firmware_minor = FIRMWARE_VERSION_MINOR;
    status->firmware_patch = FIRMWARE_VERSION_PATCH;
    status->filter = (uint8_t)app.runner.kind;
    status->format = app.settings.format;
    status->state = (uint8_t)((app.streaming ? PROTOCOL_STATE_STREAMING : 0u) |
                              (app.calibrating ? PROTOCOL_STATE_CALIBRATING : 0u) |
                              (app.settings_unsaved ? PROTOCOL_STATE_SETTINGS_UNSAVED : 0u));
    status->rate_hz = app.settings.rate_hz;
    status->gain = filter_runner_gain(&app.runner);
    status->sensor_health = app_health_bits();
    status->dropped_samples = app.dropped_samples;
    status->uptime_ms = board_milliseconds();
    for (i = 0; i < 3; i++) {
        status->gyro_bias[i] = app.settings.gyro_bias[i];
    }
}

void app_output_status(int binary)
{
    protocol_status status;
    app_fill_status(&status);
    if (binary) {
        size_t n = binary_preamble(wire);
        n += protocol_encode_status(wire + n, sizeof wire - n, app.frame_sequence, board_microseconds(), &status);
        app.frame_sequence++;
        write_waiting(wire, n);
    } else {
        char text[224];
        const size_t n = protocol_format_status_text(text, sizeof text, &status);
        text[n < sizeof text ? n : sizeof text - 1u] = '\0';
        app_output_reply(0, 0, PROTOCOL_COMMAND_STATUS, PROTOCOL_RESULT_OK, text);
    }
}
