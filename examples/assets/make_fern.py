#!/usr/bin/env python3
"""Writes fern.gltf: a potted fern of alpha-masked leaf cards on a tiled floor, every buffer and image
embedded (base64), for the gallery and the loader tests. Not run by the build; the .gltf is committed.

    python3 examples/assets/make_fern.py > examples/assets/fern.gltf
"""
import base64, json, math, struct, zlib


def png(width, height, pixel):
    rows = b"".join(b"\0" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


def leaf(x, y):
    # A frond: leaflets along a central rib, opaque inside, clear outside (alpha 0 or 255).
    u, v = (x + 0.5) / 128, (y + 0.5) / 128
    rib = abs(u - 0.5)
    along = v
    width = 0.42 * math.sin(math.pi * along) * (0.6 + 0.4 * abs(math.sin(along * math.pi * 9)))
    inside = rib < width and 0.03 < along < 0.97
    shade = 0.7 + 0.3 * (1 - rib / 0.5)
    g = int(150 * shade) if rib > 0.02 else 90
    return (int(50 * shade), g, int(35 * shade), 255 if inside else 0)


def tiles(x, y):
    dark = ((x // 32) + (y // 32)) % 2
    joint = x % 32 == 0 or y % 32 == 0
    c = (70, 62, 58) if dark else (200, 190, 170)
    return (40, 38, 36, 255) if joint else (*c, 255)


positions, normals, uvs, indices, primitives = [], [], [], [], []


def quad(corners, uv_scale, material):
    base = len(positions)
    a, b, c, d = corners
    n = [b[i] - a[i] for i in range(3)], [d[i] - a[i] for i in range(3)]
    normal = [n[0][1] * n[1][2] - n[0][2] * n[1][1], n[0][2] * n[1][0] - n[0][0] * n[1][2], n[0][0] * n[1][1] - n[0][1] * n[1][0]]
    length = math.sqrt(sum(x * x for x in normal))
    for p, t in zip(corners, [(0, uv_scale), (uv_scale, uv_scale), (uv_scale, 0), (0, 0)]):
        positions.append(p)
        normals.append([x / length for x in normal])
        uvs.append(t)
    first = len(indices)
    indices.extend([base, base + 1, base + 2, base, base + 2, base + 3])
    primitives.append((first, material))


quad([(-3, 0, 3), (3, 0, 3), (3, 0, -3), (-3, 0, -3)], 6, 0)
for k in range(9):
    turn = 2 * math.pi * k / 9
    lean = 0.5 + 0.25 * math.sin(k * 2.1)
    out, side = (math.cos(turn), 0, math.sin(turn)), (-math.sin(turn), 0, math.cos(turn))
    length, half = 1.6, 0.35
    tip = (out[0] * math.sin(lean) * length, 0.1 + math.cos(lean) * length, out[2] * math.sin(lean) * length)
    quad([(-side[0] * half, 0.1, -side[2] * half), (side[0] * half, 0.1, side[2] * half),
          (tip[0] + side[0] * half, tip[1], tip[2] + side[2] * half), (tip[0] - side[0] * half, tip[1], tip[2] - side[2] * half)], 1, 1)

blob = b"".join(struct.pack("<3f", *p) for p in positions) + b"".join(struct.pack("<3f", *n) for n in normals) + \
       b"".join(struct.pack("<2f", *t) for t in uvs) + b"".join(struct.pack("<I", i) for i in indices)
nv = len(positions)
views = [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * nv}, {"buffer": 0, "byteOffset": 12 * nv, "byteLength": 12 * nv},
         {"buffer": 0, "byteOffset": 24 * nv, "byteLength": 8 * nv}, {"buffer": 0, "byteOffset": 32 * nv, "byteLength": 4 * len(indices)}]
accessors = [
    {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
     "min": [min(p[i] for p in positions) for i in range(3)], "max": [max(p[i] for p in positions) for i in range(3)]},
    {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"}]
prims = []
for first, material in primitives:
    accessors.append({"bufferView": 3, "byteOffset": 4 * first, "componentType": 5125, "count": 6, "type": "SCALAR"})
    prims.append({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": len(accessors) - 1, "material": material})


def data_uri(kind, data):
    return "data:" + kind + ";base64," + base64.b64encode(data).decode()


gltf = {
    "asset": {"version": "2.0", "generator": "rtwave examples/assets/make_fern.py"},
    "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 1.4, 4.2], "rotation": [-0.0998, 0, 0, 0.995]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "znear": 0.01, "aspectRatio": 1.78}}],
    "meshes": [{"name": "fern", "primitives": prims}],
    "materials": [
        {"name": "tiles", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 0.45}},
        {"name": "fronds", "alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": True,
         "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}, "metallicFactor": 0, "roughnessFactor": 1}}],
    "textures": [{"source": 0}, {"source": 1}],
    "images": [{"uri": data_uri("image/png", png(128, 128, tiles))}, {"uri": data_uri("image/png", png(128, 128, leaf))}],
    "buffers": [{"byteLength": len(blob), "uri": data_uri("application/octet-stream", blob)}],
    "bufferViews": views, "accessors": accessors,
}
print(json.dumps(gltf, indent=1))
