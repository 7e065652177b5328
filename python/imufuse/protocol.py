"""The serial protocol between the imufuse board and host tools (docs/protocol.md).

Pure Python (no compiled extension, no numpy), so that host tools with pyserial, the
board simulator and the QEMU end-to-end test can all use it. It behaves exactly like
the firmware's C implementation (firmware/protocol/); tests/vectors/ keeps the two equal.

Binary mode::

    from imufuse import protocol
    decoder = protocol.Decoder()
    for frame in decoder.feed(serial_port.read(4096)):
        if isinstance(frame, protocol.RawSample): ...
    decoder.counters.frames_lost

    serial_port.write(protocol.encode_command(protocol.Command(protocol.CommandId.RATE, rate_hz=200), sequence=0))

Text mode::

    reader = protocol.TextReader()
    for item in reader.feed(serial_port.read(4096)):   # TextSample / TextComment / TextReply
        ...
    serial_port.write(protocol.format_text_command(protocol.Command(protocol.CommandId.GAIN, gain=0.1)).encode())
"""
from __future__ import annotations

import binascii
import enum
import math
import struct
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple, Union

# ----------------------------------------------------------------------------
# Constants (the same names and values as firmware/protocol/protocol.h)
# ----------------------------------------------------------------------------

VERSION = 1
HEADER_SIZE = 9
CRC_SIZE = 2
MAX_PAYLOAD = 255
MIN_FRAME_SIZE = HEADER_SIZE + CRC_SIZE
MAX_FRAME_SIZE = HEADER_SIZE + MAX_PAYLOAD + CRC_SIZE


def cobs_max_encoded(length: int) -> int:
    """Upper bound of the COBS encoding of `length` bytes (without the delimiter)."""
    return length + length // 254 + 1


MAX_WIRE_SIZE = cobs_max_encoded(MAX_FRAME_SIZE) + 1
CRC16_INIT = 0xFFFF
CRC16_CHECK = 0x29B1  # CRC-16/CCITT-FALSE of b"123456789"

RAW_SAMPLE_SIZE = 44
ORIENTATION_SIZE = 21
STATUS_SIZE = 36
POSITION_SIZE = 28
COMMAND_MIN_SIZE = 1
COMMAND_REPLY_MIN_SIZE = 4
REPLY_TEXT_MAX = MAX_PAYLOAD - COMMAND_REPLY_MIN_SIZE
CALIBRATE_DEFAULT_MS = 5000

TEXT_ANGLE_DECIMALS = 2
TEXT_TEMPERATURE_DECIMALS = 1
TEXT_DISTANCE_DECIMALS = 3
TEXT_HEADER = "# roll;\tnick;\tgier;\ttemp;\txweg;\tyweg\r\n"
COMMAND_LINE_MAX = 63


class FrameType(enum.IntEnum):
    RAW_SAMPLE = 0x01
    ORIENTATION = 0x02
    STATUS = 0x03
    POSITION = 0x04
    COMMAND = 0x10
    COMMAND_REPLY = 0x11


class Filter(enum.IntEnum):
    CLASSIC = 0
    COMPLEMENTARY = 1
    MADGWICK = 2
    MAHONY = 3


class OutputFormat(enum.IntEnum):
    TEXT = 0
    BINARY = 1


class CommandId(enum.IntEnum):
    NONE = 0x00
    FILTER = 0x01
    GAIN = 0x02
    RATE = 0x03
    FORMAT = 0x04
    START = 0x05
    STOP = 0x06
    CALIBRATE = 0x07
    SAVE = 0x08
    STATUS = 0x09
    RESET = 0x0A
    HELP = 0x0B


class Result(enum.IntEnum):
    OK = 0
    IN_PROGRESS = 1
    UNKNOWN_COMMAND = 2
    BAD_ARGUMENT = 3
    BUSY = 4
    FAILED = 5
    UNSUPPORTED = 6


class RawFlag(enum.IntFlag):
    GYRO_INVALID = 1 << 0
    ACCELEROMETER_INVALID = 1 << 1
    MAGNETOMETER_INVALID = 1 << 2
    TEMPERATURE_INVALID = 1 << 3
    GYRO_SATURATED = 1 << 4
    ACCELEROMETER_SATURATED = 1 << 5
    MAGNETOMETER_SATURATED = 1 << 6
    GYRO_BIAS_REMOVED = 1 << 7
    MAGNETOMETER_STALE = 1 << 8
    SIMULATED = 1 << 9


class State(enum.IntFlag):
    STREAMING = 1 << 0
    CALIBRATING = 1 << 1
    SETTINGS_UNSAVED = 1 << 2


class Health(enum.IntFlag):
    GYRO_OK = 1 << 0
    ACCELEROMETER_OK = 1 << 1
    MAGNETOMETER_OK = 1 << 2
    TEMPERATURE_OK = 1 << 3
    GYRO_BIAS_CALIBRATED = 1 << 4
    SETTINGS_FROM_FLASH = 1 << 5
    SIMULATED = 1 << 6


