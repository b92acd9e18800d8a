#!/usr/bin/python3
"""Writes the golden files that tests/test_model_parity.cpp checks meshlm's
MeshLM against: random weights under the official MeshAnything V2 names, a
batch of inputs, and the outputs of an independent plain-torch forward.

Run once with Debian's python3-torch (no transformers needed):
    /usr/bin/python3 tests/golden/make_model_goldens.py
The reference below follows MeshAnything V2 / HF OPT / Michelangelo semantics
in plain torch ops; it shares no code with meshlm.
"""
import json
import math
import os
import struct

import torch
import torch.nn.functional as F

HERE = os.path.dirname(os.path.abspath(__file__))

# Sizes: keep in step with tests/test_model_parity.cpp.
BINS = 128
VOCAB = BINS + 1 + 3          # amt alphabet + bos/eos/pad
ROLES = 10
MAX_FACES = 20
NUM_LATENTS = 8
COND = NUM_LATENTS + 1
MAX_POS = int(MAX_FACES * 9 * 0.7) + 3 + COND
DEC = dict(layers=2, hidden=32, heads=4, ffn=64)
ENC = dict(width=32, heads=4, enc_layers=1, dec_layers=1, embed_dim=8, freqs=8)


def write_safetensors(path, tensors):
    names = sorted(tensors)
    header, blobs, offset = {}, [], 0
    codes = {torch.float32: "F32", torch.int64: "I64", torch.bool: "BOOL"}
    for n in names:
        t = tensors[n].contiguous()
        data = t.numpy().tobytes()
        header[n] = {"dtype": codes[t.dtype], "shape": list(t.shape), "data_offsets": [offset, offset + len(data)]}
        offset += len(data)
        blobs.append(data)
    text = json.dumps(header).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)


def make_weights(pre_ln, gen):
    w = {}
    def rnd(name, *shape, scale=0.2):
        w[name] = torch.randn(*shape, generator=gen) * scale
    def linear(name, i, o, bias=True):
        rnd(name + ".weight", o, i, scale=1.0 / math.sqrt(i))
        if bias:
            rnd(name + ".bias", o, scale=0.05)
    def ln(name, d):
        w[name + ".weight"] = 1 + 0.1 * torch.randn(d, generator=gen)
        w[name + ".bias"] = 0.05 * torch.randn(d, generator=gen)
    h, E = DEC["hidden"], ENC["width"]
    d = "transformer.model.decoder."
    rnd(d + "embed_tokens.weight", VOCAB, h)
    rnd(d + "embed_positions.weight", MAX_POS + 2, h)
    rnd(d + "token_embed_positions.weight", ROLES, h)
    rnd(d + "cond_embed.weight", 2, h)
    for i in range(DEC["layers"]):
        p = d + f"layers.{i}."
        for n in ("q_proj", "k_proj", "v_proj", "out_proj"):
            linear(p + "self_attn." + n, h, h)
        ln(p + "self_attn_layer_norm", h)
        linear(p + "fc1", h, DEC["ffn"])
        linear(p + "fc2", DEC["ffn"], h)
        ln(p + "final_layer_norm", h)
    if pre_ln:
        ln(d + "final_layer_norm", h)
    rnd("transformer.lm_head.weight", VOCAB, h, scale=1.0 / math.sqrt(h))
    linear("cond_head_proj", E, h)
    linear("cond_proj", 2 * E, h)
    s = "point_encoder.model.shape_model."
    rnd(s + "encoder.query", COND, E, scale=0.5)
    linear(s + "encoder.input_proj", 3 * (2 * ENC["freqs"] + 1) + 3, E)
    c = s + "encoder.cross_attn."
    linear(c + "attn.c_q", E, E, bias=False)
    linear(c + "attn.c_kv", E, 2 * E, bias=False)
    linear(c + "attn.c_proj", E, E)
    ln(c + "ln_1", E); ln(c + "ln_2", E); ln(c + "ln_3", E)
    linear(c + "mlp.c_fc", E, 4 * E); linear(c + "mlp.c_proj", 4 * E, E)
    def blocks(prefix, n):
        for i in range(n):
            b = prefix + f"resblocks.{i}."
            linear(b + "attn.c_qkv", E, 3 * E, bias=False)
            linear(b + "attn.c_proj", E, E)
            ln(b + "ln_1", E); ln(b + "ln_2", E)
            linear(b + "mlp.c_fc", E, 4 * E); linear(b + "mlp.c_proj", 4 * E, E)
    blocks(s + "encoder.self_attn.", ENC["enc_layers"])
    ln(s + "encoder.ln_post", E)
    linear(s + "pre_kl", E, 2 * ENC["embed_dim"])
    linear(s + "post_kl", ENC["embed_dim"], E)
    blocks(s + "transformer.", ENC["dec_layers"])
    return w


