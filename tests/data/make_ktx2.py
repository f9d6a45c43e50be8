#!/usr/bin/env python3
"""Writes tests/data/checker.ktx2: an 8 x 8 KTX2 texture in Basis Universal's UASTC form, as
gltfpack -tc -tu and glTF-Transform's uastc write a game character's textures for
KHR_texture_basisu. Debian 12 has no Basis encoder (its gltfpack is built without one), so the
container is written here by the KTX 2.0 specification: header, level index, data format
descriptor (colour model UASTC, sRGB), a writer key, and the four 16-byte blocks of the one mip
level. scaffold never decodes the blocks, only carries them: their bytes are a fixed pattern.

Also tests/data/ktx2_quad.glb: a quad textured with it through KHR_texture_basisu, the extension
required (no PNG or JPEG fallback), as such a pipeline ships a character.

Run from the repository's top: python3 tests/data/make_ktx2.py
"""
import struct

WIDTH = HEIGHT = 8
BLOCKS = (WIDTH // 4) * (HEIGHT // 4)

# The data format descriptor: one basic block with one sample (KTX 2.0, section 3.10; Khronos
# Data Format 1.3, UASTC's colour model 166, its RGBA channel 3).
sample = struct.pack("<HBB4BII", 0, 127, 3, 0, 0, 0, 0, 0, 0xFFFFFFFF)
basic = struct.pack("<IHH4B4B8B", 0, 2, 24 + len(sample), 166, 1, 2, 0, 3, 3, 0, 0, 16, 0, 0, 0, 0, 0, 0, 0) + sample
dfd = struct.pack("<I", 4 + len(basic)) + basic

key_value = b"KTXwriter\0scaffold tests/data/make_ktx2.py\0"
kvd = struct.pack("<I", len(key_value)) + key_value
kvd += b"\0" * (-len(kvd) % 4)

data = bytes((17 * i + 5) % 256 for i in range(16 * BLOCKS))

HEADER, INDEX, LEVELS = 12 + 9 * 4, 4 * 4 + 2 * 8, 3 * 8
dfd_at = HEADER + INDEX + LEVELS
kvd_at = dfd_at + len(dfd)
data_at = kvd_at + len(kvd)
data_at += -data_at % 16  # a level's data is aligned to its block size
out = b"\xabKTX 20\xbb\r\n\x1a\n"
out += struct.pack("<9I", 0, 1, WIDTH, HEIGHT, 0, 0, 1, 1, 0)  # vkFormat undefined, no supercompression
out += struct.pack("<4I2Q", dfd_at, len(dfd), kvd_at, len(kvd), 0, 0)
out += struct.pack("<3Q", data_at, len(data), len(data))
out += dfd + kvd
out += b"\0" * (data_at - len(out))
out += data
with open("tests/data/checker.ktx2", "wb") as f:
    f.write(out)
ktx2 = out

# The quad: positions, normals, UVs, two triangles; then the image.
import json

positions = [(-0.5, 0, 0), (0.5, 0, 0), (0.5, 1, 0), (-0.5, 1, 0)]
uvs = [(0, 1), (1, 1), (1, 0), (0, 0)]
indices = [0, 1, 2, 0, 2, 3]
binary = b"".join(struct.pack("<3f", *p) for p in positions)
binary += b"".join(struct.pack("<3f", 0, 0, 1) for _ in positions)
binary += b"".join(struct.pack("<2f", *t) for t in uvs)
binary += struct.pack("<6H", *indices) + b"\0" * 4
image_at = len(binary)
binary += ktx2 + b"\0" * (-len(ktx2) % 4)
gltf = {
    "asset": {"version": "2.0", "generator": "scaffold tests/data/make_ktx2.py"},
    "extensionsUsed": ["KHR_texture_basisu"],
    "extensionsRequired": ["KHR_texture_basisu"],
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "name": "quad"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
    "materials": [{"name": "skin", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0}}],
    "textures": [{"extensions": {"KHR_texture_basisu": {"source": 0}}}],
    "images": [{"bufferView": 4, "mimeType": "image/ktx2"}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, 0, 0], "max": [0.5, 1, 0]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ],
    "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
        {"buffer": 0, "byteOffset": 48, "byteLength": 48, "target": 34962},
        {"buffer": 0, "byteOffset": 96, "byteLength": 32, "target": 34962},
        {"buffer": 0, "byteOffset": 128, "byteLength": 12, "target": 34963},
        {"buffer": 0, "byteOffset": image_at, "byteLength": len(ktx2)},
    ],
    "buffers": [{"byteLength": len(binary)}],
}
text = json.dumps(gltf, separators=(",", ":")).encode()
text += b" " * (-len(text) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(binary))
glb += struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(binary), b"BIN\0") + binary
with open("tests/data/ktx2_quad.glb", "wb") as f:
    f.write(glb)
