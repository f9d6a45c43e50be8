#!/bin/bash
# Makes the scan fixtures: one drawing (a circle, a square and a triangle in 3-pixel strokes,
# 240 x 160) in the formats scanners, phones and paint programs save. Run here; needs python3,
# tiffcp (libtiff-tools) and oiiotool (openimageio-tools). The files are committed; this says how
# they were made.
set -e
python3 - <<'PY'
import math, struct, zlib
W, H = 240, 160
square = [(100, 50), (160, 50), (160, 110), (100, 110)]
triangle = [(180, 112), (230, 112), (205, 48)]
def to_segment(px, py, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = max(0, min(1, ((px - a[0]) * dx + (py - a[1]) * dy) / (dx * dx + dy * dy)))
    return math.hypot(px - a[0] - t * dx, py - a[1] - t * dy)
grey = []
for y in range(H):
    for x in range(W):
        px, py = x + 0.5, y + 0.5
        d = abs(math.hypot(px - 50, py - 80) - 32)
        for poly in (square, triangle):
            d = min([d] + [to_segment(px, py, poly[i], poly[(i + 1) % len(poly)]) for i in range(len(poly))])
        grey.append(round(255 * (1 - max(0, min(1, 2 - d)))))
def chunk(t, c): return struct.pack('>I', len(c)) + t + c + struct.pack('>I', zlib.crc32(t + c))
rows = b''.join(b'\0' + bytes(v for g in grey[y * W:(y + 1) * W] for v in (g, g, g)) for y in range(H))
open('three.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', W, H, 8, 2, 0, 0, 0)) +
                              chunk(b'IDAT', zlib.compress(rows, 9)) + chunk(b'IEND', b''))
# 1-bit, min-is-white (1 is ink), uncompressed: tiffcp makes it Group 4, as an office scanner saves.
bits = b''.join(bytes(sum(0x80 >> k for k in range(8) if x + k < W and grey[y * W + x + k] < 128) for x in range(0, W, 8))
                for y in range(H))
tags = [(256, 3, W), (257, 3, H), (258, 3, 1), (259, 3, 1), (262, 3, 0), (273, 4, 8 + 2 + 12 * 9 + 4), (277, 3, 1), (278, 3, H),
        (279, 4, len(bits))]
ifd = struct.pack('<H', len(tags)) + b''.join(struct.pack('<HHI', t, k, 1) + (struct.pack('<HH', v, 0) if k == 3 else struct.pack('<I', v))
                                               for t, k, v in tags) + struct.pack('<I', 0)
open('raw.tif', 'wb').write(b'II*\0' + struct.pack('<I', 8) + ifd + bits)
PY
tiffcp -c g4 raw.tif three_g4.tif && rm raw.tif
oiiotool three.png --attrib tiff:ColorSpace CMYK --compression lzw -o three_cmyk.tif
oiiotool three.png -o three.gif
oiiotool three.png -o three.webp
oiiotool three.png -o three.heic
# A phone's photo: the pixels as the sensor held them (a quarter turn anticlockwise) and EXIF
# Orientation 6, which says to turn them a quarter clockwise to show them.
oiiotool three.png --rotate270 --orientation 6 -o three_exif6.jpg
# Light strokes on a dark canvas (a drawing program's dark theme), and white strokes on a clear
# layer, as such a program exports a layer alone.
oiiotool three.png --invert -o three_dark.png
oiiotool three.png --invert --ch "R=1.0,G=1.0,B=1.0,A=R" -o three_clear.png
# A Photoshop file as Photoshop saves one with Maximize Compatibility, reduced to what is read of
# it: the picture of its layers together (8-bit RGB, no layers), each row PackBits-compressed, as
# Photoshop compresses it; and the same as a large document.
python3 - <<'PY'
import struct, zlib
png = open('three.png', 'rb').read()
pos, idat = 8, b''
while pos < len(png):
    n, = struct.unpack('>I', png[pos:pos + 4])
    kind, body = png[pos + 4:pos + 8], png[pos + 8:pos + 8 + n]
    if kind == b'IHDR': W, H = struct.unpack('>II', body[:8])
    if kind == b'IDAT': idat += body
    pos += 12 + n
rows = zlib.decompress(idat)
def packbits(row):
    out, i = b'', 0
    while i < len(row):
        run = 1
        while i + run < len(row) and run < 128 and row[i + run] == row[i]: run += 1
        if run > 1:
            out += bytes([257 - run, row[i]]); i += run; continue
        j = i
        while j < len(row) and j - i < 128 and (j + 1 >= len(row) or row[j + 1] != row[j]): j += 1
        j = max(j, i + 1)
        out += bytes([j - i - 1]) + row[i:j]; i = j
    return out
packed = [packbits(bytes(rows[y * (1 + 3 * W) + 1 + 3 * x] for x in range(W))) for y in range(H)] * 3
open('three.psd', 'wb').write(b'8BPS' + struct.pack('>H6xHIIHH', 1, 3, H, W, 8, 3) + struct.pack('>IIIH', 0, 0, 0, 1) +
                              b''.join(struct.pack('>H', len(r)) for r in packed) + b''.join(packed))
# The large document format (.psb): version 2, the layers' section length in 8 bytes and each
# row's in 4.
open('three.psb', 'wb').write(b'8BPS' + struct.pack('>H6xHIIHH', 2, 3, H, W, 8, 3) + struct.pack('>IIQH', 0, 0, 0, 1) +
                              b''.join(struct.pack('>I', len(r)) for r in packed) + b''.join(packed))
PY
