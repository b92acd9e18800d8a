#!/usr/bin/python3
"""Converts Michelangelo's ShapeVAE weights into a meshlm model file whose
encoder (and geometry decoder) a run can start from: model.encoder.init=OUT.

    /usr/bin/python3 scripts/convert_shapevae.py shapevae-256.ckpt OUT.safetensors \
        --model-config configs/model/opt-350m.yaml

The input is a Lightning checkpoint (its "state_dict") or a plain state dict,
with the shape model under "model.shape_model." (Michelangelo's
AlignedShapeLatentPerceiver) or "point_encoder.model.shape_model."
(MeshAnything V2's checkpoint). Those tensors are written under meshlm's
names, point_encoder.model.shape_model.*, which are the official ones; the
CLIP parts are left out. The model config (YAML, its `model:` section) goes
into the file's metadata with occupancy_decoder set, as meshlm writes it;
its encoder sizes must be the checkpoint's (shapevae-256: width 768,
12 heads, 256 latents, 8 + 16 layers, embed_dim 64, the defaults of
configs/model/opt-350m.yaml). Needs Debian's python3-torch only.
"""
import argparse
import json
import struct
import sys

import torch

PREFIXES = ("point_encoder.model.shape_model.", "model.shape_model.")
DTYPES = {torch.float32: "F32", torch.float16: "F16", torch.bfloat16: "BF16"}


def shape_model_tensors(state):
    out = {}
    for name, tensor in state.items():
        for prefix in PREFIXES:
            if name.startswith(prefix):
                out["point_encoder.model.shape_model." + name[len(prefix):]] = tensor.detach().to(torch.float32).contiguous()
    return out


def write_safetensors(path, tensors, metadata):
    header, blobs, offset = {"__metadata__": metadata}, [], 0
    for name in sorted(tensors):
        t = tensors[name]
        raw = t.numpy().tobytes()
        header[name] = {"dtype": DTYPES[t.dtype], "shape": list(t.shape), "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)


def model_config_yaml(path):
    # The config's `model:` section as text, with the geometry decoder on;
    # meshlm reads it back and fills the defaults of every key not given.
    lines = open(path).read().splitlines()
    body = [l for l in lines if not l.lstrip().startswith("#") and l.strip()]
    if not body or body[0].rstrip() != "model:":
        sys.exit(f"{path}: expected a file that starts with 'model:' (configs/model/*.yaml)")
    text = "\n".join(body)
    if "occupancy_decoder" not in text:
        text = text.replace("encoder: {", "encoder: {occupancy_decoder: true, ", 1)
    return text + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("checkpoint")
    p.add_argument("out")
    p.add_argument("--model-config", required=True, help="configs/model/*.yaml with the checkpoint's encoder sizes")
    a = p.parse_args()
    state = torch.load(a.checkpoint, map_location="cpu")
    if isinstance(state, dict) and "state_dict" in state:
        state = state["state_dict"]
    tensors = shape_model_tensors(state)
    if not tensors:
        sys.exit(f"{a.checkpoint}: no tensor under {' or '.join(PREFIXES)}")
    if not any(".geo_decoder." in n for n in tensors):
        print(f"note: {a.checkpoint} has no geo_decoder: use the result with occupancy_decoder false", file=sys.stderr)
    write_safetensors(a.out, tensors, {"format": "pt", "meshlm.model_config": model_config_yaml(a.model_config)})
    print(f"wrote {a.out}: {len(tensors)} tensors")


if __name__ == "__main__":
    main()
