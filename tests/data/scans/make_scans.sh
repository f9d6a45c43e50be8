#!/bin/bash
# Makes the scan fixtures: one drawing (a circle, a square and a triangle in 3-pixel strokes,
# 240 x 160) in the formats scanners, phones and paint programs save. Run here; needs python3,
# tiffcp (libtiff-tools), oiiotool (openimageio-tools) and inkscape. The files are committed; this
# says how they were made. fixtures.py holds the pieces the python steps share. One is not made
# here: three_probed.psd, a damaged Photoshop file found by fuzzing (tests/fuzz/fuzz_picture.cpp)
# and cut down by libFuzzer's -minimize_crash, on which OpenImageIO tried its RLA reader, which
# aborted; and three_repeated.psd, found so too, whose damaged layer record makes OpenImageIO's
# reader say "Read error: hit end of file" 113,928 times.
set -e
export PYTHONDONTWRITEBYTECODE=1  # fixtures.py is imported; leave no cache beside it
python3 - <<'PY'
import math, struct
from fixtures import W, H, png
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
rows = b''.join(b'\0' + bytes(v for g in grey[y * W:(y + 1) * W] for v in (g, g, g)) for y in range(H))
open('three.png', 'wb').write(png(W, H, 2, rows))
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
import struct
from fixtures import W, H, packbits, three_grey
grey = three_grey()
packed = [packbits(bytes(row)) for row in grey] * 3
open('three.psd', 'wb').write(b'8BPS' + struct.pack('>H6xHIIHH', 1, 3, H, W, 8, 3) + struct.pack('>IIIH', 0, 0, 0, 1) +
                              b''.join(struct.pack('>H', len(r)) for r in packed) + b''.join(packed))
# The large document format (.psb): version 2, the layers' section length in 8 bytes and each
# row's in 4.
open('three.psb', 'wb').write(b'8BPS' + struct.pack('>H6xHIIHH', 2, 3, H, W, 8, 3) + struct.pack('>IIQH', 0, 0, 0, 1) +
                              b''.join(struct.pack('>I', len(r)) for r in packed) + b''.join(packed))
PY
# A Photoshop file saved without Maximize Compatibility: its picture of the layers together left
# white (and resource 1057 saying there is no real one), so that the drawing is in its layers
# alone. From the bottom: a white Background; a hidden group "Reference" holding a rough drawing
# (a box's outline, top left); a pass-through group "Sketch" holding the strokes, black with their
# coverage as transparency, over the drawing's box only, with a disabled layer mask; a warm paper
# tint multiplied over all at half opacity; and a hidden layer of notes on top (a box's outline,
# top right). Either box, read, would be a fourth shape. three_masked.psd is the same with the
# strokes' mask (over the triangle) enabled, their layer named in Unicode ("Ébauche"): the
# triangle is hidden. three_clipped.psd has the strokes' layer clipped to the one below, which is
# not read.
python3 - <<'PY'
import struct
from fixtures import W, H, packbits, three_grey
grey = three_grey()
def channel(width, height, value):  # value(x, y) -> byte; PackBits rows, as Photoshop writes them
    packed = [packbits(bytes(value(x, y) for x in range(width))) for y in range(height)]
    return struct.pack('>H', 1) + b''.join(struct.pack('>H', len(r)) for r in packed) + b''.join(packed)
def pascal(s, pad):
    b = bytes([len(s)]) + s
    return b + b'\0' * (-len(b) % pad)
def block(key, data): return b'8BIM' + key + struct.pack('>I', len(data)) + data
def layer(name, box, chans, blend=b'norm', opacity=255, hidden=False, mask=None, info=b'', clipped=False):
    top, left, bottom, right = box
    rec = struct.pack('>iiiiH', top, left, bottom, right, len(chans))
    rec += b''.join(struct.pack('>hI', cid, len(data)) for cid, data in chans)
    md = b'' if mask is None else struct.pack('>iiiiBB2x', *mask[0], 255, mask[1])  # shown beyond its box
    extra = struct.pack('>I', len(md)) + md + struct.pack('>I', 0) + pascal(name, 4) + info
    rec += b'8BIM' + blend + bytes([opacity, 1 if clipped else 0, 2 if hidden else 0, 0]) + struct.pack('>I', len(extra)) + extra
    return rec, b''.join(data for cid, data in chans)
