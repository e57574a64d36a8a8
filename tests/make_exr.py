#!/usr/bin/env python3
"""Writes a small uncompressed float RGB OpenEXR of one colour, for tests that need what no
renderer makes (NaN and infinite pixels, several parts):
    make_exr.py OUT.exr WIDTH HEIGHT R G B [PARTS]
R, G, B may be "nan" or "inf"; with PARTS > 1, a multi-part file whose part k holds the colour
times k + 1.
"""
import struct
import sys


def attribute(name, kind, data):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data


def header(width, height, extra=b""):
    channels = b"".join(c + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1)
                        for c in (b"B", b"G", b"R")) + b"\0"
    return b"".join([
        attribute("channels", "chlist", channels),
        attribute("compression", "compression", b"\0"),
        attribute("dataWindow", "box2i", struct.pack("<4i", 0, 0, width - 1, height - 1)),
        attribute("displayWindow", "box2i", struct.pack("<4i", 0, 0, width - 1, height - 1)),
        attribute("lineOrder", "lineOrder", b"\0"),
        attribute("pixelAspectRatio", "float", struct.pack("<f", 1)),
        attribute("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)),
        attribute("screenWindowWidth", "float", struct.pack("<f", 1)),
    ]) + extra + b"\0"


def main():
    out, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rgb = [float(v) for v in sys.argv[4:7]]
    parts = int(sys.argv[7]) if len(sys.argv) > 7 else 1
    multi = parts > 1
    headers = b""
    for k in range(parts):
        extra = b""
        if multi:
            extra = (attribute("name", "string", b"part%d" % k) +
                     attribute("type", "string", b"scanlineimage") +
                     attribute("chunkCount", "int", struct.pack("<i", height)))
        headers += header(width, height, extra)
    if multi:
        headers += b"\0"
    line_bytes = 3 * 4 * width
    chunk = (12 if multi else 8) + line_bytes
    start = 8 + len(headers) + 8 * height * parts
    offsets, lines = b"", b""
    for k in range(parts):
        for y in range(height):
            offsets += struct.pack("<Q", start + (k * height + y) * chunk)
    for k in range(parts):
        for y in range(height):
            lines += (struct.pack("<i", k) if multi else b"") + struct.pack("<ii", y, line_bytes)
            for value in (rgb[2], rgb[1], rgb[0]):  # channels in name order: B, G, R
                lines += struct.pack("<f", value * (k + 1)) * width
    version = 2 | (0x1000 if multi else 0)
    with open(out, "wb") as f:
        f.write(struct.pack("<ii", 20000630, version) + headers + offsets + lines)


main()
