/*
 * protocol.h - the serial protocol between the imufuse board (STM32F3
 * Discovery, or its QEMU twin) and host tools. The specification is
 * docs/protocol.md; this header is its C API. python/imufuse/protocol.py is
 * the host implementation; tests/vectors/ keeps the two equal.
 *
 * Two modes share one UART:
 *  - text mode, for terminals: the seed's line
 *        roll;<TAB>nick;<TAB>gier;<TAB>temp;<TAB>xweg;<TAB>yweg<CR><LF>
 *    with fixed decimals, '#' comment lines, and typed commands such as
 *    "filter madgwick" or "rate 100";
 *  - binary mode, for tools: COBS-framed packets, delimited by 0x00, each
 *    with version, type, sequence number, microsecond timestamp and a
 *    CRC-16/CCITT-FALSE.
 *
 * Everything here is portable C99: no heap, no global mutable state, no
 * printf, every buffer is provided by the caller, every loop is bounded by a
 * buffer size. Wire floats are IEEE-754 binary32, little-endian.
 */
#ifndef IMUFUSE_PROTOCOL_H
#define IMUFUSE_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * Constants
 * ====================================================================== */

/* The protocol version byte carried by every binary frame. */
#define PROTOCOL_VERSION 1u

/* Frame body = header (9 bytes) + payload (0..255) + CRC (2 bytes). */
#define PROTOCOL_HEADER_SIZE 9u
#define PROTOCOL_CRC_SIZE 2u
#define PROTOCOL_MAX_PAYLOAD 255u
#define PROTOCOL_MIN_FRAME_SIZE (PROTOCOL_HEADER_SIZE + PROTOCOL_CRC_SIZE)
#define PROTOCOL_MAX_FRAME_SIZE (PROTOCOL_HEADER_SIZE + PROTOCOL_MAX_PAYLOAD + PROTOCOL_CRC_SIZE)
/* COBS adds one code byte per 254 data bytes, plus one; the 0x00 delimiter
   follows: PROTOCOL_MAX_WIRE_SIZE is the largest frame on the wire (269). */
#define PROTOCOL_COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)
#define PROTOCOL_MAX_WIRE_SIZE (PROTOCOL_COBS_MAX_ENCODED(PROTOCOL_MAX_FRAME_SIZE) + 1u)

/* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0. */
#define PROTOCOL_CRC16_CHECK 0x29B1u /* CRC of the ASCII bytes "123456789" */

/* Frame types (header byte 1). */
typedef enum {
    PROTOCOL_FRAME_RAW_SAMPLE = 0x01,    /* board -> host */
    PROTOCOL_FRAME_ORIENTATION = 0x02,   /* board -> host */
    PROTOCOL_FRAME_STATUS = 0x03,        /* board -> host */
    PROTOCOL_FRAME_POSITION = 0x04,      /* board -> host */
    PROTOCOL_FRAME_COMMAND = 0x10,       /* host -> board */
    PROTOCOL_FRAME_COMMAND_REPLY = 0x11  /* board -> host */
} protocol_frame_type;

/* Payload sizes of the fixed frame types (shorter payloads are rejected as
   bad length; longer ones are accepted and the extra bytes ignored, so that
   a compatible revision may append fields). */
#define PROTOCOL_RAW_SAMPLE_SIZE 44u
#define PROTOCOL_ORIENTATION_SIZE 21u
#define PROTOCOL_STATUS_SIZE 36u
#define PROTOCOL_POSITION_SIZE 28u
#define PROTOCOL_COMMAND_MIN_SIZE 1u
#define PROTOCOL_COMMAND_REPLY_MIN_SIZE 4u
#define PROTOCOL_REPLY_TEXT_MAX (PROTOCOL_MAX_PAYLOAD - PROTOCOL_COMMAND_REPLY_MIN_SIZE) /* 251 */

/* Filters (orientation.filter, status.filter, the filter command). */
typedef enum {
    PROTOCOL_FILTER_CLASSIC = 0,       /* the seed's per-axis complementary filter */
    PROTOCOL_FILTER_COMPLEMENTARY = 1, /* imufuse's quaternion complementary filter */
    PROTOCOL_FILTER_MADGWICK = 2,
    PROTOCOL_FILTER_MAHONY = 3
} protocol_filter;
#define PROTOCOL_FILTER_COUNT 4u

