/*
 * text_format.c - text mode output (docs/protocol.md, "Text mode"): a
 * fixed-point number formatter that needs no printf and no float support in
 * the C library, the seed's data line, reply lines and the status text.
 */
#include "protocol_internal.h"

/* Powers of ten exact in binary32 (10^k = 2^k 5^k, 5^k < 2^24 for k <= 10). */
static const float power_of_ten[] = {1.0f, 10.0f, 100.0f, 1000.0f, 10000.0f, 100000.0f,
                                     1000000.0f};
#define MAX_DECIMALS 6u

/* Appends to a fixed buffer; once something does not fit, stays failed. */
typedef struct {
    char *out;
    size_t capacity; /* including the NUL */
    size_t length;
    int failed;
} text_buffer;

static void text_begin(text_buffer *b, char *out, size_t capacity) {
    b->out = out;
    b->capacity = capacity;
    b->length = 0;
    b->failed = capacity == 0u;
    if (!b->failed) {
        out[0] = '\0';
    }
}

static void text_put_char(text_buffer *b, char c) {
    if (b->failed || b->length + 1u >= b->capacity) {
        b->failed = 1;
        return;
    }
    b->out[b->length++] = c;
    b->out[b->length] = '\0';
}

static void text_put_string(text_buffer *b, const char *s) {
    for (size_t i = 0; s[i] != '\0' && !b->failed; i++) {
        text_put_char(b, s[i]);
    }
}

static size_t text_end(const text_buffer *b) {
    return b->failed ? 0u : b->length;
}

/* Decimal digits of value, at least min_digits (zero-padded), with a '.'
   before the last `decimals` of them when decimals > 0. */
static void text_put_unsigned(text_buffer *b, uint32_t value, unsigned min_digits,
                              unsigned decimals) {
    char digits[10];
    unsigned count = 0;
    do {
        digits[count++] = (char)('0' + value % 10u);
        value /= 10u;
    } while (value != 0u && count < sizeof digits);
    while (count < min_digits && count < sizeof digits) {
        digits[count++] = '0';
    }
    while (count > 0u) {
        count--;
        text_put_char(b, digits[count]);
        if (decimals > 0u && count == decimals) {
            text_put_char(b, '.');
        }
    }
}

static void text_put_hex(text_buffer *b, uint32_t value, unsigned digits) {
    static const char hex[] = "0123456789abcdef";
    text_put_string(b, "0x");
    for (unsigned i = digits; i > 0u; i--) {
        text_put_char(b, hex[(value >> (4u * (i - 1u))) & 0xFu]);
    }
}

static void text_put_fixed(text_buffer *b, float value, unsigned decimals) {
    if (decimals > MAX_DECIMALS) {
        b->failed = 1;
        return;
    }
    if (value != value) {
        text_put_string(b, "nan");
        return;
    }
    int negative = value < 0.0f;
    /* One rounding in the multiplication, then round half away from zero;
       the Python twin does exactly the same in binary32. */
    float scaled = (negative ? -value : value) * power_of_ten[decimals];
    if (!(scaled < 2147483648.0f)) {
        text_put_string(b, negative ? "-inf" : "inf");
        return;
    }
    uint32_t integer = (uint32_t)scaled;
    float fraction = scaled - (float)integer; /* exact: both share the exponent range */
    if (fraction >= 0.5f) {
        integer++;
    }
    if (negative && integer != 0u) {
        text_put_char(b, '-');
    }
    text_put_unsigned(b, integer, decimals + 1u, decimals);
}

size_t protocol_format_fixed(char *out, size_t capacity, float value, unsigned decimals) {
    text_buffer b;
    text_begin(&b, out, capacity);
    text_put_fixed(&b, value, decimals);
    return text_end(&b);
}

size_t protocol_format_text_line(char *out, size_t capacity, const protocol_text_sample *sample) {
    const float values[6] = {sample->roll_deg,      sample->pitch_deg, sample->yaw_deg,
                             sample->temperature_c, sample->x_m,       sample->y_m};
    const unsigned decimals[6] = {PROTOCOL_TEXT_ANGLE_DECIMALS,       PROTOCOL_TEXT_ANGLE_DECIMALS,
                                  PROTOCOL_TEXT_ANGLE_DECIMALS,       PROTOCOL_TEXT_TEMPERATURE_DECIMALS,
                                  PROTOCOL_TEXT_DISTANCE_DECIMALS,    PROTOCOL_TEXT_DISTANCE_DECIMALS};
    text_buffer b;
    text_begin(&b, out, capacity);
    for (unsigned i = 0; i < 6u; i++) {
        if (i > 0u) {
            text_put_string(&b, ";\t");
        }
        text_put_fixed(&b, values[i], decimals[i]);
    }
    text_put_string(&b, "\r\n");
    return text_end(&b);
}

