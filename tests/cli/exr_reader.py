"""A minimal OpenEXR reader for the CLI tests (no OpenImageIO in the test process, so the
oracle does not reuse the code it checks): scanline files, NONE / ZIPS / ZIP compression,
HALF / FLOAT / UINT channels, as write_exr produces. read_exr(path) returns
(width, height, {channel name: [values row-major, top row first]})."""

import struct
import zlib

_SIZES = {0: 4, 1: 2, 2: 4}  # UINT, HALF, FLOAT bytes per value
_FORMATS = {0: "I", 1: "e", 2: "f"}
_LINES = {0: 1, 2: 1, 3: 16}  # lines per chunk: NONE, ZIPS, ZIP


def _cstring(data, at):
    end = data.index(b"\0", at)
    return data[at:end].decode(), end + 1


def _unzip(data, raw_size):
    if len(data) == raw_size:  # stored uncompressed when compression did not help
        return data
    t = bytearray(zlib.decompress(data))
    for i in range(1, len(t)):  # undo the predictor
        t[i] = (t[i - 1] + t[i] - 128) & 0xFF
    half = (len(t) + 1) // 2
    out = bytearray(len(t))
    out[0::2] = t[:half]  # undo the byte interleave
    out[1::2] = t[half:]
    return bytes(out)


def read_exr(path):
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(f"{path}: not an OpenEXR file")
    (version,) = struct.unpack_from("<I", data, 4)
    if version & (0x200 | 0x800 | 0x1000):  # tiled, deep or multi-part
        raise ValueError(f"{path}: only single-part scanline files are supported")
    at, attrs = 8, {}
    while data[at] != 0:
        name, at = _cstring(data, at)
        kind, at = _cstring(data, at)
        (size,) = struct.unpack_from("<i", data, at)
        attrs[name] = (kind, data[at + 4 : at + 4 + size])
        at += 4 + size
    at += 1
    channels, ch = [], attrs["channels"][1]
    i = 0
    while ch[i] != 0:
        name, i = _cstring(ch, i)
        ptype, _, _, xs, ys = struct.unpack_from("<iB3sii", ch, i)
        if (xs, ys) != (1, 1):
            raise ValueError(f"{path}: subsampled channels are not supported")
        channels.append((name, ptype))
        i += 16
    compression = attrs["compression"][1][0]
    if compression not in _LINES:
        raise ValueError(f"{path}: compression {compression} is not supported")
    xmin, ymin, xmax, ymax = struct.unpack("<iiii", attrs["dataWindow"][1])
    width, height = xmax - xmin + 1, ymax - ymin + 1
    lines = _LINES[compression]
    chunks = (height + lines - 1) // lines
    offsets = struct.unpack_from("<%dQ" % chunks, data, at)
    values = {name: [0.0] * (width * height) for name, _ in channels}
    for off in offsets:
        y0, size = struct.unpack_from("<ii", data, off)
        n = min(lines, ymax + 1 - y0)
        raw_size = n * width * sum(_SIZES[p] for _, p in channels)
        block = data[off + 8 : off + 8 + size]
        block = block if compression == 0 else _unzip(block, raw_size)
        pos = 0
        for line in range(n):
            row = (y0 - ymin + line) * width
            for name, ptype in channels:
                count = width * _SIZES[ptype]
                vals = struct.unpack_from("<%d%s" % (width, _FORMATS[ptype]), block, pos)
                values[name][row : row + width] = vals
                pos += count
    return width, height, values
