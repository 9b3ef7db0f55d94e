"""The test suites' one PNG decoder (tests/cli and tests/serve): an independent oracle for
the PNGs microsculpt writes, in numpy + zlib only (never OpenImageIO or microsculpt code).

Supported: bit depth 8 or 16; greyscale, RGB or RGBA; no interlacing; all five filter
types. Anything else (palette, grey + alpha, 1/2/4-bit, Adam7, a damaged stream) fails
with an AssertionError that says what was found.

    decode_png(source) -> Png(width, height, depth, channels, pixels)
    read_png(source)   -> the (H, W, C) uint8 pixels of an 8-bit PNG

`source` is the file's bytes or a path to it."""

import collections
import pathlib
import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
CHANNELS = {0: 1, 2: 3, 6: 4}  # colour type -> samples per pixel (grey, RGB, RGBA)


class Png(collections.namedtuple("Png", "width height depth channels pixels")):
    """`pixels`: (height, width, channels) array, uint8 at depth 8, uint16 at depth 16."""

    def normalised(self):
        """The pixels as float64 in [0, 1] (divided by 2^depth - 1)."""
        return self.pixels / ((1 << self.depth) - 1)


def _unfilter(raw, height, stride, bpp, name):
    """The scanlines of `raw` (one filter-type byte + `stride` bytes each) unfiltered."""
    assert len(raw) == height * (stride + 1), (
        f"{name}: {len(raw)} bytes of image data, expected {height} x {stride + 1}"
    )
    out = bytearray()
    prev = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        f = raw[start]
        assert f <= 4, f"{name}: row {y} has filter type {f} (0-4 are defined)"
        line = bytearray(raw[start + 1 : start + 1 + stride])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                pred = a
            elif f == 2:
                pred = b
            elif f == 3:
                pred = (a + b) // 2
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            else:
                pred = 0
            line[i] = (line[i] + pred) & 255
        out += line
        prev = line
    return bytes(out)


def decode_png(source):
    """The Png of PNG bytes or of the file at a path."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        data, name = bytes(source), "PNG data"
    else:
        data, name = pathlib.Path(source).read_bytes(), str(source)
    assert data[:8] == SIGNATURE, f"{name}: not a PNG (signature {data[:8]!r})"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        assert pos + 12 <= len(data), f"{name}: truncated chunk header at byte {pos}"
        n, kind = struct.unpack(">I4s", data[pos : pos + 8])
        assert pos + 12 + n <= len(data), f"{name}: chunk {kind!r} runs past the end"
        body = data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            assert n == 13, f"{name}: IHDR of {n} bytes"
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    assert header is not None, f"{name}: no IHDR chunk"
    assert idat, f"{name}: no IDAT chunk"
    w, h, depth, ctype, compression, filtering, interlace = header
    assert depth in (8, 16), f"{name}: bit depth {depth} unsupported (8 or 16)"
    assert ctype in CHANNELS, f"{name}: colour type {ctype} unsupported (0 grey, 2 RGB, 6 RGBA)"
    assert compression == 0 and filtering == 0, (
        f"{name}: compression method {compression} / filter method {filtering} (0 / 0)"
    )
    assert interlace == 0, f"{name}: interlace method {interlace} unsupported (0 only)"
    channels = CHANNELS[ctype]
    bpp = channels * depth // 8
    pixels = _unfilter(zlib.decompress(idat), h, w * bpp, bpp, name)
    dtype = np.uint8 if depth == 8 else np.dtype(">u2")
    array = np.frombuffer(pixels, dtype).reshape(h, w, channels)
    return Png(w, h, depth, channels, array.astype(np.uint8 if depth == 8 else np.uint16))


def read_png(source):
    """(H, W, C) uint8 array of an 8-bit PNG (bytes or a path)."""
    png = decode_png(source)
    assert png.depth == 8, f"an 8-bit PNG was expected, this one is {png.depth}-bit"
    return png.pixels