/* Output formats (status.format, the format command). */
typedef enum {
    PROTOCOL_FORMAT_TEXT = 0,
    PROTOCOL_FORMAT_BINARY = 1
} protocol_format;
#define PROTOCOL_FORMAT_COUNT 2u

/* Commands (command.id; binary command payload byte 0). 0 is "no command"
   (a blank or comment line). */
typedef enum {
    PROTOCOL_COMMAND_NONE = 0x00,
    PROTOCOL_COMMAND_FILTER = 0x01,    /* arg: filter (u8) */
    PROTOCOL_COMMAND_GAIN = 0x02,      /* arg: gain (f32) */
    PROTOCOL_COMMAND_RATE = 0x03,      /* arg: rate_hz (u16) */
    PROTOCOL_COMMAND_FORMAT = 0x04,    /* arg: format (u8) */
    PROTOCOL_COMMAND_START = 0x05,
    PROTOCOL_COMMAND_STOP = 0x06,
    PROTOCOL_COMMAND_CALIBRATE = 0x07, /* arg: duration_ms (u16), 0 = default 5000 ms */
    PROTOCOL_COMMAND_SAVE = 0x08,
    PROTOCOL_COMMAND_STATUS = 0x09,
    PROTOCOL_COMMAND_RESET = 0x0A,     /* restart the filter (re-initialise) */
    PROTOCOL_COMMAND_HELP = 0x0B
} protocol_command_id;
#define PROTOCOL_COMMAND_COUNT 12u /* ids 0..11 */

/* Default gyro-bias calibration time, ms (the seed's 5 s at rest). */
#define PROTOCOL_CALIBRATE_DEFAULT_MS 5000u

/* Command results (reply.result; the text parser's return value). */
typedef enum {
    PROTOCOL_RESULT_OK = 0,              /* done */
    PROTOCOL_RESULT_IN_PROGRESS = 1,     /* accepted; a final reply follows (calibrate) */
    PROTOCOL_RESULT_UNKNOWN_COMMAND = 2, /* no such command (or line too long / garbage) */
    PROTOCOL_RESULT_BAD_ARGUMENT = 3,    /* missing, malformed, extra or out-of-range argument */
    PROTOCOL_RESULT_BUSY = 4,            /* not now (e.g. while calibrating) */
    PROTOCOL_RESULT_FAILED = 5,          /* tried and failed (board moved, flash error) */
    PROTOCOL_RESULT_UNSUPPORTED = 6      /* valid, but this board does not do it */
} protocol_result;
#define PROTOCOL_RESULT_COUNT 7u

/* raw_sample.flags */
enum {
    PROTOCOL_RAW_GYRO_INVALID = 1u << 0,          /* field holds NaN */
    PROTOCOL_RAW_ACCELEROMETER_INVALID = 1u << 1, /* field holds NaN */
    PROTOCOL_RAW_MAGNETOMETER_INVALID = 1u << 2,  /* field holds NaN */
    PROTOCOL_RAW_TEMPERATURE_INVALID = 1u << 3,   /* field holds NaN */
    PROTOCOL_RAW_GYRO_SATURATED = 1u << 4,
    PROTOCOL_RAW_ACCELEROMETER_SATURATED = 1u << 5,
    PROTOCOL_RAW_MAGNETOMETER_SATURATED = 1u << 6,
    PROTOCOL_RAW_GYRO_BIAS_REMOVED = 1u << 7,     /* calibrated bias already subtracted */
    PROTOCOL_RAW_MAGNETOMETER_STALE = 1u << 8,    /* no new conversion: previous reading repeated */
    PROTOCOL_RAW_SIMULATED = 1u << 9              /* from a simulated sensor (QEMU twin) */
};

/* status.state */
enum {
    PROTOCOL_STATE_STREAMING = 1u << 0,
    PROTOCOL_STATE_CALIBRATING = 1u << 1,
    PROTOCOL_STATE_SETTINGS_UNSAVED = 1u << 2
};