def solid(box, rgb, alpha=None):
    w, h = box[3] - box[1], box[2] - box[0]
    chans = [] if alpha is None else [(-1, channel(w, h, alpha))]
    return chans + [(c, channel(w, h, lambda x, y, v=v: v)) for c, v in enumerate(rgb)]
def marker(kind): return block(b'lsct', struct.pack('>I', kind))
empty = [(c, struct.pack('>H', 0)) for c in (-1, 0, 1, 2)]
def box_outline(x0, y0, x1, y1):  # black, its 3-pixel outline opaque and the rest clear
    edge = lambda x, y: 255 if x0 <= x < x1 and y0 <= y < y1 and min(x - x0, x1 - 1 - x, y - y0, y1 - 1 - y) < 3 else 0
    return solid(full, (0, 0, 0), edge)
full = (0, 0, H, W)
def document(masked, clipped=False):
    x0, y0, x1, y1 = 10, 40, 236, 120
    ink_box = (y0, x0, y1, x1)
    ink = [(-1, channel(x1 - x0, y1 - y0, lambda x, y: 255 - grey[y + y0][x + x0]))] + solid(ink_box, (0, 0, 0))
    # A mask over the triangle's box (0 there: hidden), on or disabled.
    mask_box = (40, 175, 120, 236)
    mask_channel = [(-2, channel(mask_box[3] - mask_box[1], mask_box[2] - mask_box[0], lambda x, y: 0))]
    name = 'Ébauche' if masked or clipped else 'ink'
    luni = block(b'luni', struct.pack('>I', len(name)) + name.encode('utf-16-be'))
    layers = [
        layer(b'Background', full, solid(full, (255, 255, 255))),
        layer(b'</Layer group>', (0, 0, 0, 0), empty, info=marker(3)),
        layer(b'rough', full, box_outline(8, 6, 48, 34)),
        layer(b'Reference', (0, 0, 0, 0), empty, blend=b'pass', hidden=True, info=marker(1)),
        layer(b'</Layer group>', (0, 0, 0, 0), empty, info=marker(3)),
        layer(name.encode('latin-1', 'replace'), ink_box, ink + mask_channel, mask=(mask_box, 0 if masked else 2), info=luni, clipped=clipped),
        layer(b'Sketch', (0, 0, 0, 0), empty, blend=b'pass', info=marker(1)),
        layer(b'paper tint', full, solid(full, (250, 240, 215), lambda x, y: 255), blend=b'mul ', opacity=128),
        layer(b'notes', full, box_outline(190, 6, 230, 34), hidden=True),
    ]
    info = struct.pack('>h', len(layers)) + b''.join(r for r, _ in layers) + b''.join(d for _, d in layers)
    info += b'\0' * (len(info) % 2)
    section = struct.pack('>I', len(info)) + info + struct.pack('>I', 0)
    # Resource 1057, version info: hasRealMergedData 0.
    writer = 'Adobe Photoshop'
    version = struct.pack('>IB', 1, 0) + struct.pack('>I', len(writer)) + writer.encode('utf-16-be') + struct.pack('>I', 0) + struct.pack('>I', 1)
    resources = b'8BIM' + struct.pack('>H', 1057) + b'\0\0' + struct.pack('>I', len(version)) + version + b'\0' * (len(version) % 2)
    white = [packbits(bytes([255]) * W)] * (3 * H)
    merged = struct.pack('>H', 1) + b''.join(struct.pack('>H', len(r)) for r in white) + b''.join(white)
    return (b'8BPS' + struct.pack('>H6xHIIHH', 1, 3, H, W, 8, 3) + struct.pack('>I', 0) + struct.pack('>I', len(resources)) + resources +
            struct.pack('>I', len(section)) + section + merged)
