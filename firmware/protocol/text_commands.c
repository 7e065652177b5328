/*
 * text_commands.c - commands typed in a terminal (docs/protocol.md, "Text
 * commands"): a line reader fed byte by byte, and a bounded parser that
 * turns a line into a protocol_command. No strtod, no heap; every loop is
 * bounded by the line length.
 */
#include "protocol_internal.h"

/* ---- line reader ---- */

enum {
    MODE_TEXT = 0,
    MODE_AFTER_DELIMITER = 1, /* a 0x00 came: is a binary frame starting? */
    MODE_HOLDING = 2,         /* one byte after the 0x00 held back */
    MODE_BINARY = 3           /* inside a binary frame: skip to the next 0x00 */
};

void protocol_line_reader_init(protocol_line_reader *reader) {
    memset(reader, 0, sizeof *reader);
    reader->mode = MODE_TEXT;
}

static void start_line(protocol_line_reader *reader) {
    reader->length = 0;
    reader->overlong = 0;
    reader->garbage = 0;
    reader->complete = 0;
    reader->line[0] = '\0';
}

static protocol_line_status end_line(protocol_line_reader *reader) {
    reader->complete = 1;
    if (reader->garbage) {
        reader->lines_garbage++;
        reader->length = 0;
        reader->line[0] = '\0';
        return PROTOCOL_LINE_GARBAGE;
    }
    if (reader->overlong) {
        reader->lines_overlong++;
        reader->length = 0;
        reader->line[0] = '\0';
        return PROTOCOL_LINE_OVERLONG;
    }
    reader->line[reader->length] = '\0';
    return PROTOCOL_LINE_READY;
}

/* One byte of text (no 0x00). */
static protocol_line_status text_byte(protocol_line_reader *reader, uint8_t byte) {
    if (reader->complete) {
        start_line(reader);
    }
    if (byte == '\r' || byte == '\n') {
        return end_line(reader);
    }
    if (byte == 0x08u || byte == 0x7Fu) { /* backspace, delete: a terminal's erase key */
        if (reader->length > 0u && !reader->overlong) {
            reader->length--;
        }
        return PROTOCOL_LINE_PENDING;
    }
    if (byte == '\t' || (byte >= 0x20u && byte <= 0x7Eu)) {
        if (reader->length < PROTOCOL_COMMAND_LINE_MAX) {
            reader->line[reader->length++] = (char)byte;
        } else {
            reader->overlong = 1;
        }
        return PROTOCOL_LINE_PENDING;
    }
    reader->garbage = 1;
    return PROTOCOL_LINE_PENDING;
}

protocol_line_status protocol_line_reader_feed(protocol_line_reader *reader, uint8_t byte) {
    if (byte == 0x00u) {
        /* A frame delimiter: whatever came before was not a command line. */
        start_line(reader);
        reader->mode = MODE_AFTER_DELIMITER;
        return PROTOCOL_LINE_PENDING;
    }
    switch (reader->mode) {
    case MODE_AFTER_DELIMITER:
        reader->held = byte; /* a COBS code byte, or a typed character */
        reader->mode = MODE_HOLDING;
        return PROTOCOL_LINE_PENDING;
    case MODE_HOLDING:
        if (byte == PROTOCOL_VERSION) {
            reader->mode = MODE_BINARY;
            reader->binary_length = 2;
            reader->binary_frames++;
            return PROTOCOL_LINE_PENDING;
        }
        /* Not a frame: the held byte was text. Had it ended a line, that
           line was empty (the 0x00 had just cleared it): nothing to report. */
        reader->mode = MODE_TEXT;
        (void)text_byte(reader, reader->held);
        return text_byte(reader, byte);
    case MODE_BINARY:
        if (++reader->binary_length >= PROTOCOL_MAX_WIRE_SIZE) {
            reader->mode = MODE_TEXT;
        }
        return PROTOCOL_LINE_PENDING;
    default:
        return text_byte(reader, byte);
    }
}

/* ---- words ---- */

typedef struct {
    const char *start;
    size_t length;
} word;

static int is_space(char c) {
    return c == ' ' || c == '\t';
}

/* Split the line into at most max_words words; returns how many there were
   (max_words + 1 means "more than max_words"). */
static size_t split_words(const char *line, size_t length, word *words, size_t max_words) {
    size_t count = 0, i = 0;
    while (i < length) {
        while (i < length && is_space(line[i])) {
            i++;
        }
        if (i >= length) {
            break;
        }
        size_t start = i;
        while (i < length && !is_space(line[i])) {
            i++;
        }
        if (count == max_words) {
            return max_words + 1u;
        }
        words[count].start = line + start;
        words[count].length = i - start;
        count++;
    }
    return count;
}

static char lower(char c) {
    return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
}