/* ---- names ---- */

static const char *const filter_names[PROTOCOL_FILTER_COUNT] = {"classic", "complementary",
                                                                "madgwick", "mahony"};
static const char *const format_names[PROTOCOL_FORMAT_COUNT] = {"text", "binary"};
static const char *const command_names[PROTOCOL_COMMAND_COUNT] = {
    "none", "filter", "gain", "rate", "format", "start",
    "stop", "calibrate", "save", "status", "reset", "help"};
static const char *const result_names[PROTOCOL_RESULT_COUNT] = {
    "ok", "in-progress", "unknown-command", "bad-argument", "busy", "failed", "unsupported"};

const char *protocol_filter_name(uint8_t filter) {
    return filter < PROTOCOL_FILTER_COUNT ? filter_names[filter] : "?";
}

const char *protocol_format_name(uint8_t format) {
    return format < PROTOCOL_FORMAT_COUNT ? format_names[format] : "?";
}

const char *protocol_command_name(uint8_t command) {
    return command < PROTOCOL_COMMAND_COUNT ? command_names[command] : "?";
}

const char *protocol_result_name(uint8_t result) {
    return result < PROTOCOL_RESULT_COUNT ? result_names[result] : "?";
}

/* ---- reply line and status text ---- */

size_t protocol_format_reply_line(char *out, size_t capacity, uint8_t result, uint8_t command,
                                  const char *text) {
    if (capacity < 32u) {
        return 0;
    }
    text_buffer b;
    text_begin(&b, out, capacity - 2u); /* keep room for CR LF */
    text_put_string(&b, "# ");
    text_put_string(&b, protocol_result_name(result));
    if (command != PROTOCOL_COMMAND_NONE && command < PROTOCOL_COMMAND_COUNT) {
        text_put_char(&b, ' ');
        text_put_string(&b, protocol_command_name(command));
    }
    if (text && text[0] != '\0') {
        text_put_string(&b, ": ");
        /* Clip the text at the buffer's end, and at a line end or a byte that
           is not printable, so that a reply is always exactly one line. */
        for (size_t i = 0; text[i] != '\0' && b.length + 1u < b.capacity; i++) {
            char c = text[i];
            text_put_char(&b, (c >= ' ' && c <= '~') ? c : '?');
        }
    }
    if (b.failed) {
        return 0;
    }
    b.capacity = capacity;
    text_put_string(&b, "\r\n");
    return text_end(&b);
}

size_t protocol_format_status_text(char *out, size_t capacity, const protocol_status *status) {
    text_buffer b;
    text_begin(&b, out, capacity);
    text_put_string(&b, "firmware ");
    text_put_unsigned(&b, status->firmware_major, 1u, 0u);
    text_put_char(&b, '.');
    text_put_unsigned(&b, status->firmware_minor, 1u, 0u);
    text_put_char(&b, '.');
    text_put_unsigned(&b, status->firmware_patch, 1u, 0u);
    text_put_string(&b, " filter ");
    text_put_string(&b, protocol_filter_name(status->filter));
    text_put_string(&b, " gain ");
    text_put_fixed(&b, status->gain, 4u);
    text_put_string(&b, " rate ");
    text_put_unsigned(&b, status->rate_hz, 1u, 0u);
    text_put_string(&b, " format ");
    text_put_string(&b, protocol_format_name(status->format));
    text_put_string(&b, " state ");
    text_put_hex(&b, status->state, 2u);
    text_put_string(&b, " health ");
    text_put_hex(&b, status->sensor_health, 8u);
    text_put_string(&b, " dropped ");
    text_put_unsigned(&b, status->dropped_samples, 1u, 0u);
    text_put_string(&b, " uptime ");
    text_put_unsigned(&b, status->uptime_ms, 4u, 3u); /* seconds with 3 decimals */
    text_put_string(&b, " bias");
    for (unsigned i = 0; i < 3u; i++) {
        text_put_char(&b, ' ');
        text_put_fixed(&b, status->gyro_bias[i], 5u);
    }
    return text_end(&b);
}