open('three_layers.psd', 'wb').write(document(False))
open('three_masked.psd', 'wb').write(document(True))
open('three_clipped.psd', 'wb').write(document(False, clipped=True))
PY
# PDFs. three_vector.pdf is written as Illustrator writes one: a white artboard rectangle (the
# page's background), the circle filled and then stroked as the same path, the square drawn at
# half size under a scaling matrix, these two in a layer "Sketch" (an optional content group), the
# triangle in a form XObject placed by its matrix, alone in a layer "triangle", and a box's outline
# in a hidden layer "Reference".
# three_inkscape.pdf is Inkscape's export of the same drawing (compressed, its own structure).
# Scanners' pages: three_scan.pdf, a JPEG stored a quarter turn clockwise on a page whose /Rotate
# 270 shows it upright; three_g4.pdf, 1-bit CCITT Group 4 as an office scanner writes it;
# three_flate.pdf, 8-bit grey, Flate-compressed, its samples stored inverted with /Decode [1 0]
# and drawn at twice their size; three_strips.pdf, the page as four pictures of 40 rows each.
# three_jbig2.pdf holds a JBIG2 picture, which is not read;
# three_pages.pdf is a blank page, then the drawing; three_marked.pdf, the drawing made with a
# viewer's annotation tools over a picture.
cat > three.svg <<'SVG'
<svg xmlns="http://www.w3.org/2000/svg" width="240pt" height="160pt" viewBox="0 0 240 160">
  <g fill="none" stroke="#000" stroke-width="3">
    <circle cx="50" cy="80" r="32"/>
    <rect x="100" y="50" width="60" height="60"/>
    <polygon points="180,112 230,112 205,48"/>
  </g>
</svg>
SVG
inkscape three.svg --export-type=pdf --export-filename=three_inkscape.pdf
rm three.svg
tiffcp -c g4 -r 160 three_g4.tif g4_one_strip.tif
oiiotool three.png --rotate90 -o turned.jpg
python3 - <<'PY'
import struct, zlib
from fixtures import pdf_stream as stream, three_grey, write_pdf as pdf
k = 0.5523 * 32
circle = (b'18 80 m 18 %.2f %.2f 112 50 112 c %.2f 112 82 %.2f 82 80 c 82 %.2f %.2f 48 50 48 c %.2f 48 18 %.2f 18 80 c h'
          % (80 + k, 50 - k, 50 + k, 80 + k, 80 - k, 50 + k, 50 - k, 80 - k))
content = (b'1 1 1 rg 0 0 240 160 re f\n'
           b'/OC /Sketch BDC\n0 0 0 RG 3 w\n'
           b'0.9 0.9 0.9 rg ' + circle + b' f\n' + circle + b' S\n'
           b'q 2 0 0 2 0 0 cm 50 25 30 30 re S Q\nEMC\n'
           b'/OC /Tri BDC /Fm1 Do EMC\n'
           b'/OC /Ref BDC 8 154 m 48 154 l 48 126 l 8 126 l h S EMC\n')
form = b'0 0 0 RG 3 w 0 48 m 50 48 l 25 112 l h S'
pdf([b'<< /Type /Catalog /Pages 2 0 R /OCProperties << /OCGs [5 0 R 6 0 R 8 0 R] /D << /Order [5 0 R 6 0 R 8 0 R] /OFF [6 0 R] >> >> >>',
     b'<< /Type /Pages /Kids [3 0 R] /Count 1 >>',
     b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 240 160] /Contents 4 0 R '
     b'/Resources << /Properties << /Sketch 5 0 R /Ref 6 0 R /Tri 8 0 R >> /XObject << /Fm1 7 0 R >> >> >>',
     stream(b'', content),
     b'<< /Type /OCG /Name (Sketch) >>',
     b'<< /Type /OCG /Name (Reference) >>',
     stream(b'/Type /XObject /Subtype /Form /BBox [0 0 60 120] /Matrix [1 0 0 1 180 0]', form),
     b'<< /Type /OCG /Name (triangle) >>'], 'three_vector.pdf')
def scan(name, width, height, image_dict, data, page=None, rotate=None, place=None):
    page = page or (width, height)
    place = place or page
    pdf([b'<< /Type /Catalog /Pages 2 0 R >>',
         b'<< /Type /Pages /Kids [3 0 R] /Count 1 >>',
         b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %d %d] /Contents 4 0 R /Resources << /XObject << /Im0 5 0 R >> >>%s >>'
         % (page[0], page[1], b' /Rotate %d' % rotate if rotate is not None else b''),
         stream(b'', b'q %d 0 0 %d 0 0 cm /Im0 Do Q' % place),
         stream(b'/Type /XObject /Subtype /Image /Width %d /Height %d ' % (width, height) + image_dict, data)], name)