/* Case-insensitive comparison of a word with a lower-case keyword. */
static int word_is(word w, const char *keyword) {
    size_t i = 0;
    for (; i < w.length; i++) {
        if (keyword[i] == '\0' || lower(w.start[i]) != keyword[i]) {
            return 0;
        }
    }
    return keyword[i] == '\0';
}

/* The value 0..count-1 whose name (text_format.c's protocol_*_name) the
   word is, or -1. */
static int find_name(word w, const char *(*name_of)(uint8_t), size_t count) {
    for (size_t i = 0; i < count; i++) {
        if (word_is(w, name_of((uint8_t)i))) {
            return (int)i;
        }
    }
    return -1;
}

/* ---- numbers ---- */

/* A decimal "[+|-]digits[.digits]" as mantissa / 10^decimals. */
typedef struct {
    uint32_t mantissa;
    unsigned decimals;
    int negative;
} decimal;

#define MAX_SIGNIFICANT_DIGITS 9u
#define MAX_FRACTION_DIGITS 10u

/* Returns 0, or -1 when the word is not such a decimal (no digit, a stray
   character, more than 9 significant or 10 fraction digits). */
static int parse_decimal(word w, decimal *d) {
    size_t i = 0;
    unsigned digits = 0, significant = 0;
    int seen_point = 0;
    d->mantissa = 0;
    d->decimals = 0;
    d->negative = 0;
    if (i < w.length && (w.start[i] == '+' || w.start[i] == '-')) {
        d->negative = w.start[i] == '-';
        i++;
    }
    for (; i < w.length; i++) {
        char c = w.start[i];
        if (c == '.' && !seen_point) {
            seen_point = 1;
            continue;
        }
        if (c < '0' || c > '9') {
            return -1;
        }
        digits++;
        if (seen_point && ++d->decimals > MAX_FRACTION_DIGITS) {
            return -1;
        }
        if (significant > 0u || c != '0') {
            if (++significant > MAX_SIGNIFICANT_DIGITS) {
                return -1;
            }
        }
        d->mantissa = d->mantissa * 10u + (uint32_t)(c - '0');
    }
    return digits > 0u ? 0 : -1;
}

/*
 * The binary32 value nearest to mantissa / 10^decimals, ties to even: what a
 * correct strtof() returns, computed with integers only (no float library,
 * no 64-bit division helpers). The quotient is scaled into [2^23, 2^24) by
 * powers of two, found bit by bit by restoring division, and rounded on the
 * remainder. Every loop runs at most 64 times.
 */
static float decimal_value(const decimal *d) {
    if (d->mantissa == 0u) {
        return 0.0f;
    }
    uint64_t numerator = d->mantissa;
    uint64_t denominator = 1u;
    for (unsigned i = 0; i < d->decimals; i++) {
        denominator *= 10u; /* <= 10^10 < 2^34 */
    }
    int shift = 0; /* value = quotient * 2^-shift */
    while (numerator < (denominator << 23)) {
        numerator <<= 1; /* stays below 2^58 */
        shift++;
    }
    while (numerator >= (denominator << 24)) {
        denominator <<= 1;
        shift--;
    }
    uint32_t quotient = 0;
    for (int bit = 23; bit >= 0; bit--) {
        if (numerator >= (denominator << bit)) {
            numerator -= denominator << bit;
            quotient |= 1u << bit;
        }
    }
    /* numerator is now the remainder: round half to even. */
    if (2u * numerator > denominator || (2u * numerator == denominator && (quotient & 1u))) {
        quotient++;
        if (quotient == (1u << 24)) {
            quotient >>= 1;
            shift--;
        }
    }
    /* quotient < 2^24 is exact in binary32; 2^-shift is built from its
       exponent bits (shift is within [-7, 58]: always a normal number). */
    uint32_t scale_bits = (uint32_t)(127 - shift) << 23;
    float scale;
    memcpy(&scale, &scale_bits, sizeof scale);
    float value = (float)quotient * scale;
    return d->negative ? -value : value;
}

/* An unsigned integer without sign or point, at most `maximum`. */
static int parse_unsigned(word w, uint32_t maximum, uint32_t *value) {
    if (w.length == 0u) {
        return -1;
    }
    uint32_t v = 0;
    for (size_t i = 0; i < w.length; i++) {
        if (w.start[i] < '0' || w.start[i] > '9') {
            return -1;
        }
        uint32_t digit = (uint32_t)(w.start[i] - '0');
        if (v > (maximum - digit) / 10u) {
            return -1; /* checked before it can overflow */
        }
        v = v * 10u + digit;
    }
    *value = v;
    return 0;
}

/* Seconds as a decimal -> whole milliseconds (1..65535), rounded half up,
   in 32-bit integers (no 64-bit division helpers on the MCU). */
