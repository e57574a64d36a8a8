#!/usr/bin/env python3
"""Writes a small uncompressed float RGB OpenEXR of one colour, for tests that need pixel values
no renderer makes (NaN, infinities): make_exr.py OUT.exr WIDTH HEIGHT R G B ("nan", "inf" allowed).
"""
import struct
import sys


def attribute(name, kind, data):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data


def main():
    out, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rgb = [float(v) for v in sys.argv[4:7]]
    channels = b"".join(c + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    header = b"".join([
        attribute("channels", "chlist", channels),
        attribute("compression", "compression", b"\0"),
        attribute("dataWindow", "box2i", struct.pack("<4i", 0, 0, width - 1, height - 1)),
        attribute("displayWindow", "box2i", struct.pack("<4i", 0, 0, width - 1, height - 1)),
        attribute("lineOrder", "lineOrder", b"\0"),
        attribute("pixelAspectRatio", "float", struct.pack("<f", 1)),
        attribute("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)),
        attribute("screenWindowWidth", "float", struct.pack("<f", 1)),
    ]) + b"\0"
    start = 8 + len(header) + 8 * height
    line_bytes = 3 * 4 * width
    offsets = b"".join(struct.pack("<Q", start + y * (8 + line_bytes)) for y in range(height))
    lines = b""
    for y in range(height):
        lines += struct.pack("<ii", y, line_bytes)
        for value in (rgb[2], rgb[1], rgb[0]):  # channels in name order: B, G, R
            lines += struct.pack("<f", value) * width
    with open(out, "wb") as f:
        f.write(struct.pack("<ii", 20000630, 2) + header + offsets + lines)


main()
