#!/usr/bin/python3
# Writes the seed inputs of fuzz_safetensors (fuzz/seeds/safetensors/): two
# small valid files, so that mutations start from headers the reader accepts.
# Plain struct and json: the format needs nothing else.
import json
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "safetensors")


def write(name, tensors, meta=None):
    header, data = {}, b""
    if meta:
        header["__metadata__"] = meta
    for key, (dtype, shape, raw) in tensors.items():
        header[key] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        data += raw
    text = json.dumps(header).encode()
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + data)


os.makedirs(HERE, exist_ok=True)
write("two_tensors.safetensors",
      {"a": ("F32", [2, 2], struct.pack("<4f", 1, 2, 3, 4)), "b": ("I64", [3], struct.pack("<3q", 1, 2, 3))},
      {"format": "pt"})
write("scalar_bf16.safetensors", {"s": ("BF16", [], b"\x80\x3f"), "e": ("U8", [0], b"")})