scan('three_scan.pdf', 160, 240, b'/ColorSpace /DeviceRGB /BitsPerComponent 8 /Filter /DCTDecode', open('turned.jpg', 'rb').read(), rotate=270)
tif = open('g4_one_strip.tif', 'rb').read()
ifd, = struct.unpack('<I', tif[4:8])
tags = {}
for i in range(struct.unpack('<H', tif[ifd:ifd + 2])[0]):
    t, kind, n, v = struct.unpack('<HHII', tif[ifd + 2 + 12 * i:ifd + 14 + 12 * i])
    tags[t] = v
g4 = tif[tags[273]:tags[273] + tags[279]]
scan('three_g4.pdf', 240, 160, b'/ColorSpace /DeviceGray /BitsPerComponent 1 /Filter /CCITTFaxDecode /DecodeParms << /K -1 /Columns 240 /Rows 160 >>', g4)
inverted = bytes(255 - v for row in three_grey() for v in row)
scan('three_flate.pdf', 240, 160, b'/ColorSpace /DeviceGray /BitsPerComponent 8 /Decode [1 0] /Filter /FlateDecode', zlib.compress(inverted, 9),
     page=(480, 320), place=(480, 320))
scan('three_jbig2.pdf', 240, 160, b'/ColorSpace /DeviceGray /BitsPerComponent 1 /Filter /JBIG2Decode', b'\0' * 16)
# Scanners' pages in the other sample layouts a PDF holds: 1-bit indexed into a two-colour RGB
# palette (paper, then a blue-black ink), CMYK (the ink in K), a 1-bit stencil mask painted where
# 0, and 16-bit grey. Each Flate-compressed.
grey = three_grey()
def pack_bits(bits_of_row):  # rows of 0/1 values, 8 to a byte, each row padded
    return b''.join(bytes(sum(b << (7 - k) for k, b in enumerate(row[x:x + 8])) for x in range(0, 240, 8)) for row in bits_of_row)
ink = [[1 if v < 128 else 0 for v in row] for row in grey]
flate = b'/Filter /FlateDecode '
scan('three_indexed.pdf', 240, 160, flate + b'/ColorSpace [/Indexed /DeviceRGB 1 <FFFFFF101030>] /BitsPerComponent 1',
     zlib.compress(pack_bits(ink), 9))
scan('three_cmyk.pdf', 240, 160, flate + b'/ColorSpace /DeviceCMYK /BitsPerComponent 8',
     zlib.compress(bytes(c for row in grey for v in row for c in (0, 0, 0, 255 - v)), 9))
scan('three_mask.pdf', 240, 160, flate + b'/ImageMask true', zlib.compress(pack_bits([[1 - b for b in row] for row in ink]), 9))
scan('three_16.pdf', 240, 160, flate + b'/ColorSpace /DeviceGray /BitsPerComponent 16',
     zlib.compress(b''.join(struct.pack('>H', v * 257) for row in grey for v in row), 9))
# A scanner's page written as four strips of 40 rows, one picture each, stacked.
rows = three_grey()
strips = [zlib.compress(bytes(v for row in rows[40 * k:40 * k + 40] for v in row), 9) for k in range(4)]
pdf([b'<< /Type /Catalog /Pages 2 0 R >>', b'<< /Type /Pages /Kids [3 0 R] /Count 1 >>',
     b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 240 160] /Contents 4 0 R /Resources << /XObject << ' +
     b''.join(b'/Im%d %d 0 R ' % (k, 5 + k) for k in range(4)) + b'>> >> >>',
     stream(b'', b' '.join(b'q 240 0 0 40 0 %d cm /Im%d Do Q' % (120 - 40 * k, k) for k in range(4)))] +
    [stream(b'/Type /XObject /Subtype /Image /Width 240 /Height 40 /ColorSpace /DeviceGray /BitsPerComponent 8 /Filter /FlateDecode', d)
     for d in strips], 'three_strips.pdf')
