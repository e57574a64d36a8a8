#!/usr/bin/env python3
"""Prints the bytes of a PNG's top-left pixel (8-bit RGB or RGBA, not interlaced): a test's way to
see alpha without an imaging library.
    png_pixel.py FILE.png
"""
import struct, sys, zlib

def decode(path):
    b = open(path, 'rb').read()
    at, idat, w, h, ct = 8, b'', 0, 0, 0
    while at < len(b):
        n, kind = struct.unpack('>I4s', b[at:at + 8]); data = b[at + 8:at + 8 + n]; at += 12 + n
        if kind == b'IHDR': w, h, depth, ct = struct.unpack('>IIBB', data[:10])
        if kind == b'IDAT': idat += data
    bpp = {2: 3, 6: 4}[ct]
    raw = zlib.decompress(idat); stride = w * bpp; rows = []; prev = bytearray(stride); i = 0
    for y in range(h):
        f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0; up = prev[x]; c = prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + up) & 255
            elif f == 3: line[x] = (line[x] + (a + up) // 2) & 255
            elif f == 4:
                p = a + up - c; pa, pb, pc = abs(p - a), abs(p - up), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else up if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return w, h, bpp, rows
w, h, bpp, rows = decode(sys.argv[1])
print(' '.join(str(v) for v in rows[0][:bpp]))