/* status.sensor_health */
enum {
    PROTOCOL_HEALTH_GYRO_OK = 1u << 0,
    PROTOCOL_HEALTH_ACCELEROMETER_OK = 1u << 1,
    PROTOCOL_HEALTH_MAGNETOMETER_OK = 1u << 2,
    PROTOCOL_HEALTH_TEMPERATURE_OK = 1u << 3,
    PROTOCOL_HEALTH_GYRO_BIAS_CALIBRATED = 1u << 4,
    PROTOCOL_HEALTH_SETTINGS_FROM_FLASH = 1u << 5,
    PROTOCOL_HEALTH_SIMULATED = 1u << 6
};

/* ======================================================================
 * Payloads (host byte order here; little-endian on the wire)
 * ====================================================================== */

typedef struct {
    float gyro[3];          /* rad/s, sensor frame */
    float accelerometer[3]; /* m/s^2, sensor frame */
    float magnetometer[3];  /* uT, sensor frame */
    float temperature;      /* degC (gyro die) */
    uint32_t flags;         /* PROTOCOL_RAW_* */
} protocol_raw_sample;

typedef struct {
    float quaternion[4]; /* [w x y z], sensor -> ENU earth */
    uint32_t flags;      /* the filter's IMUFUSE_FLAG_* of this update (imufuse/attitude.h) */
    uint8_t filter;      /* protocol_filter */
} protocol_orientation;

typedef struct {
    float position[3]; /* m, ENU earth frame, from double integration (seed: xweg, yweg) */
    float velocity[3]; /* m/s, ENU earth frame */
    uint32_t flags;    /* reserved, 0 */
} protocol_position;

typedef struct {
    uint8_t firmware_major, firmware_minor, firmware_patch;
    uint8_t filter;           /* protocol_filter */
    uint8_t format;           /* protocol_format */
    uint8_t state;            /* PROTOCOL_STATE_* */
    uint16_t rate_hz;         /* sample rate */
    float gain;               /* the current filter's gain (see the gain command) */
    uint32_t sensor_health;   /* PROTOCOL_HEALTH_* */
    uint32_t dropped_samples; /* samples not processed or not sent since boot */
    uint32_t uptime_ms;       /* since boot, wraps after 49.7 days */
    float gyro_bias[3];       /* rad/s, the calibrated bias being subtracted */
} protocol_status;

/* A command, from a binary command frame or a text line. Only the argument
   of `id` is meaningful; the others are 0. */
typedef struct {
    uint8_t id;           /* protocol_command_id */
    uint8_t filter;       /* FILTER */
    uint8_t format;       /* FORMAT */
    uint16_t rate_hz;     /* RATE */
    uint16_t duration_ms; /* CALIBRATE, 0 = default */
    float gain;           /* GAIN */
} protocol_command;

typedef struct {
    uint16_t command_sequence; /* sequence number of the command frame answered
                                  (0 for a reply to a text command) */
    uint8_t command;           /* protocol_command_id answered */
    uint8_t result;            /* protocol_result */
    uint8_t text_length;       /* 0..PROTOCOL_REPLY_TEXT_MAX */
    char text[PROTOCOL_REPLY_TEXT_MAX]; /* ASCII, not NUL-terminated */
} protocol_command_reply;

/* A decoded frame: header fields and the raw payload. */
typedef struct {
    uint8_t version;
    uint8_t type;
    uint16_t sequence;
    uint32_t timestamp_us;
    uint8_t payload_length;
    uint8_t payload[PROTOCOL_MAX_PAYLOAD];
} protocol_frame;

/* ======================================================================
 * CRC (crc.c) and COBS (cobs.c)
 * ====================================================================== */

/* CRC-16/CCITT-FALSE of data[0..length), continuing from `crc` (start with
   PROTOCOL_CRC16_INIT). */
#define PROTOCOL_CRC16_INIT 0xFFFFu
uint16_t protocol_crc16_update(uint16_t crc, const uint8_t *data, size_t length);
uint16_t protocol_crc16(const uint8_t *data, size_t length);

/* COBS-encode data[0..length) into out (no delimiter). Returns the encoded
   length, or 0 if it would not fit in capacity. Never writes a 0x00. */
size_t protocol_cobs_encode(const uint8_t *data, size_t length, uint8_t *out, size_t capacity);
/* Decode one COBS block sequence (no delimiter) into out. Returns the decoded
   length, or -1 on a malformed input (a 0x00, a block running past the end)
   or when out is too small. */