static int seconds_to_milliseconds(const decimal *d, uint32_t *milliseconds) {
    static const uint32_t power[MAX_FRACTION_DIGITS - 2u] = {1u,      10u,      100u,
                                                              1000u,   10000u,   100000u,
                                                              1000000u, 10000000u};
    uint32_t ms;
    if (d->negative) {
        return -1;
    }
    if (d->decimals <= 3u) {
        uint32_t factor = power[3u - d->decimals];
        if (d->mantissa > 65535u / factor) {
            return -1;
        }
        ms = d->mantissa * factor;
    } else {
        uint32_t divisor = power[d->decimals - 3u]; /* decimals <= 10: divisor <= 10^7 */
        ms = (d->mantissa + divisor / 2u) / divisor;
    }
    if (ms == 0u || ms > 65535u) {
        return -1;
    }
    *milliseconds = ms;
    return 0;
}

/* ---- commands ---- */

/* The argument of command->id from words[1..count), or BAD_ARGUMENT. */
static protocol_result parse_argument(protocol_command *command, const word *words, size_t count) {
    size_t arguments = count - 1u;
    int optional_argument = command->id == PROTOCOL_COMMAND_CALIBRATE;
    int needs_argument = command->id == PROTOCOL_COMMAND_FILTER ||
                         command->id == PROTOCOL_COMMAND_GAIN ||
                         command->id == PROTOCOL_COMMAND_RATE ||
                         command->id == PROTOCOL_COMMAND_FORMAT;
    if (arguments > 1u || (arguments == 1u && !needs_argument && !optional_argument) ||
        (arguments == 0u && needs_argument)) {
        return PROTOCOL_RESULT_BAD_ARGUMENT;
    }
    if (arguments == 0u) {
        return PROTOCOL_RESULT_OK; /* calibrate: duration_ms 0 = the default */
    }
    word argument = words[1];
    decimal d;
    uint32_t value;
    int index;
    switch (command->id) {
    case PROTOCOL_COMMAND_FILTER:
        index = find_name(argument, protocol_filter_name, PROTOCOL_FILTER_COUNT);
        if (index < 0) {
            return PROTOCOL_RESULT_BAD_ARGUMENT;
        }
        command->filter = (uint8_t)index;
        return PROTOCOL_RESULT_OK;
    case PROTOCOL_COMMAND_FORMAT:
        index = find_name(argument, protocol_format_name, PROTOCOL_FORMAT_COUNT);
        if (index < 0) {
            return PROTOCOL_RESULT_BAD_ARGUMENT;
        }
        command->format = (uint8_t)index;
        return PROTOCOL_RESULT_OK;
    case PROTOCOL_COMMAND_RATE:
        if (parse_unsigned(argument, 65535u, &value) != 0 || value == 0u) {
            return PROTOCOL_RESULT_BAD_ARGUMENT;
        }
        command->rate_hz = (uint16_t)value;
        return PROTOCOL_RESULT_OK;
    case PROTOCOL_COMMAND_GAIN:
        if (parse_decimal(argument, &d) != 0) {
            return PROTOCOL_RESULT_BAD_ARGUMENT;
        }
        command->gain = decimal_value(&d);
        return command->gain >= 0.0f ? PROTOCOL_RESULT_OK : PROTOCOL_RESULT_BAD_ARGUMENT;
    case PROTOCOL_COMMAND_CALIBRATE:
        if (parse_decimal(argument, &d) != 0 || seconds_to_milliseconds(&d, &value) != 0) {
            return PROTOCOL_RESULT_BAD_ARGUMENT;
        }
        command->duration_ms = (uint16_t)value;
        return PROTOCOL_RESULT_OK;
    default:
        return PROTOCOL_RESULT_BAD_ARGUMENT;
    }
}

protocol_result protocol_parse_text_command(const char *line, size_t length,
                                            protocol_command *command) {
    memset(command, 0, sizeof *command);
    word words[3];
    size_t count = split_words(line, length, words, 2u);
    if (count == 0u || words[0].start[0] == '#') {
        return PROTOCOL_RESULT_OK; /* blank or comment: no command */
    }
    int index = find_name(words[0], protocol_command_name, PROTOCOL_COMMAND_COUNT);
    if (index <= 0) {
        return PROTOCOL_RESULT_UNKNOWN_COMMAND; /* "none" (id 0) is no command to type */
    }
    command->id = (uint8_t)index;
    protocol_result result = parse_argument(command, words, count);
    if (result != PROTOCOL_RESULT_OK) {
        /* Keep only the id: an unusable argument must not look usable. */
        uint8_t id = command->id;
        memset(command, 0, sizeof *command);
        command->id = id;
    }
    return result;
}