# Names used in text mode, indexed by the enum values.
FILTER_NAMES = ("classic", "complementary", "madgwick", "mahony")
FORMAT_NAMES = ("text", "binary")
COMMAND_NAMES = ("none", "filter", "gain", "rate", "format", "start", "stop", "calibrate",
                 "save", "status", "reset", "help")
RESULT_NAMES = ("ok", "in-progress", "unknown-command", "bad-argument", "busy", "failed",
                "unsupported")


def _name(names: Sequence[str], value: int) -> str:
    return names[value] if 0 <= value < len(names) else "?"


class ProtocolError(ValueError):
    """A frame or line that cannot be encoded or parsed."""


# ----------------------------------------------------------------------------
# binary32 arithmetic, so that Python rounds exactly like the C float code
# ----------------------------------------------------------------------------

_F32 = struct.Struct("<f")
FLOAT32_MAX = 3.4028234663852886e38  # the largest finite binary32 (C's FLT_MAX)


def float32(x: float) -> float:
    """x rounded to IEEE-754 binary32 (round to nearest even), as a Python float.
    Values beyond the binary32 range become +-inf, as a C cast does."""
    try:
        return _F32.unpack(_F32.pack(x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


# ----------------------------------------------------------------------------
# CRC-16/CCITT-FALSE and COBS
# ----------------------------------------------------------------------------

def crc16(data: bytes, crc: int = CRC16_INIT) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, MSB first, no reflection, xorout 0.

    binascii.crc_hqx is this CRC (the CCITT polynomial, MSB first, no final xor) with
    a caller-given start value, computed in C: the pure-Python shift register would
    be the decoder's bottleneck."""
    return binascii.crc_hqx(data, crc)


def cobs_encode(data: bytes) -> bytes:
    """COBS (Cheshire & Baker 1999) without the delimiter; a 254-byte block at the
    end is followed by the empty block 0x01, as in the paper's encoder."""
    out = bytearray()
    for piece in bytes(data).split(b"\x00"):
        # Each piece was followed by a 0x00 (but the last one): full 254-byte blocks
        # first, then the rest, whose code also stands for that 0x00.
        while len(piece) >= 254:
            out.append(0xFF)
            out += piece[:254]
            piece = piece[254:]
        out.append(len(piece) + 1)
        out += piece
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Inverse of cobs_encode (also accepts the form without the final 0x01).
    Raises ProtocolError on a 0x00 or a block that runs past the end.

    Walks the code bytes only: each code byte after the first becomes the 0x00 that
    the previous block stands for, or is dropped after a 0xFF block."""
    data = bytes(data)
    if 0 in data:
        raise ProtocolError("0x00 inside COBS data")
    out = bytearray(data)
    dropped = [0]  # the first code byte stands for nothing
    position, length = 0, len(data)
    while position < length:
        code = data[position]
        following = position + code
        if following > length:
            raise ProtocolError("malformed COBS data: a block runs past the end")
        if following == length:
            break
        if code == 0xFF:
            dropped.append(following)
        else:
            out[following] = 0
        position = following
    if len(dropped) == 1:
        return bytes(out[1:])
    dropped.append(length)
    return b"".join(bytes(out[a + 1:b]) for a, b in zip(dropped, dropped[1:]))


# ----------------------------------------------------------------------------
# Frames
# ----------------------------------------------------------------------------

@dataclass
class RawSample:
    """Type 0x01: one sensor sample. Invalid fields hold NaN and are flagged."""
    gyro: Tuple[float, float, float]            # rad/s, sensor frame
    accelerometer: Tuple[float, float, float]   # m/s^2
    magnetometer: Tuple[float, float, float]    # uT
    temperature: float                          # degC
    flags: int = 0                              # RawFlag
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class Orientation:
    """Type 0x02: the filter's orientation, [w x y z] sensor -> ENU earth."""
    quaternion: Tuple[float, float, float, float]
    flags: int = 0          # the core's IMUFUSE_FLAG_* bits
    filter: int = Filter.COMPLEMENTARY
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class Position:
    """Type 0x04: displacement by double integration (the seed's xweg, yweg), ENU."""
    position: Tuple[float, float, float]  # m
    velocity: Tuple[float, float, float]  # m/s
    flags: int = 0
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class Status:
    """Type 0x03: what the board is doing."""
    firmware_version: Tuple[int, int, int]
    filter: int
    format: int
    state: int              # State
    rate_hz: int
    gain: float
    sensor_health: int      # Health
    dropped_samples: int
    uptime_ms: int
    gyro_bias: Tuple[float, float, float]  # rad/s
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class Command:
    """Type 0x10 (host -> board), or a text command line. Only the argument of
    `command` is used. `result` is how the command was read (Result.OK when valid)."""
    command: int
    filter: int = 0
    format: int = 0
    rate_hz: int = 0
    duration_ms: int = 0   # calibrate: 0 = the default 5000 ms
    gain: float = 0.0
    result: int = Result.OK
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class CommandReply:
    """Type 0x11 (board -> host): the answer to the command frame `command_sequence`."""
    command_sequence: int
    command: int
    result: int
    text: str = ""
    sequence: int = 0
    timestamp_us: int = 0


@dataclass
class UnknownFrame:
    """A valid frame of a type this decoder does not know (a newer board)."""
    type: int
    payload: bytes
    sequence: int = 0
    timestamp_us: int = 0


Frame = Union[RawSample, Orientation, Position, Status, Command, CommandReply, UnknownFrame]

_HEADER = struct.Struct("<BBHIB")
_RAW_SAMPLE = struct.Struct("<10fI")
_ORIENTATION = struct.Struct("<4fIB")
_POSITION = struct.Struct("<6fI")
_STATUS = struct.Struct("<6BHfIII3f")
_REPLY_HEAD = struct.Struct("<HBB")

_MINIMUM_PAYLOAD = {
    FrameType.RAW_SAMPLE: RAW_SAMPLE_SIZE,
    FrameType.ORIENTATION: ORIENTATION_SIZE,
    FrameType.STATUS: STATUS_SIZE,
    FrameType.POSITION: POSITION_SIZE,
    FrameType.COMMAND: COMMAND_MIN_SIZE,
    FrameType.COMMAND_REPLY: COMMAND_REPLY_MIN_SIZE,
}

# The argument layout after the command id byte.
_COMMAND_ARGUMENT = {
    CommandId.FILTER: ("filter", "<B"),
    CommandId.FORMAT: ("format", "<B"),
    CommandId.RATE: ("rate_hz", "<H"),
    CommandId.CALIBRATE: ("duration_ms", "<H"),
    CommandId.GAIN: ("gain", "<f"),
    CommandId.START: None,
    CommandId.STOP: None,
    CommandId.SAVE: None,
    CommandId.STATUS: None,
    CommandId.RESET: None,
    CommandId.HELP: None,
}


def encode_frame(frame_type: int, payload: bytes, sequence: int, timestamp_us: int) -> bytes:
    """COBS(header, payload, CRC) + 0x00, ready for the wire."""
    if len(payload) > MAX_PAYLOAD:
        raise ProtocolError(f"payload of {len(payload)} bytes > {MAX_PAYLOAD}")
    body = _HEADER.pack(VERSION, frame_type, sequence & 0xFFFF, timestamp_us & 0xFFFFFFFF,
                        len(payload)) + bytes(payload)
    body += struct.pack("<H", crc16(body))
    return cobs_encode(body) + b"\x00"


def command_payload(command: Command) -> bytes:
    """The payload of a command frame (id + the argument of that id)."""
    try:
        layout = _COMMAND_ARGUMENT[CommandId(command.command)]
    except (ValueError, KeyError):
        raise ProtocolError(f"unknown command id {command.command}") from None
    payload = bytes([command.command])
    if layout is not None:
        name, fmt = layout
        payload += struct.pack(fmt, getattr(command, name))
    return payload


def payload_of(frame: Frame) -> Tuple[int, bytes]:
    """(frame type, payload bytes) of a frame object."""
    if isinstance(frame, RawSample):
        return FrameType.RAW_SAMPLE, _RAW_SAMPLE.pack(*frame.gyro, *frame.accelerometer,
                                                      *frame.magnetometer, frame.temperature,
                                                      frame.flags)
    if isinstance(frame, Orientation):
        return FrameType.ORIENTATION, _ORIENTATION.pack(*frame.quaternion, frame.flags,
                                                        frame.filter)
    if isinstance(frame, Position):
        return FrameType.POSITION, _POSITION.pack(*frame.position, *frame.velocity, frame.flags)
    if isinstance(frame, Status):
        return FrameType.STATUS, _STATUS.pack(*frame.firmware_version, frame.filter, frame.format,
                                              frame.state, frame.rate_hz, frame.gain,
                                              frame.sensor_health, frame.dropped_samples,
                                              frame.uptime_ms, *frame.gyro_bias)
    if isinstance(frame, Command):
        return FrameType.COMMAND, command_payload(frame)
    if isinstance(frame, CommandReply):
        text = frame.text.encode("ascii", "replace")[:REPLY_TEXT_MAX]
        return FrameType.COMMAND_REPLY, _REPLY_HEAD.pack(frame.command_sequence, frame.command,
                                                         frame.result) + text
    if isinstance(frame, UnknownFrame):
        return frame.type, bytes(frame.payload)
    raise TypeError(f"not a protocol frame: {frame!r}")


def encode(frame: Frame, sequence: Optional[int] = None,
           timestamp_us: Optional[int] = None) -> bytes:
    """The wire bytes of a frame object; sequence and timestamp default to the
    frame's own fields."""
    frame_type, payload = payload_of(frame)
    return encode_frame(frame_type, payload,
                        frame.sequence if sequence is None else sequence,
                        frame.timestamp_us if timestamp_us is None else timestamp_us)


def encode_command(command: Command, sequence: int, timestamp_us: int = 0) -> bytes:
    """A command frame, preceded by 0x00 so that the board's decoder starts a
    fresh frame whatever it received before (typed text, noise)."""
    return b"\x00" + encode(command, sequence, timestamp_us)


def _check_command(command: Command) -> int:
    """The same range rules as the C reader and the text parser."""
    c = command.command
    if c == CommandId.FILTER and not 0 <= command.filter < len(FILTER_NAMES):
        return Result.BAD_ARGUMENT
    if c == CommandId.FORMAT and not 0 <= command.format < len(FORMAT_NAMES):
        return Result.BAD_ARGUMENT
    if c == CommandId.RATE and command.rate_hz == 0:
        return Result.BAD_ARGUMENT
    if c == CommandId.GAIN and not (0.0 <= command.gain <= FLOAT32_MAX):
        return Result.BAD_ARGUMENT
    return Result.OK


def read_command(payload: bytes) -> Command:
    """A command frame's payload -> Command, with `result` UNKNOWN_COMMAND or
    BAD_ARGUMENT when it is unusable (like protocol_read_command in C)."""
    if len(payload) < 1:
        return Command(CommandId.NONE, result=Result.BAD_ARGUMENT)
    command_id = payload[0]
    try:
        layout = _COMMAND_ARGUMENT[CommandId(command_id)]
    except (ValueError, KeyError):
        return Command(command_id, result=Result.UNKNOWN_COMMAND)
    command = Command(command_id)
    if layout is not None:
        name, fmt = layout
        size = struct.calcsize(fmt)
        if len(payload) < 1 + size:
            command.result = Result.BAD_ARGUMENT
            return command
        setattr(command, name, struct.unpack_from(fmt, payload, 1)[0])
    command.result = _check_command(command)
    return command


def _triple(values: Sequence[float]) -> Tuple[float, float, float]:
    return (values[0], values[1], values[2])


def read_frame(frame_type: int, payload: bytes, sequence: int = 0,
               timestamp_us: int = 0) -> Frame:
    """A frame object from its type and payload (extra trailing bytes ignored).
    Raises ProtocolError when the payload is too short for the type."""
    minimum = _MINIMUM_PAYLOAD.get(frame_type)
    if minimum is None:
        return UnknownFrame(frame_type, bytes(payload), sequence, timestamp_us)
    if len(payload) < minimum:
        raise ProtocolError(f"payload of {len(payload)} bytes too short for type {frame_type}")
    header = dict(sequence=sequence, timestamp_us=timestamp_us)
    if frame_type == FrameType.RAW_SAMPLE:
        v = _RAW_SAMPLE.unpack_from(payload)
        return RawSample(_triple(v[0:3]), _triple(v[3:6]), _triple(v[6:9]), v[9], v[10], **header)
    if frame_type == FrameType.ORIENTATION:
        v = _ORIENTATION.unpack_from(payload)
        return Orientation(tuple(v[0:4]), v[4], v[5], **header)
    if frame_type == FrameType.POSITION:
        v = _POSITION.unpack_from(payload)
        return Position(_triple(v[0:3]), _triple(v[3:6]), v[6], **header)
    if frame_type == FrameType.STATUS:
        v = _STATUS.unpack_from(payload)
        return Status(tuple(v[0:3]), v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10],
                      _triple(v[11:14]), **header)
    if frame_type == FrameType.COMMAND:
        command = read_command(payload)
        command.sequence, command.timestamp_us = sequence, timestamp_us
        return command
    command_sequence, command, result = _REPLY_HEAD.unpack_from(payload)
    text = bytes(payload[COMMAND_REPLY_MIN_SIZE:]).decode("ascii", "replace")
    return CommandReply(command_sequence, command, result, text, **header)


# ----------------------------------------------------------------------------
# Streaming decoder
# ----------------------------------------------------------------------------

@dataclass
class DecoderCounters:
    """The same counters, with the same meaning, as protocol_counters in C."""
    frames_ok: int = 0
    bytes_discarded: int = 0
    cobs_errors: int = 0
    bad_crc: int = 0
    bad_length: int = 0
    bad_version: int = 0
    unknown_type: int = 0
    sequence_gaps: int = 0
    frames_lost: int = 0


class Decoder:
    """Bytes in, frames out, resynchronising at every 0x00.

    feed() may be given any chunking of the stream; a frame split across calls
    is kept until its delimiter arrives. Rejected frames are counted in
    `counters`, with the checks in the order of docs/protocol.md, so that the
    counts equal those of the C decoder on any input. Memory is bounded: a
    frame that grows past the longest possible one is only walked through
    (its COBS block structure tracked, to tell a COBS error from a length
    error as the C decoder does) until its delimiter."""

    # Longer encoded frames always decode to more than MAX_FRAME_SIZE bytes.
    _ENCODED_LIMIT = cobs_max_encoded(MAX_FRAME_SIZE)

    def __init__(self) -> None:
        self.counters = DecoderCounters()
        self._last_sequence: Optional[int] = None
        self.reset()

    def reset(self) -> None:
        """Forget a partial frame (counters and sequence tracking are kept)."""
        self._pending = bytearray()
        self._overflow = False
        self._overflow_length = 0
        self._block_remaining = 0

    def feed(self, data: bytes) -> List[Frame]:
        data = bytes(data)
        frames: List[Frame] = []
        start = 0
        while start <= len(data):
            end = data.find(b"\x00", start)
            segment = data[start:] if end < 0 else data[start:end]
            self._add(segment)
            if end < 0:
                break
            frame = self._end_of_frame()
            if frame is not None:
                frames.append(frame)
            start = end + 1
        return frames

    def _add(self, segment: bytes) -> None:
        if not self._overflow:
            self._pending += segment
            if len(self._pending) <= self._ENCODED_LIMIT:
                return
            self._overflow = True
            segment = bytes(self._pending)
            self._pending.clear()
        self._overflow_length += len(segment)
        remaining = self._block_remaining
        for byte in segment:  # the COBS block structure: code byte, then code - 1 bytes
            remaining = byte - 1 if remaining == 0 else remaining - 1
        self._block_remaining = remaining

    def _end_of_frame(self) -> Optional[Frame]:
        encoded = bytes(self._pending)
        overflow, overflow_length = self._overflow, self._overflow_length
        cobs_error = overflow and self._block_remaining != 0
        self.reset()
        if not encoded and not overflow:
            return None  # 0x00 0x00: an empty frame, padding
        if overflow:
            if cobs_error:
                self.counters.cobs_errors += 1
            else:
                self.counters.bad_length += 1
            self.counters.bytes_discarded += overflow_length
            return None
        frame = self._accept(encoded)
        if frame is None:
            self.counters.bytes_discarded += len(encoded)
            return None
        self.counters.frames_ok += 1
        self._track_sequence(frame.sequence)
        return frame

    def _accept(self, encoded: bytes) -> Optional[Frame]:
        c = self.counters
        body = _cobs_decode_lenient(encoded)
        if body is None:
            c.cobs_errors += 1
            return None
        if len(body) < MIN_FRAME_SIZE or len(body) > MAX_FRAME_SIZE:
            c.bad_length += 1
            return None
        if crc16(body[:-CRC_SIZE]) != struct.unpack_from("<H", body, len(body) - CRC_SIZE)[0]:
            c.bad_crc += 1
            return None
        version, frame_type, sequence, timestamp_us, payload_length = _HEADER.unpack_from(body)
        if payload_length != len(body) - MIN_FRAME_SIZE:
            c.bad_length += 1
            return None
        if version != VERSION:
            c.bad_version += 1
            return None
        minimum = _MINIMUM_PAYLOAD.get(frame_type)
        if minimum is not None and payload_length < minimum:
            c.bad_length += 1
            return None
        if minimum is None:
            c.unknown_type += 1
        payload = body[HEADER_SIZE:HEADER_SIZE + payload_length]
        return read_frame(frame_type, payload, sequence, timestamp_us)

    def _track_sequence(self, sequence: int) -> None:
        if self._last_sequence is not None:
            expected = (self._last_sequence + 1) & 0xFFFF
            if sequence != expected:
                self.counters.sequence_gaps += 1
                self.counters.frames_lost += (sequence - expected) & 0xFFFF
        self._last_sequence = sequence


def _cobs_decode_lenient(encoded: bytes) -> Optional[bytes]:
    """COBS decode of a frame without its delimiter, or None when a block runs
    past the end (the only COBS error once 0x00 is the delimiter)."""
    try:
        return cobs_decode(encoded)
    except ProtocolError:
        return None


class TimestampUnwrapper:
    """Board timestamps (u32 microseconds, wrapping every 71.6 minutes) to seconds
    since the first one, for recordings of any length. Each step is taken as
    (t - previous) mod 2^32, as docs/protocol.md prescribes, so one wrap between
    two frames is harmless; a gap of more than 71.6 minutes cannot be seen."""

    def __init__(self) -> None:
        self._previous: Optional[int] = None
        self._elapsed_us = 0

    def seconds(self, timestamp_us: int) -> float:
        if self._previous is not None:
            self._elapsed_us += (timestamp_us - self._previous) & 0xFFFFFFFF
        self._previous = timestamp_us & 0xFFFFFFFF
        return self._elapsed_us * 1e-6


# ----------------------------------------------------------------------------
# Text mode: output
# ----------------------------------------------------------------------------

def format_fixed(value: float, decimals: int) -> str:
    """Exactly what protocol_format_fixed() prints for the binary32 value (see
    docs/protocol.md): scaled in binary32, rounded half away from zero."""
    if not 0 <= decimals <= 6:
        raise ValueError("decimals must be 0..6")
    v = float32(value)
    if math.isnan(v):
        return "nan"
    negative = v < 0
    scaled = float32(abs(v) * 10.0 ** decimals)  # the product is exact in double
    if not scaled < 2147483648.0:
        return "-inf" if negative else "inf"
    integer = int(scaled)
    if scaled - integer >= 0.5:
        integer += 1
    digits = str(integer).rjust(decimals + 1, "0")
    if decimals:
        digits = digits[:-decimals] + "." + digits[-decimals:]
    return ("-" if negative and integer else "") + digits


@dataclass
class TextSample:
    """One data line of text mode (the seed's names in comments)."""
    roll: float         # roll, degrees
    pitch: float        # nick, degrees
    yaw: float          # gier, degrees
    temperature: float  # temp, degC
    x: float            # xweg, m
    y: float            # yweg, m


@dataclass
class TextComment:
    """A '#' line that is not a reply (the header, a banner, a note)."""
    text: str


@dataclass
class TextReply:
    """'# <result>[ <command>][: <text>]' - the answer to a text command."""
    result: int
    command: int
    text: str = ""


TextLine = Union[TextSample, TextComment, TextReply]

_TEXT_DECIMALS = (TEXT_ANGLE_DECIMALS,) * 3 + (TEXT_TEMPERATURE_DECIMALS,) + \
    (TEXT_DISTANCE_DECIMALS,) * 2


def format_text_line(sample: TextSample) -> str:
    """'roll;\\tnick;\\tgier;\\ttemp;\\txweg;\\tyweg\\r\\n', as the firmware prints it."""
    values = (sample.roll, sample.pitch, sample.yaw, sample.temperature, sample.x, sample.y)
    return ";\t".join(format_fixed(v, d) for v, d in zip(values, _TEXT_DECIMALS)) + "\r\n"


def format_reply_line(result: int, command: int, text: str = "") -> str:
    """'# ok rate\\r\\n' etc., as protocol_format_reply_line() with room for any text."""
    line = "# " + _name(RESULT_NAMES, result)
    if 0 < command < len(COMMAND_NAMES):
        line += " " + COMMAND_NAMES[command]
    if text:
        line += ": " + "".join(ch if " " <= ch <= "~" else "?" for ch in text)
    return line + "\r\n"


def format_status_text(status: Status) -> str:
    """The status as one line of text, as protocol_format_status_text()."""
    major, minor, patch = status.firmware_version
    bias = " ".join(format_fixed(b, 5) for b in status.gyro_bias)
    uptime = str(status.uptime_ms).rjust(4, "0")
    return (f"firmware {major}.{minor}.{patch} filter {_name(FILTER_NAMES, status.filter)} "
            f"gain {format_fixed(status.gain, 4)} rate {status.rate_hz} "
            f"format {_name(FORMAT_NAMES, status.format)} state 0x{status.state:02x} "
            f"health 0x{status.sensor_health:08x} dropped {status.dropped_samples} "
            f"uptime {uptime[:-3]}.{uptime[-3:]} bias {bias}")


# ----------------------------------------------------------------------------
# Text mode: reading what the board prints
# ----------------------------------------------------------------------------

def _parse_number(text: str) -> float:
    t = text.strip()
    if t in ("nan", "inf", "-inf"):
        return float(t)
    if not t or not all(ch in "0123456789.-+" for ch in t):
        raise ProtocolError(f"not a number: {text!r}")
    try:
        return float(t)
    except ValueError:
        raise ProtocolError(f"not a number: {text!r}") from None


def _parse_reply(body: str) -> Optional[TextReply]:
    head, _, text = body.partition(": ")
    words = head.split(" ")
    if not words or words[0] not in RESULT_NAMES or len(words) > 2:
        return None
    command = CommandId.NONE
    if len(words) == 2:
        if words[1] not in COMMAND_NAMES:
            return None
        command = COMMAND_NAMES.index(words[1])
    return TextReply(RESULT_NAMES.index(words[0]), command, text)


def parse_text_line(line: str) -> TextLine:
    """One line the board printed (with or without its CR LF).

    Data lines are 6 numbers separated by ';' and any spaces or tabs (the seed
    printed '; '), a trailing ';' is allowed. Raises ProtocolError otherwise."""
    stripped = line.strip("\r\n")
    if stripped.startswith("#"):
        body = stripped[1:].strip()
        reply = _parse_reply(body)
        return reply if reply is not None else TextComment(body)
    fields = stripped.split(";")
    if len(fields) == 7 and fields[6].strip() == "":
        fields = fields[:6]
    if len(fields) != 6:
        raise ProtocolError(f"expected 6 fields, got {len(fields)}: {line!r}")
    return TextSample(*(_parse_number(f) for f in fields))


@dataclass
class TextReaderCounters:
    lines_ok: int = 0        # data lines
    comments: int = 0        # comment and reply lines
    lines_bad: int = 0       # lines that are neither
    bytes_discarded: int = 0  # bytes of bad lines, and 0x00 / non-text bytes


class TextReader:
    """Bytes of text mode in, TextSample / TextComment / TextReply out.

    Lines end at LF (a CR before it is dropped; a lone CR also ends a line).
    A line holding a byte that is not text (a binary frame seen while in text
    mode) is counted as bad, never parsed."""

    MAX_LINE = 512

    def __init__(self) -> None:
        self.counters = TextReaderCounters()
        self._line = bytearray()
        self._after_cr = False

    def feed(self, data: bytes) -> List[TextLine]:
        out: List[TextLine] = []
        for byte in data:
            if byte == 0x0A and self._after_cr:
                self._after_cr = False  # the LF of a CR LF
                continue
            self._after_cr = byte == 0x0D
            if byte in (0x0A, 0x0D):
                item = self._end_line()
                if item is not None:
                    out.append(item)
            elif len(self._line) <= self.MAX_LINE:
                self._line.append(byte)
        return out

    def _end_line(self) -> Optional[TextLine]:
        raw = bytes(self._line)
        self._line.clear()
        if not raw:
            return None
        good = len(raw) <= self.MAX_LINE and all(b == 0x09 or 0x20 <= b <= 0x7E for b in raw)
        if good:
            try:
                item = parse_text_line(raw.decode("ascii"))
            except ProtocolError:
                good = False
        if not good:
            self.counters.lines_bad += 1
            self.counters.bytes_discarded += len(raw)
            return None
        if isinstance(item, TextSample):
            self.counters.lines_ok += 1
        else:
            self.counters.comments += 1
        return item


# ----------------------------------------------------------------------------
# Text mode: commands (what a user types; parsed on the board)
# ----------------------------------------------------------------------------

class LineStatus(enum.IntEnum):
    PENDING = 0
    READY = 1
    OVERLONG = 2
    GARBAGE = 3


@dataclass
class LineEvent:
    status: int      # LineStatus (never PENDING)
    line: str = ""   # the line, for READY


class CommandLineReader:
    """What the board does with the bytes it receives, as protocol_line_reader in C:
    typed command lines out; binary frames (0x00, code, 0x01 ...) skipped up to the
    next 0x00; lines with non-text bytes or longer than COMMAND_LINE_MAX dropped.
    For a board simulator that, like the firmware, accepts both kinds of input."""

    _TEXT, _AFTER_DELIMITER, _HOLDING, _BINARY = range(4)

    def __init__(self) -> None:
        self.lines_overlong = 0
        self.lines_garbage = 0
        self.binary_frames = 0
        self._mode = self._TEXT
        self._held = 0
        self._binary_length = 0
        self._start_line()

    def _start_line(self) -> None:
        self._line = bytearray()
        self._overlong = False
        self._garbage = False

    def _end_line(self) -> LineEvent:
        line = bytes(self._line)
        overlong, garbage = self._overlong, self._garbage
        self._start_line()
        if garbage:
            self.lines_garbage += 1
            return LineEvent(LineStatus.GARBAGE)
        if overlong:
            self.lines_overlong += 1
            return LineEvent(LineStatus.OVERLONG)
        return LineEvent(LineStatus.READY, line.decode("ascii"))

    def _text_byte(self, byte: int) -> Optional[LineEvent]:
        if byte in (0x0D, 0x0A):
            return self._end_line()
        if byte in (0x08, 0x7F):
            if self._line and not self._overlong:
                del self._line[-1]
        elif byte == 0x09 or 0x20 <= byte <= 0x7E:
            if len(self._line) < COMMAND_LINE_MAX:
                self._line.append(byte)
            else:
                self._overlong = True
        else:
            self._garbage = True
        return None

    def feed_byte(self, byte: int) -> Optional[LineEvent]:
        if byte == 0x00:
            self._start_line()
            self._mode = self._AFTER_DELIMITER
            return None
        if self._mode == self._AFTER_DELIMITER:
            self._held = byte
            self._mode = self._HOLDING
            return None
        if self._mode == self._HOLDING:
            if byte == VERSION:
                self._mode = self._BINARY
                self._binary_length = 2
                self.binary_frames += 1
                return None
            self._mode = self._TEXT
            self._text_byte(self._held)  # an empty line at most: not reported
            return self._text_byte(byte)
        if self._mode == self._BINARY:
            self._binary_length += 1
            if self._binary_length >= MAX_WIRE_SIZE:
                self._mode = self._TEXT
            return None
        return self._text_byte(byte)

    def feed(self, data: bytes) -> List[LineEvent]:
        events = []
        for byte in bytes(data):
            event = self.feed_byte(byte)
            if event is not None:
                events.append(event)
        return events


MAX_SIGNIFICANT_DIGITS = 9
MAX_FRACTION_DIGITS = 10


def _parse_decimal(word: str) -> Optional[Tuple[int, int, bool]]:
    """'[+|-]digits[.digits]' -> (mantissa, decimals, negative), like the C parser."""
    i = 0
    negative = False
    if word[:1] in ("+", "-"):
        negative = word[0] == "-"
        i = 1
    mantissa = decimals = digits = significant = 0
    seen_point = False
    for ch in word[i:]:
        if ch == "." and not seen_point:
            seen_point = True
            continue
        if not "0" <= ch <= "9":
            return None
        digits += 1
        if seen_point:
            decimals += 1
            if decimals > MAX_FRACTION_DIGITS:
                return None
        if significant or ch != "0":
            significant += 1
            if significant > MAX_SIGNIFICANT_DIGITS:
                return None
        mantissa = mantissa * 10 + ord(ch) - ord("0")
    return (mantissa, decimals, negative) if digits else None


def _decimal_value(mantissa: int, decimals: int, negative: bool) -> float:
    """The binary32 nearest to mantissa / 10^decimals, ties to even (a correct
    strtof), by the same integer steps as the C parser."""
    if mantissa == 0:
        return 0.0
    numerator, denominator, shift = mantissa, 10 ** decimals, 0
    while numerator < denominator << 23:
        numerator <<= 1
        shift += 1
    while numerator >= denominator << 24:
        denominator <<= 1
        shift -= 1
    quotient, remainder = divmod(numerator, denominator)
    if 2 * remainder > denominator or (2 * remainder == denominator and quotient & 1):
        quotient += 1
        if quotient == 1 << 24:
            quotient >>= 1
            shift -= 1
    value = quotient * 2.0 ** -shift  # exact: quotient < 2^24
    return -value if negative else value


def _seconds_to_ms(mantissa: int, decimals: int, negative: bool) -> Optional[int]:
    if negative:
        return None
    if decimals <= 3:
        ms = mantissa * 10 ** (3 - decimals)
    else:
        divisor = 10 ** (decimals - 3)
        ms = (mantissa + divisor // 2) // divisor
    return ms if 1 <= ms <= 65535 else None


def parse_text_command(line: str) -> Command:
    """A command line -> Command, like protocol_parse_text_command() in C.

    Blank and '#' lines give Command(NONE). An unusable line gives a Command
    whose `result` is UNKNOWN_COMMAND or BAD_ARGUMENT (and only its id set)."""
    words = [w for w in line.replace("\t", " ").split(" ") if w]
    if not words or words[0].startswith("#"):
        return Command(CommandId.NONE)
    keyword = words[0].lower()
    if keyword not in COMMAND_NAMES[1:] or not keyword.isascii():
        return Command(CommandId.NONE, result=Result.UNKNOWN_COMMAND)
    command = Command(COMMAND_NAMES.index(keyword))
    result = _parse_argument(command, words[1:])
    if result != Result.OK:
        return Command(command.command, result=result)
    return command


def _parse_argument(command: Command, arguments: List[str]) -> int:
    c = command.command
    needs = c in (CommandId.FILTER, CommandId.GAIN, CommandId.RATE, CommandId.FORMAT)
    optional = c == CommandId.CALIBRATE
    if len(arguments) > 1 or (arguments and not needs and not optional) or \
            (not arguments and needs):
        return Result.BAD_ARGUMENT
    if not arguments:
        return Result.OK
    argument = arguments[0]
    if not argument.isascii():
        return Result.BAD_ARGUMENT  # the board sees bytes: no Unicode case folding
    lowered = argument.lower()
    if c == CommandId.FILTER:
        if lowered not in FILTER_NAMES:
            return Result.BAD_ARGUMENT
        command.filter = FILTER_NAMES.index(lowered)
    elif c == CommandId.FORMAT:
        if lowered not in FORMAT_NAMES:
            return Result.BAD_ARGUMENT
        command.format = FORMAT_NAMES.index(lowered)
    elif c == CommandId.RATE:
        if not argument.isdigit() or not 1 <= int(argument) <= 65535:
            return Result.BAD_ARGUMENT
        command.rate_hz = int(argument)
    elif c == CommandId.GAIN:
        d = _parse_decimal(argument)
        if d is None:
            return Result.BAD_ARGUMENT
        command.gain = _decimal_value(*d)
        if not command.gain >= 0.0:
            return Result.BAD_ARGUMENT
    elif c == CommandId.CALIBRATE:
        d = _parse_decimal(argument)
        ms = None if d is None else _seconds_to_ms(*d)
        if ms is None:
            return Result.BAD_ARGUMENT
        command.duration_ms = ms
    return Result.OK


def _gain_text(gain: float) -> str:
    """The shortest fixed-point decimal (no exponent, at most 9 significant and 10
    fraction digits) that the board reads back as exactly float32(gain); below 0.01,
    where 10 fraction digits may not be enough, the nearest such decimal."""
    target = float32(gain)
    if not 0.0 <= target < 1e9:
        raise ProtocolError(f"gain {gain!r} cannot be written as a text command")
    if target == 0.0:
        return "0"
    for digits in range(1, MAX_SIGNIFICANT_DIGITS + 1):
        exponent = int(f"{target:.{digits - 1}e}".split("e")[1])
        places = min(MAX_FRACTION_DIGITS, max(0, digits - 1 - exponent))
        text = f"{target:.{places}f}"
        d = _parse_decimal(text)
        if d is not None and _decimal_value(*d) == target:
            return text
    return f"{target:.{MAX_FRACTION_DIGITS}f}"


def format_text_command(command: Command) -> str:
    """The line to type (with CR LF) for a command, e.g. 'gain 0.1\\r\\n'."""
    c = CommandId(command.command)
    if c == CommandId.NONE:
        raise ProtocolError("no command")
    word = COMMAND_NAMES[c]
    if c == CommandId.FILTER:
        word += " " + _name(FILTER_NAMES, command.filter)
    elif c == CommandId.FORMAT:
        word += " " + _name(FORMAT_NAMES, command.format)
    elif c == CommandId.RATE:
        word += f" {command.rate_hz}"
    elif c == CommandId.GAIN:
        word += " " + _gain_text(command.gain)
    elif c == CommandId.CALIBRATE and command.duration_ms:
        word += f" {command.duration_ms // 1000}.{command.duration_ms % 1000:03d}"
    return word + "\r\n"