long protocol_cobs_decode(const uint8_t *data, size_t length, uint8_t *out, size_t capacity);

/* ======================================================================
 * Binary frames: encoding (frames.c, payloads.c)
 * ====================================================================== */

/*
 * Encode one frame onto the wire: COBS(header, payload, CRC) followed by the
 * 0x00 delimiter. Returns the number of bytes written to out, or 0 if the
 * payload is longer than PROTOCOL_MAX_PAYLOAD or out is too small
 * (PROTOCOL_MAX_WIRE_SIZE always suffices). The sender numbers its frames
 * 0, 1, 2, ... (wrapping at 65536), one counter for all frame types.
 * A sender sends one extra 0x00 before its first frame (see docs).
 */
size_t protocol_encode_frame(uint8_t *out, size_t capacity, uint8_t type, uint16_t sequence,
                             uint32_t timestamp_us, const uint8_t *payload, size_t payload_length);

size_t protocol_encode_raw_sample(uint8_t *out, size_t capacity, uint16_t sequence,
                                  uint32_t timestamp_us, const protocol_raw_sample *sample);
size_t protocol_encode_orientation(uint8_t *out, size_t capacity, uint16_t sequence,
                                   uint32_t timestamp_us, const protocol_orientation *orientation);
size_t protocol_encode_position(uint8_t *out, size_t capacity, uint16_t sequence,
                                uint32_t timestamp_us, const protocol_position *position);
size_t protocol_encode_status(uint8_t *out, size_t capacity, uint16_t sequence,
                              uint32_t timestamp_us, const protocol_status *status);
/* Encodes exactly the argument of command->id (see protocol_command_id).
   Returns 0 for an unknown id. */
size_t protocol_encode_command(uint8_t *out, size_t capacity, uint16_t sequence,
                               uint32_t timestamp_us, const protocol_command *command);
/* text_length is clipped to PROTOCOL_REPLY_TEXT_MAX. */
size_t protocol_encode_command_reply(uint8_t *out, size_t capacity, uint16_t sequence,
                                     uint32_t timestamp_us, const protocol_command_reply *reply);

/* Fill a reply from a NUL-terminated text (clipped to PROTOCOL_REPLY_TEXT_MAX). */
void protocol_make_reply(protocol_command_reply *reply, uint16_t command_sequence,
                         uint8_t command, uint8_t result, const char *text);

/* ======================================================================
 * Binary frames: decoding (frames.c, payloads.c)
 * ====================================================================== */

/* What a decoder has counted since init. Every byte that is not a delimiter
   and not part of a delivered frame is in bytes_discarded. */
typedef struct {
    uint32_t frames_ok;       /* frames delivered (unknown types included) */
    uint32_t bytes_discarded; /* bytes of rejected frames (delimiters excluded) */
    uint32_t cobs_errors;     /* a delimiter inside a COBS block */
    uint32_t bad_crc;         /* CRC mismatch */
    uint32_t bad_length;      /* too short, too long, length field wrong, payload short for its type */
    uint32_t bad_version;     /* CRC correct, version != PROTOCOL_VERSION */
    uint32_t unknown_type;    /* delivered, but of a type this decoder does not know */
    uint32_t sequence_gaps;   /* times the sequence number jumped */
    uint32_t frames_lost;     /* sum of the sequence numbers skipped by those jumps */
} protocol_counters;

/* Streaming decoder: bytes in, frames out. 316 bytes, no heap. */
typedef struct {
    uint8_t body[PROTOCOL_MAX_FRAME_SIZE]; /* the frame being decoded */
    uint16_t body_length;                   /* decoded bytes so far */
    uint32_t encoded_length;                /* wire bytes of this frame so far */
    uint8_t block_remaining;                /* data bytes left in the current COBS block */
    uint8_t zero_pending;                   /* a block ended that implies a 0x00, if more follows */
    uint8_t overflow;                       /* frame longer than PROTOCOL_MAX_FRAME_SIZE */
    uint8_t have_sequence;                  /* a frame was delivered: last_sequence is valid */
    uint16_t last_sequence;
    protocol_counters counters;
} protocol_decoder;

