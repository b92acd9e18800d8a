#!/usr/bin/python3
"""scripts/convert_shapevae.py on synthetic checkpoints in both released
layouts (Michelangelo's Lightning file, MeshAnything V2's plain state dict):
every shape-model tensor comes out bit for bit under meshlm's names, the CLIP
parts are left out, and the names and shapes are exactly the encoder tensors
meshlm's own model file of that config holds (what model.encoder.init
checks before it copies anything).
    tests/scripts/test_convert_shapevae.py BUILD/meshlm"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest

import torch

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SCRIPT = os.path.join(ROOT, "scripts", "convert_shapevae.py")
MESHLM = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(ROOT, "build", "meshlm")
ENCODER = "point_encoder.model.shape_model."


def read_safetensors(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        data = f.read()
    meta = header.pop("__metadata__", {})
    tensors = {k: (v["dtype"], tuple(v["shape"]), data[v["data_offsets"][0]:v["data_offsets"][1]]) for k, v in header.items()}
    return tensors, meta


def as_torch(dtype, shape, raw):
    assert dtype == "F32", dtype
    return torch.frombuffer(bytearray(raw), dtype=torch.float32).reshape(shape).clone()


class ConvertShapeVae(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        # The tiny model with its geometry decoder: the shapes a converted
        # file of this config must have.
        text = open(os.path.join(ROOT, "configs", "model", "tiny.yaml")).read()
        text = text.replace("encoder: {", "encoder: {occupancy_decoder: true, ", 1)
        cls.config = os.path.join(cls.tmp.name, "tiny-occupancy.yaml")
        open(cls.config, "w").write(text)
        reference = os.path.join(cls.tmp.name, "reference.safetensors")
        subprocess.run([MESHLM, "init-model", "--config", cls.config, "--out", reference, "--seed", "3"], check=True,
                       capture_output=True)
        tensors, _ = read_safetensors(reference)
        cls.expected = {k: v for k, v in tensors.items() if k.startswith(ENCODER)}
        assert any(".geo_decoder." in k for k in cls.expected), "init-model wrote no geometry decoder"

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def convert(self, state, name):
        ckpt = os.path.join(self.tmp.name, name + ".ckpt")
        out = os.path.join(self.tmp.name, name + ".safetensors")
        torch.save(state, ckpt)
        subprocess.run([sys.executable, SCRIPT, ckpt, out, "--model-config", self.config], check=True, capture_output=True)
        return read_safetensors(out)

    def check(self, tensors, meta):
        self.assertEqual(set(tensors), set(self.expected))
        for k, (dtype, shape, raw) in self.expected.items():
            self.assertEqual(tensors[k][0], "F32", k)
            self.assertEqual(tensors[k][1], shape, k)
            self.assertEqual(tensors[k][2], raw, k)  # bit for bit
        self.assertIn("occupancy_decoder: true", meta["meshlm.model_config"])

    def test_lightning_checkpoint_of_michelangelo(self):
        state = {"model.shape_model." + k[len(ENCODER):]: as_torch(*v) for k, v in self.expected.items()}
        state["model.clip_model.text_projection"] = torch.ones(4, 4)  # CLIP: left out
        self.check(*self.convert({"state_dict": state, "epoch": 7}, "michelangelo"))

    def test_plain_state_dict_of_meshanything(self):
        state = {k: as_torch(*v) for k, v in self.expected.items()}
        state["decoder.model.decoder.embed_tokens.weight"] = torch.zeros(3, 2)  # the OPT decoder: left out
        self.check(*self.convert(state, "meshanything"))

    def test_half_precision_tensors_become_float32(self):
        state = {k: as_torch(*v).half() for k, v in self.expected.items()}
        tensors, _ = self.convert(state, "half")
        for k, (dtype, shape, raw) in self.expected.items():
            got = as_torch(*tensors[k])
            self.assertTrue(torch.equal(got, as_torch(dtype, shape, raw).half().float()), k)

    def test_a_checkpoint_without_a_shape_model_is_refused(self):
        ckpt = os.path.join(self.tmp.name, "empty.ckpt")
        torch.save({"state_dict": {"model.clip_model.x": torch.ones(1)}}, ckpt)
        r = subprocess.run([sys.executable, SCRIPT, ckpt, os.path.join(self.tmp.name, "x.safetensors"), "--model-config",
                            self.config], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no tensor under", r.stderr)


if __name__ == "__main__":
    unittest.main()
