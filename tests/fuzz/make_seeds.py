#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
#
# make_seeds.py — builds the glTF fuzzer's seed corpus from ../shared/scenes into a
# directory given on the command line (run time only: no scene is copied into the repo).
# Self-contained inputs only, since the fuzzer loads each input alone: .glb files as they
# are, and every .gltf packed twice, as a GLB and as JSON with data: URI buffers, with
# external images kept when small and dropped (with the textures that use them) otherwise.
# Inputs above --max-bytes are skipped: libFuzzer mutates small inputs faster.
import argparse
import base64
import json
import os
import struct
import sys


def pad4(data, byte=b"\0"):
    return data + byte * (-len(data) % 4)


def glb(doc, bin_bytes):
    js = pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if bin_bytes is not None:
        b = pad4(bin_bytes)
        chunks += struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def read_uri(folder, uri):
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    with open(os.path.join(folder, uri), "rb") as f:
        return f.read()


def drop_textures(doc):
    """Removes images, textures and samplers, and every reference to a texture."""
    for key in ("images", "textures", "samplers"):
        doc.pop(key, None)

    def strip(node):
        if isinstance(node, dict):
            for k in [k for k in node if k.endswith("Texture")]:
                del node[k]
            for v in node.values():
                strip(v)
        elif isinstance(node, list):
            for v in node:
                strip(v)

    strip(doc.get("materials", []))


def pack_gltf(path, max_image_bytes):
    """One buffer holding every buffer (and the small images), for GLB and data: URI."""
    folder = os.path.dirname(path)
    with open(path, "rb") as f:
        doc = json.load(f)
    images = doc.get("images", [])
    if any("uri" in im and not im["uri"].startswith("data:") and
           os.path.getsize(os.path.join(folder, im["uri"])) > max_image_bytes for im in images):
        drop_textures(doc)
        images = []
    blob = b""
    offsets = []
    for buf in doc.get("buffers", []):
        offsets.append(len(blob))
        blob = pad4(blob + read_uri(folder, buf["uri"]))
    for view in doc.get("bufferViews", []):
        view["byteOffset"] = view.get("byteOffset", 0) + offsets[view.get("buffer", 0)]
        view["buffer"] = 0
    for im in images:
        if "uri" in im:
            data = read_uri(folder, im.pop("uri"))
            doc.setdefault("bufferViews", []).append(
                {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
            im["bufferView"] = len(doc["bufferViews"]) - 1
            im.setdefault("mimeType", "image/png" if data[:4] == b"\x89PNG" else "image/jpeg")
            blob = pad4(blob + data)
    if blob:
        doc["buffers"] = [{"byteLength": len(blob)}]
    else:
        doc.pop("buffers", None)
    as_glb = glb(doc, blob if blob else None)
    if blob:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    as_json = json.dumps(doc, indent=1).encode()
    return as_glb, as_json


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("scenes", help="the shared/scenes folder")
    ap.add_argument("out", help="the corpus folder to fill")
    ap.add_argument("--max-bytes", type=int, default=65536)
    ap.add_argument("--max-image-bytes", type=int, default=32768)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    written = skipped = 0

    def emit(name, data):
        nonlocal written, skipped
        if len(data) > args.max_bytes:
            skipped += 1
            return
        with open(os.path.join(args.out, name), "wb") as f:
            f.write(data)
        written += 1

    for root, _, files in sorted(os.walk(args.scenes)):
        for name in sorted(files):
            path = os.path.join(root, name)
            stem = os.path.splitext(name)[0]
            try:
                if name.lower().endswith(".glb"):
                    if os.path.getsize(path) <= args.max_bytes:
                        with open(path, "rb") as f:
                            emit(name, f.read())
                    else:
                        skipped += 1
                elif name.lower().endswith(".gltf"):
                    as_glb, as_json = pack_gltf(path, args.max_image_bytes)
                    emit(stem + ".packed.glb", as_glb)
                    emit(stem + ".embedded.gltf", as_json)
            except (OSError, ValueError, KeyError) as e:
                print(f"make_seeds: skipping {path}: {e}", file=sys.stderr)
    print(f"make_seeds: {written} seeds in {args.out}, {skipped} over {args.max_bytes} bytes skipped")


if __name__ == "__main__":
    main()