# The drawing made with a PDF viewer's tools over a page holding only a picture (a grey blob, the
# character to draw over): an ellipse (a Circle annotation) and a rectangle (Square), 3 wide, and
# the triangle drawn with the pen (Ink, its stroke back to where it began, "triangle" its comment);
# and a hidden Square.
blob = zlib.compress(bytes(200 if (x - 120) ** 2 / 90 ** 2 + (y - 80) ** 2 / 60 ** 2 < 1 else 255 for y in range(160) for x in range(240)), 9)
pdf([b'<< /Type /Catalog /Pages 2 0 R >>', b'<< /Type /Pages /Kids [3 0 R] /Count 1 >>',
     b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 240 160] /Contents 4 0 R /Resources << /XObject << /Im0 5 0 R >> >> '
     b'/Annots [6 0 R 7 0 R 8 0 R 9 0 R] >>',
     stream(b'', b'q 240 0 0 160 0 0 cm /Im0 Do Q'),
     stream(b'/Type /XObject /Subtype /Image /Width 240 /Height 160 /ColorSpace /DeviceGray /BitsPerComponent 8 /Filter /FlateDecode', blob),
     b'<< /Type /Annot /Subtype /Circle /Rect [16.5 46.5 83.5 113.5] /BS << /W 3 >> /C [0 0 0] /F 4 >>',
     b'<< /Type /Annot /Subtype /Square /Rect [98.5 48.5 161.5 111.5] /BS << /W 3 >> /C [0 0 0] /F 4 >>',
     b'<< /Type /Annot /Subtype /Ink /Rect [178 46 232 114] /InkList [[180 48 230 48 205 112 180 48]] /BS << /W 3 >> /F 4 '
     b'/Contents (triangle) >>',
     b'<< /Type /Annot /Subtype /Square /Rect [6 124 50 156] /BS << /W 3 >> /F 6 >>'], 'three_marked.pdf')
# Two pages: a blank one, then the drawing's paths.
pdf([b'<< /Type /Catalog /Pages 2 0 R >>', b'<< /Type /Pages /Kids [3 0 R 5 0 R] /Count 2 >>',
     b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 240 160] /Contents 4 0 R >>', stream(b'', b''),
     b'<< /Type /Page /Parent 2 0 R /MediaBox [0 0 240 160] /Contents 6 0 R >>',
     stream(b'', b'3 w ' + circle + b' S 100 50 60 60 re S 180 48 m 230 48 l 205 112 l h S')], 'three_pages.pdf')
PY
rm g4_one_strip.tif turned.jpg
# A scanner's document of two pages: a blank one, then the drawing in Group 4.
oiiotool --pattern constant:color=1 240x160 1 -d uint8 -o blank.tif
tiffcp blank.tif three_g4.tif three_pages.tif && rm blank.tif
# Paint programs' documents: Krita's .kra and OpenRaster's .ora are zip archives holding their
# picture of the layers together as mergedimage.png (here three.png, RGBA as Krita writes it),
# their mimetype first and stored, as both formats ask. three_unmerged.kra has no merged picture.
python3 - <<'PY'
import zipfile
from fixtures import W, H, png, three_grey
rgba = b''.join(b'\0' + bytes(v for g in row for v in (g, g, g, 255)) for row in three_grey())
merged = png(W, H, 6, rgba)
def archive(name, mimetype, members):
    with zipfile.ZipFile(name, 'w') as z:
        z.writestr(zipfile.ZipInfo('mimetype', (2026, 1, 1, 0, 0, 0)), mimetype, zipfile.ZIP_STORED)
        for member, data, how in members:
            z.writestr(zipfile.ZipInfo(member, (2026, 1, 1, 0, 0, 0)), data, how)
maindoc = b'<?xml version="1.0" encoding="UTF-8"?><DOC><IMAGE name="three" width="240" height="160" colorspacename="RGBA"/></DOC>'
archive('three.kra', 'application/x-krita', [('maindoc.xml', maindoc, zipfile.ZIP_DEFLATED), ('mergedimage.png', merged, zipfile.ZIP_STORED),
                                             ('preview.png', merged, zipfile.ZIP_STORED)])
archive('three_unmerged.kra', 'application/x-krita', [('maindoc.xml', maindoc, zipfile.ZIP_DEFLATED)])
stack = b'<?xml version="1.0" encoding="UTF-8"?><image w="240" h="160"><stack><layer src="data/layer0.png" name="ink"/></stack></image>'
archive('three.ora', 'image/openraster', [('stack.xml', stack, zipfile.ZIP_DEFLATED), ('data/layer0.png', merged, zipfile.ZIP_STORED),
                                          ('mergedimage.png', merged, zipfile.ZIP_STORED), ('Thumbnails/thumbnail.png', merged, zipfile.ZIP_STORED)])
PY