def lin(w, name, x):
    b = w.get(name + ".bias")
    return F.linear(x, w[name + ".weight"], b)


def layer_norm(w, name, x):
    return F.layer_norm(x, (x.shape[-1],), w[name + ".weight"], w[name + ".bias"], 1e-5)


# ---- Michelangelo encoder -------------------------------------------------
def qkv_attention(q, k, v, heads):  # q: B T H C layouts as Michelangelo
    scale = 1 / math.sqrt(math.sqrt(q.shape[-1]))
    weight = torch.einsum("bthc,bshc->bhts", q * scale, k * scale).softmax(-1)
    return torch.einsum("bhts,bshc->bthc", weight, v)


def self_block(w, p, x):
    B, T, E = x.shape
    H = ENC["heads"]
    h = layer_norm(w, p + "ln_1", x)
    qkv = lin(w, p + "attn.c_qkv", h).view(B, T, H, -1)
    q, k, v = torch.split(qkv, E // H, dim=-1)
    x = x + lin(w, p + "attn.c_proj", qkv_attention(q, k, v, H).reshape(B, T, E))
    h = layer_norm(w, p + "ln_2", x)
    return x + lin(w, p + "mlp.c_proj", F.gelu(lin(w, p + "mlp.c_fc", h)))


def encode_latents(w, pc):
    s = "point_encoder.model.shape_model."
    xyz, normals = pc[..., :3], pc[..., 3:]
    freqs = 2.0 ** torch.arange(ENC["freqs"], dtype=torch.float32)
    emb = (xyz[..., None] * freqs).view(*xyz.shape[:-1], -1)
    data = lin(w, s + "encoder.input_proj", torch.cat([xyz, emb.sin(), emb.cos(), normals], -1))
    B, E, H = pc.shape[0], ENC["width"], ENC["heads"]
    x = w[s + "encoder.query"][None].expand(B, -1, -1)
    c = s + "encoder.cross_attn."
    q = lin(w, c + "attn.c_q", layer_norm(w, c + "ln_1", x)).view(B, COND, H, -1)
    kv = lin(w, c + "attn.c_kv", layer_norm(w, c + "ln_2", data)).view(B, data.shape[1], H, -1)
    k, v = torch.split(kv, E // H, dim=-1)
    x = x + lin(w, c + "attn.c_proj", qkv_attention(q, k, v, H).reshape(B, COND, E))
    x = x + lin(w, c + "mlp.c_proj", F.gelu(lin(w, c + "mlp.c_fc", layer_norm(w, c + "ln_3", x))))
    for i in range(ENC["enc_layers"]):
        x = self_block(w, s + f"encoder.self_attn.resblocks.{i}.", x)
    return layer_norm(w, s + "encoder.ln_post", x)


def prefix(w, pc):
    s = "point_encoder.model.shape_model."
    feats = encode_latents(w, pc)
    mean = lin(w, s + "pre_kl", feats[:, 1:])[..., :ENC["embed_dim"]]
    x = lin(w, s + "post_kl", mean)
    for i in range(ENC["dec_layers"]):
        x = self_block(w, s + f"transformer.resblocks.{i}.", x)
    head = lin(w, "cond_head_proj", feats[:, :1])
    rest = lin(w, "cond_proj", torch.cat([feats[:, 1:], x], -1))
    return feats, torch.cat([head, rest], 1)


# ---- OPT decoder (HF semantics) ----------------------------------------------
def opt_logits(w, pre_ln, embeds, segment, mask):
    d = "transformer.model.decoder."
    B, T, h = embeds.shape
    H = DEC["heads"]
    positions = (torch.cumsum(mask.long(), 1) * mask.long() - 1) + 2
    x = embeds + w[d + "cond_embed.weight"][segment] + w[d + "embed_positions.weight"][positions]
    causal = torch.tril(torch.ones(T, T, dtype=torch.bool))
    allowed = causal[None, None] & mask[:, None, None, :]
    for i in range(DEC["layers"]):
        p = d + f"layers.{i}."
        r = x
        y = layer_norm(w, p + "self_attn_layer_norm", x) if pre_ln else x
        q = lin(w, p + "self_attn.q_proj", y) * (h // H) ** -0.5
        k = lin(w, p + "self_attn.k_proj", y)
        v = lin(w, p + "self_attn.v_proj", y)
        sh = lambda t: t.view(B, T, H, -1).transpose(1, 2)
        scores = sh(q) @ sh(k).transpose(-1, -2)
        scores = scores.masked_fill(~allowed, float("-inf"))
        att = torch.nan_to_num(scores.softmax(-1), 0.0) @ sh(v)
        x = r + lin(w, p + "self_attn.out_proj", att.transpose(1, 2).reshape(B, T, h))
        if not pre_ln:
            x = layer_norm(w, p + "self_attn_layer_norm", x)
        r = x
        y = layer_norm(w, p + "final_layer_norm", x) if pre_ln else x
        x = r + lin(w, p + "fc2", F.relu(lin(w, p + "fc1", y)))
        if not pre_ln:
            x = layer_norm(w, p + "final_layer_norm", x)
    if pre_ln:
        x = layer_norm(w, d + "final_layer_norm", x)
    return x @ w["transformer.lm_head.weight"].T


def main():
    for pre_ln in (True, False):
        tag = "pre_ln" if pre_ln else "post_ln"
        gen = torch.Generator().manual_seed(1234 if pre_ln else 4321)
        w = make_weights(pre_ln, gen)
        B, P = 2, 64
        xyz = torch.rand(B, P, 3, generator=gen) - 0.5
        nrm = F.normalize(torch.randn(B, P, 3, generator=gen), dim=-1)
        pc = torch.cat([xyz, nrm], -1)
        lengths = [12, 7]  # mesh tokens incl. bos and eos
        L = max(lengths)
        tokens = torch.full((B, L), 2, dtype=torch.long)
        roles = torch.full((B, L), 2, dtype=torch.long)
        mask = torch.zeros(B, L, dtype=torch.bool)
        for b, n in enumerate(lengths):
            tokens[b, 0], roles[b, 0] = 0, 0
            tokens[b, 1:n - 1] = torch.randint(3, VOCAB, (n - 2,), generator=gen)
            roles[b, 1:n - 1] = torch.randint(3, ROLES, (n - 2,), generator=gen)
            tokens[b, n - 1], roles[b, n - 1] = 1, 1
            mask[b, :n] = True
        with torch.no_grad():
            feats, pre = prefix(w, pc)
            d = "transformer.model.decoder."
            tok_emb = w[d + "embed_tokens.weight"][tokens] + w[d + "token_embed_positions.weight"][roles]
            embeds = torch.cat([pre, tok_emb], 1)
            segment = torch.cat([torch.zeros(B, COND, dtype=torch.long), torch.ones(B, L, dtype=torch.long)], 1)
            full_mask = torch.cat([torch.ones(B, COND, dtype=torch.bool), mask], 1)
            logits = opt_logits(w, pre_ln, embeds, segment, full_mask)[:, COND - 1:COND - 1 + L]
            targets = tokens.masked_fill(~mask, -100)
            loss = F.cross_entropy(logits.reshape(B * L, -1), targets.reshape(-1), ignore_index=-100)
        write_safetensors(os.path.join(HERE, f"model_{tag}_weights.safetensors"), w)
        write_safetensors(os.path.join(HERE, f"model_{tag}_io.safetensors"), {
            "input.points": pc, "input.tokens": tokens, "input.roles": roles, "input.mask": mask,
            "output.encode_latents": feats, "output.prefix": pre, "output.logits": logits,
            "output.loss": loss.reshape(1),
        })
        print(tag, "loss", float(loss))


if __name__ == "__main__":
    main()