typedef enum {
    PROTOCOL_DECODE_PENDING = 0,  /* nothing complete yet (or an empty frame 0x00 0x00) */
    PROTOCOL_DECODE_FRAME = 1,    /* a valid frame was written to *frame */
    PROTOCOL_DECODE_REJECTED = 2  /* a frame ended and was rejected (see counters) */
} protocol_decode_status;

void protocol_decoder_init(protocol_decoder *decoder);
/* Forget a partial frame (counters and sequence tracking are kept). */
void protocol_decoder_reset(protocol_decoder *decoder);
/* Feed one received byte. O(1) except at a delimiter, where the frame's CRC
   is checked (O(frame length)). */
protocol_decode_status protocol_decoder_feed(protocol_decoder *decoder, uint8_t byte,
                                             protocol_frame *frame);

/* Payload readers. Each returns 0, or -1 when frame->type is not the
   expected type or the payload is too short (the decoder already rejects
   short payloads of known types). */
int protocol_read_raw_sample(const protocol_frame *frame, protocol_raw_sample *sample);
int protocol_read_orientation(const protocol_frame *frame, protocol_orientation *orientation);
int protocol_read_position(const protocol_frame *frame, protocol_position *position);
int protocol_read_status(const protocol_frame *frame, protocol_status *status);
int protocol_read_command_reply(const protocol_frame *frame, protocol_command_reply *reply);
/* A command frame: returns PROTOCOL_RESULT_OK, UNKNOWN_COMMAND (unknown id,
   command->id still set) or BAD_ARGUMENT (argument missing or out of
   range: filter / format value unknown, rate 0). */
protocol_result protocol_read_command(const protocol_frame *frame, protocol_command *command);

/* ======================================================================
 * Text mode: output (text_format.c)
 * ====================================================================== */

/* Decimal places of the text line's fields. */
#define PROTOCOL_TEXT_ANGLE_DECIMALS 2u       /* roll, nick, gier: degrees */
#define PROTOCOL_TEXT_TEMPERATURE_DECIMALS 1u /* temp: degC */
#define PROTOCOL_TEXT_DISTANCE_DECIMALS 3u    /* xweg, yweg: m */
/* Longest output line including CR LF and a terminating NUL. */
#define PROTOCOL_TEXT_LINE_MAX 128u
/* The header line printed before a stream of text lines (with CR LF). */
#define PROTOCOL_TEXT_HEADER "# roll;\tnick;\tgier;\ttemp;\txweg;\tyweg\r\n"

/* One text line's values (degrees, degC, metres). */
typedef struct {
    float roll_deg, pitch_deg, yaw_deg;
    float temperature_c;
    float x_m, y_m;
} protocol_text_sample;

/*
 * Fixed-point decimal of value with `decimals` (0..6) places, written to out
 * and NUL-terminated: '-' for negatives, no '+', at least one integer digit,
 * no exponent. The value is scaled by 10^decimals in float arithmetic and
 * rounded half away from zero; a result that rounds to zero has no sign.
 * NaN gives "nan"; +-Inf and magnitudes with |scaled| >= 2^31 give "inf" /
 * "-inf". Returns the length (without NUL), or 0 if out is too small
 * (24 bytes always suffice).
 */
size_t protocol_format_fixed(char *out, size_t capacity, float value, unsigned decimals);
/* "roll;\tnick;\tgier;\ttemp;\txweg;\tyweg\r\n", NUL-terminated. Returns the
   length, or 0 if out is too small (PROTOCOL_TEXT_LINE_MAX suffices). */
size_t protocol_format_text_line(char *out, size_t capacity, const protocol_text_sample *sample);
/* "# <result>[ <command>][: <text>]\r\n", e.g. "# ok rate\r\n",
   "# bad-argument gain: must be >= 0\r\n", "# unknown-command: fly" (the
   command word is left out for PROTOCOL_COMMAND_NONE or an unknown id).
   text may be NULL or empty (no ": " then). The text is
   clipped so that the line fits; returns the length, 0 if capacity < 32. */
size_t protocol_format_reply_line(char *out, size_t capacity, uint8_t result, uint8_t command,
                                  const char *text);
/* The status as reply text (no '#', no line end), e.g.
   "firmware 0.1.0 filter madgwick gain 0.1000 rate 100 format text state 0x01
    health 0x0000001f dropped 0 uptime 12.345 bias 0.00120 -0.00030 0.00040"
   (one line). Returns the length, 0 if out is too small (200 suffices). */
size_t protocol_format_status_text(char *out, size_t capacity, const protocol_status *status);

/* Names used in text mode ("madgwick", "binary", "gain", "bad-argument");
   "?" for an unknown value. */
const char *protocol_filter_name(uint8_t filter);
const char *protocol_format_name(uint8_t format);
const char *protocol_command_name(uint8_t command);
const char *protocol_result_name(uint8_t result);

/* ======================================================================
 * Text mode: commands typed in a terminal (text_commands.c)
 * ====================================================================== */

/* Longest command line kept (characters, without line end). */
#define PROTOCOL_COMMAND_LINE_MAX 63u

/* Collects received bytes into command lines, and skips binary frames. */
typedef struct {
    char line[PROTOCOL_COMMAND_LINE_MAX + 1u]; /* NUL-terminated when a line is ready */
    uint8_t length;
    uint8_t overlong; /* more than PROTOCOL_COMMAND_LINE_MAX characters */
    uint8_t garbage;  /* a byte that is not text (control other than TAB/BS/DEL, >= 0x80) */
    uint8_t complete; /* the last byte ended a line: the next byte starts a new one */
    uint8_t mode;     /* private: text, after a 0x00, or inside a binary frame */
    uint8_t held;     /* private: the byte after a 0x00, until the next one decides */
    uint16_t binary_length; /* private: bytes skipped in the current binary frame */
    uint32_t lines_overlong;
    uint32_t lines_garbage;
    uint32_t binary_frames; /* binary frames skipped */
} protocol_line_reader;

typedef enum {
    PROTOCOL_LINE_PENDING = 0,  /* no line complete */
    PROTOCOL_LINE_READY = 1,    /* reader->line holds a line (maybe empty) */
    PROTOCOL_LINE_OVERLONG = 2, /* a line ended that was too long: discarded */
    PROTOCOL_LINE_GARBAGE = 3   /* a line ended that held non-text bytes: discarded */
} protocol_line_status;

void protocol_line_reader_init(protocol_line_reader *reader);
/*
 * Feed one received byte. CR or LF ends a line (CR LF gives one line and an
 * empty one, which parses as no command). BS (0x08) and DEL (0x7F) erase the
 * last character. A line holding any other control byte or a byte >= 0x80
 * is discarded (GARBAGE). 0x00 drops the partial line; when the byte after
 * the next one is 0x01 (the version byte of a binary frame: 0x00, COBS code,
 * 0x01), everything up to the next 0x00 is a binary frame and skipped, so
 * that binary commands (which the host sends as 0x00 frame 0x00) never reach
 * the text parser, even when they contain CR or LF bytes. A skipped frame
 * ends after PROTOCOL_MAX_WIRE_SIZE bytes at the latest, so that noise
 * cannot lock out a terminal.
 */
protocol_line_status protocol_line_reader_feed(protocol_line_reader *reader, uint8_t byte);

/*
 * Parse one command line (length bytes, need not be NUL-terminated), e.g.
 * "filter madgwick", "GAIN 0.1", "  rate 100 ", "calibrate 5". Keywords are
 * case-insensitive; spaces and tabs separate words. A blank line or one
 * starting with '#' gives PROTOCOL_RESULT_OK with command->id = NONE.
 * Returns OK, UNKNOWN_COMMAND, or BAD_ARGUMENT (command->id is then the
 * command recognised, its arguments 0). Numbers: "[+|-]digits[.digits]",
 * at most 9 significant and 10 fraction digits, no exponent; a gain is the
 * binary32 nearest to the decimal (as a correct strtof) and must be >= 0;
 * calibrate seconds become whole ms (half up), 1..65535; rate 1..65535.
 * Never reads beyond line[length - 1]. See docs/protocol.md.
 */
protocol_result protocol_parse_text_command(const char *line, size_t length,
                                            protocol_command *command);

#ifdef __cplusplus
}
#endif

#endif /* IMUFUSE_PROTOCOL_H */
