#!/usr/bin/env python3
"""PyTorch twin of the C++ SkelMo training step, for a LibTorch-vs-PyTorch speed benchmark.

  /usr/bin/python3 scripts/bench_twin.py --config configs/small.yaml [--steps 5] [--warmup 2]
      [--joints 24] [--batch 0] [--threads 2] [--json out.json]

Debian's python3-torch 1.13 (the libtorch of the C++ build). Mirrors the C++ SkelMoModel (module
names, parameter count, shapes, ops) of skelmo/model/{denoiser,attention,video,injection,topology,
representation}, fit/tracks (joint_grid_place), the loss of diffusion/gaussian, the batch of
model/synthetic.cpp at the sizes of `skelmo bench model` (cli/bench.cpp), and the timing of
model/benchmark.cpp time_steps: condition + loss (forward), backward, AdamW + zero_grad, fastest
step after the warmup. No C++ weights, other outputs: only the work is the same. scripts/bench.sh
runs it beside `build/skelmo bench model` in the same run on the same threads and puts its
step_seconds next to LibTorch's as a ratio. Prints and writes (--json) framework, torch, threads,
parameters, step_seconds, forward/backward/optimizer_seconds (of that step), steps (all, warmup
first), dims (the keys of the C++ results.json).
"""
import argparse
import functools
import json
import math
import os
import time

import torch
import torch.nn.functional as F
import yaml
from torch import nn

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLACE_SIGMA = 1.5  # denoiser.cpp kPlaceSigma
FRAME_MARGIN, MIN_FRAME_HALF_EXTENT = 1.4, 0.1  # render/framing.h
SELF, PARENT, CHILD, SIBLING, NONE, END_EFFECTOR, RELATION_TYPES = range(7)  # topology.h
# What the twin mirrors; any other value is refused rather than benchmarked as something else.
MIRRORED = {"model.tracks": [False], "model.heading": [False], "model.video.backbone": ["conv"],
            "model.topology_bias": ["embedding"], "model.fusion.mode": ["bidirectional", "one_way"],
            "model.representation": ["global", "rest_offset", "search_offset"],
            "diffusion.objective": ["diffusion"], "diffusion.schedule": ["cosine"],
            "diffusion.cond_dropout": [0.0], "model.injection.mask": [True]}

def load_config(paths):
    """base.yaml (the C++ defaults), then each file, left to right, after the files it `extends`;
    a file reached twice is applied once (core/config_io.cpp)."""
    config, loaded = {}, set()

    def merge(base, over):
        for key, value in over.items():
            nested = isinstance(value, dict) and isinstance(base.get(key), dict)
            base[key] = merge(base[key], value) if nested else value
        return base

    def load(file):
        if os.path.realpath(file) in loaded:
            return
        loaded.add(os.path.realpath(file))
        try:
            with open(file) as f:
                root = yaml.safe_load(f) or {}
        except (OSError, yaml.YAMLError) as e:
            raise ValueError(f"cannot read config file '{file}': {e}".replace("\n", " "))
        if not isinstance(root, dict):
            raise ValueError(f"{file}: expected a map of sections")
        parents = root.pop("extends", [])
        for parent in [parents] if isinstance(parents, str) else parents:
            load(os.path.join(os.path.dirname(file), parent))
        merge(config, root)

    for file in [os.path.join(REPO, "configs", "base.yaml")] + paths:
        load(file)
    for key, mirrored in MIRRORED.items():
        value = functools.reduce(lambda node, part: node[part], key.split("."), config)
        if value not in mirrored:
            raise ValueError(f"{', '.join(paths)}: {key} {value} is not mirrored (only {mirrored})")
    return config

# attention.cpp. A topology term (attention.h TopologyTerm) is a dict: index [B, 1, .., 1, Q, K]
# with key_table and query_table [E, C] (the skeletal terms), or bias (broadcast to the logits).
def attention(q, k, v, mask=None, topology=None):
    """q [..., H, Q, C], k, v [..., H, K, C] -> [..., H, Q, C]; mask bool, true = may attend."""
    scale = 1.0 / math.sqrt(q.size(-1))
    qs = q * scale
    logits = torch.matmul(qs, k.transpose(-2, -1))  # [..., H, Q, K]
    topology = topology or {}
    if "index" in topology:  # one batched matmul per sample and query (key) joint
        B, Q, K, C = q.size(0), q.size(-2), k.size(-2), q.size(-1)
        flat, shape = topology["index"].reshape(-1), logits.shape
        qm = qs.flatten(1, -3).transpose(1, 2)  # [B, Q, M, C], M = the middle dims
        logits = logits.reshape(B, qm.size(2), Q, K)
        e = topology["key_table"].index_select(0, flat).view(B, Q, K, C)
        logits = logits + torch.matmul(qm, e.transpose(-2, -1)).transpose(1, 2)
        e = (topology["query_table"] * scale).index_select(0, flat).view(B, Q, K, C)
        km = k.flatten(1, -3).transpose(1, 2)  # [B, K, M, C]
        logits = logits + torch.matmul(km, e.permute(0, 2, 3, 1)).permute(0, 2, 3, 1)
        logits = logits.view(shape)
    if "bias" in topology:
        logits = logits + topology["bias"]
    if mask is not None:  # the lowest finite value: a fully masked row is uniform, not NaN
        bias = torch.zeros(mask.shape, dtype=logits.dtype)
        logits = logits + bias.masked_fill(mask.logical_not(), torch.finfo(logits.dtype).min)
    out = torch.matmul(torch.softmax(logits, -1), v)
    if mask is not None:
        valid = mask.any(-1, keepdim=True)
        if not valid.all().item():
            out = out * valid.to(out.dtype)
    return out

def to_heads(t, seq, parts, heads):
    """t [d0..d(n-1), parts*H*Ch], sequence at seq -> parts x [batch..., H, S, Ch] views."""
    n = t.dim() - 1
    sizes = list(t.shape[:-1]) + [parts, heads, t.size(-1) // (parts * heads)]
    perm = [n] + [i for i in range(n) if i != seq] + [n + 1, seq, n + 2]
    return t.view(sizes).permute(perm).unbind(0)

def from_heads(o, seq, n):
    """o [batch..., H, S, Ch] -> [d0..d(n-1), H*Ch], the sequence back at seq."""
    batch = iter(range(n - 1))
    moved = o.permute([n if i == seq else next(batch) for i in range(n)] + [n - 1, n + 1])
    return moved.reshape(list(moved.shape[:-2]) + [o.size(-3) * o.size(-1)])

def inverted_dropout(x, p, training):
    """attention.cpp's: zero with probability p, the rest times 1 / (1 - p). The C++ fills its mask
    from a counter-based hash on all threads; PyTorch has no such op, so the twin takes its fastest
    native way: a rand_like >= p mask (F.dropout made the twin's step 10% slower, 1.10 against
    1.00 s, measured alternately)."""
    keep = (torch.rand_like(x) >= p).to(x.dtype) if training and p > 0.0 else None
    return x if keep is None else x * keep * (1.0 / (1.0 - p))

class MultiHeadAttention(nn.Module):
    """Attention along one axis of token tensors: self (qkv) or cross (q, kv), then proj."""

    def __init__(self, dim, heads, cross=False, dropout=0.0):
        super().__init__()
        self.heads, self.dropout = heads, dropout
        if cross:
            self.q, self.kv = nn.Linear(dim, dim), nn.Linear(dim, 2 * dim)
        else:
            self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x, seq, mask=None, topology=None):
        """Self-attention along dimension seq of x [..., C] -> x's shape."""
        out = attention(*to_heads(self.qkv(x), seq, 3, self.heads), mask, topology)
        out = self.proj(from_heads(out, seq, x.dim() - 1))
        return inverted_dropout(out, self.dropout, self.training)

    def cross(self, x, context, seq, mask=None, terms=None):
        """Queries along seq of x [..., Q, C], keys/values along seq of context [..., K, C]."""
        k, v = to_heads(self.kv(context), seq, 2, self.heads)
        out = attention(to_heads(self.q(x), seq, 1, self.heads)[0], k, v, mask, terms)
        return inverted_dropout(self.proj(from_heads(out, seq, x.dim() - 1)), self.dropout,
                                self.training)

class Mlp(nn.Module):
    def __init__(self, dim, hidden, dropout=0.0):
        super().__init__()
        self.fc1, self.fc2, self.dropout = nn.Linear(dim, hidden), nn.Linear(hidden, dim), dropout

    def forward(self, x):
        h = inverted_dropout(F.gelu(self.fc1(x)), self.dropout, self.training)
        return inverted_dropout(self.fc2(h), self.dropout, self.training)

def sinusoidal_embedding(positions, dim):  # positions [N] -> [N, C] float
    half = dim // 2
    freqs = torch.exp(torch.arange(half, dtype=torch.float) * (-math.log(10000.0) / max(half, 1)))
    args = positions.float().unsqueeze(-1) * freqs
    emb = torch.cat([torch.cos(args), torch.sin(args)], -1)
    return torch.cat([emb, torch.zeros(emb.size(0), 1)], -1) if dim % 2 else emb

def patch_grid(h, w, dtype):  # the (row, col) of every patch of an h x w grid -> [h*w, 2]
    rows = torch.arange(h, dtype=dtype).repeat_interleave(w)
    return torch.stack([rows, torch.arange(w, dtype=dtype).repeat(h)], -1)

def place_embedding(place, dim):
    """place [..., 2] (row, col) -> [..., C]: rows in the first half of the channels."""
    halves = [sinusoidal_embedding(place.select(-1, axis).flatten(), d)
              .view(place.shape[:-1] + (d,)) for axis, d in ((0, dim // 2), (1, dim - dim // 2))]
    return torch.cat(halves, -1).to(place.dtype)

class ConvBackbone(nn.Module):
    """Up to two strided 3x3 convs (C/4, C/2), a patchifying conv, grid position, LayerNorm."""

    def __init__(self, dim, patch):
        super().__init__()
        self.dim, layers, stride, channels = dim, [], 1, 6  # RGB and its change
        while stride < 4 and patch % (stride * 2) == 0:
            out = max(dim // (4 // stride), 8)
            layers += [nn.Conv2d(channels, out, 3, stride=2, padding=1), nn.GELU()]
            channels, stride = out, stride * 2
        self.stem = nn.Sequential(*layers)
        self.proj = nn.Conv2d(channels, dim, patch // stride, stride=patch // stride)
        self.norm = nn.LayerNorm(dim)

    def forward(self, images):
        """images with their change [B, 6, H, W] -> tokens [B, P, C]."""
        x = self.proj(self.stem(images))  # [B, C, h, w]; an empty stem passes images on
        position = place_embedding(patch_grid(x.size(2), x.size(3), x.dtype), self.dim)
        return self.norm(x.flatten(2).transpose(1, 2) + position)

class VideoEncoder(nn.Module):
    """Layers of spatial (per frame) then temporal (per patch) attention and an MLP."""

    def __init__(self, dim, heads, layers, mlp_ratio, dropout):
        super().__init__()
        self.dim, self.norm = dim, nn.LayerNorm(dim)
        self.layers = nn.ModuleList([nn.ModuleDict({
            "norm1": nn.LayerNorm(dim), "spatial": MultiHeadAttention(dim, heads, dropout=dropout),
            "norm2": nn.LayerNorm(dim), "temporal": MultiHeadAttention(dim, heads, dropout=dropout),
            "norm3": nn.LayerNorm(dim), "mlp": Mlp(dim, int(dim * mlp_ratio), dropout),
        }) for _ in range(layers)])

    def forward(self, tokens, frame_mask):
        """tokens [B, L, P, C], frame_mask [B, L] -> [B, L, P, C]; frame l at position l + 1."""
        L = tokens.size(1)
        x = tokens + sinusoidal_embedding(torch.arange(1, L + 1), self.dim).unsqueeze(1)
        key_mask = frame_mask.bool().view(-1, 1, 1, 1, L)
        for layer in self.layers:
            x = x + layer["spatial"](layer["norm1"](x), 2)
            x = x + layer["temporal"](layer["norm2"](x), 1, key_mask)
            x = x + layer["mlp"](layer["norm3"](x))
        return self.norm(x)

class TopologyEmbedding(nn.Module):
    """topology.cpp, embedding mode: AnyTop q/k embeddings of (capped) hop and relation."""

    def __init__(self, head_dim, hop_cap):
        super().__init__()
        self.head_dim, self.hop_cap = head_dim, hop_cap
        for name, rows in (("hop_query", hop_cap + 1), ("hop_key", hop_cap + 1),
                           ("relation_query", RELATION_TYPES), ("relation_key", RELATION_TYPES)):
            self.register_parameter(name, nn.Parameter(torch.randn(rows, head_dim) * 0.02))

    def forward(self, hops, relations):
        """hops, relations [B, J, J] -> the term for q [B, L+1, H, J, C]."""
        hop = hops.clamp(0, self.hop_cap).long()
        relation = relations.clamp(0, RELATION_TYPES - 1).long()
        key, query = [(e_hop.unsqueeze(1) + e_rel.unsqueeze(0)).reshape(-1, self.head_dim)
                      for e_hop, e_rel in ((self.hop_key, self.relation_key),
                                           (self.hop_query, self.relation_query))]
        return {"index": (hop * RELATION_TYPES + relation).unsqueeze(1).unsqueeze(1),
                "key_table": key, "query_table": query}  # one row per (hop, relation) pair

def injection_mask(skin, joint_mask):  # [B, J, J] bool: (W W^T > 0) | I, never a padded key
    w, eye = (skin > 0).float(), torch.eye(skin.size(1), dtype=torch.bool)
    return ((torch.matmul(w, w.transpose(1, 2)) > 0) | eye) & joint_mask.bool().unsqueeze(1)

class DenoiserBlock(nn.Module):
    """denoiser.cpp: skeletal, temporal, fusion, injection, MLP; pre-norm residuals."""

    def __init__(self, dim, heads, mlp_ratio, dropout, fusion, injection, injection_heads):
        super().__init__()
        self.fusion, self.injection, hidden = fusion, injection, int(dim * mlp_ratio)
        self.norm_skeletal, self.norm_temporal = nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.skeletal = MultiHeadAttention(dim, heads, dropout=dropout)
        self.temporal = MultiHeadAttention(dim, heads, dropout=dropout)
        self.norm_joints, self.norm_video = nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.s_from_x = MultiHeadAttention(dim, heads, cross=True, dropout=dropout)
        if fusion == "bidirectional":
            self.norm_video_query = nn.LayerNorm(dim)
            self.x_from_s = MultiHeadAttention(dim, heads, cross=True, dropout=dropout)
            self.norm_video_mlp, self.video_mlp = nn.LayerNorm(dim), Mlp(dim, hidden, dropout)
        if injection:
            self.norm_inject = nn.LayerNorm(dim)
            self.inject = MultiHeadAttention(dim, injection_heads, cross=True, dropout=dropout)
        self.norm_mlp, self.mlp = nn.LayerNorm(dim), Mlp(dim, hidden, dropout)

    def forward(self, h, video, ctx):
        """h [B, L+1, J, C] (rest token first), video [B, L, P, C] -> the same two."""
        h = h + self.skeletal(self.norm_skeletal(h), 2, ctx["joint_keys"], ctx["topology"])
        h = h + self.temporal(self.norm_temporal(h), 1, ctx["temporal_mask"])
        frames = h[:, 1:]  # per frame, joints <-> patches (Sec. 4.3); not the rest token
        s = self.norm_joints(frames)
        if self.fusion == "bidirectional":  # X <- S first (Eq. 5)
            video = video + self.x_from_s.cross(self.norm_video_query(video), s, 2,
                                                ctx["joint_keys"], ctx["patch_joint"])
            video = video + self.video_mlp(self.norm_video_mlp(video))
        frames = frames + self.s_from_x.cross(s, self.norm_video(video), 2, None,
                                              ctx["joint_patch"])  # Eq. 4
        h = torch.cat([h[:, :1], frames], 1)
        if self.injection:  # every (frame, joint) token queries the J texture features at once
            q = self.norm_inject(h).reshape(h.size(0), -1, h.size(3))
            inject = self.inject.cross(q, ctx["joint_features"], 1, ctx["injection_keys"])
            h = h + inject.view(h.shape)
        return h + self.mlp(self.norm_mlp(h)), video

class SkelMoModel(nn.Module):
    """denoiser.cpp SkelMoModelImpl with the conv backbone; m is the config's model section."""

    def __init__(self, m):
        super().__init__()
        self.m, dim, heads, inj = m, m["dim"], m["heads"], m["injection"]
        self.motion_in, self.rest_in = nn.Linear(3, dim), nn.Linear(3, dim)
        self.time_embed = nn.Sequential(nn.Linear(dim, dim), nn.SiLU(), nn.Linear(dim, dim))
        self.topology = TopologyEmbedding(dim // heads, m["hop_cap"])
        self.backbone = ConvBackbone(dim, m["video"]["patch"])
        self.video_encoder = VideoEncoder(dim, heads, m["video"]["layers"], m["mlp_ratio"],
                                          m["dropout"])
        self.null_video = nn.Parameter(torch.randn(dim) * 0.02)  # read only with cond_dropout
        if inj["enabled"]:
            self.view_in = nn.Linear(dim, dim)
            self.unskinned = nn.Parameter(torch.randn(dim) * 0.02)
        self.blocks = nn.ModuleList([
            DenoiserBlock(dim, heads, m["mlp_ratio"], m["dropout"], m["fusion"]["mode"],
                          inj["enabled"], inj["heads"]) for _ in range(m["blocks"])])
        self.norm_out, self.out = nn.LayerNorm(dim), nn.Linear(dim, 3)
        with torch.no_grad():  # a small output at initialization
            self.out.weight.mul_(0.1)
            self.out.bias.zero_()

    def condition(self, inp):
        """What does not change across denoising steps: video tokens, texture, masks, places."""
        cond = self.texture_condition(inp) if self.m["injection"]["enabled"] else {}
        video, frame_mask = inp["video"], inp["frame_mask"]
        real = frame_mask.to(video.dtype).view(video.size(0), video.size(1), 1, 1, 1)
        mean = (video * real).sum(1, keepdim=True) / real.sum(1, keepdim=True).clamp_min(1.0)
        change = (video - mean) * real  # video.cpp video_change: what moved in each frame
        flat = self.backbone(torch.cat([video.flatten(0, 1), change.flatten(0, 1)], 1))
        tokens = flat.view(video.size(0), video.size(1), flat.size(1), flat.size(2))
        cond["video"] = self.video_encoder(tokens, frame_mask)  # [B, L, P, C]
        cond["side"] = side = round(math.sqrt(cond["video"].size(2)))
        x, y, z = inp["rest"].unbind(-1)  # fit/tracks.cpp joint_grid_place: (row, col) [B, J, 2]
        seen = torch.maximum(torch.hypot(x, z), y.abs()) * inp["joint_mask"].to(x.dtype)
        span = 2.0 * (FRAME_MARGIN * seen.amax(1, keepdim=True)).clamp_min(MIN_FRAME_HALF_EXTENT)
        cond["place"] = torch.stack([(0.5 - y / span) * side - 0.5,
                                     (0.5 + x / span) * side - 0.5], -1)
        return cond

    def texture_condition(self, inp):
        """injection.cpp: joint texture features F_S [B, J, C] (Sec. 4.2), the injection mask."""
        B, N, V = inp["projections"].shape[:3]
        views = inp["views"].flatten(0, 1)  # still images: their change is zero
        flat = self.backbone(torch.cat([views, torch.zeros_like(views)], 1))  # [B N, P, C]
        side = round(math.sqrt(flat.size(1)))
        maps = self.view_in(flat).transpose(1, 2).reshape(B * N, self.m["dim"], side, side)
        sampled = F.grid_sample(maps, inp["projections"].reshape(B * N, V, 1, 2), mode="bilinear",
                                padding_mode="zeros", align_corners=False)  # [B N, C, V, 1]
        sampled = sampled.view(B, N, -1, V).transpose(2, 3)  # [B, N, V, C]
        vis = inp["visibility"].to(sampled.dtype).unsqueeze(-1)
        f_v = (sampled * vis).sum(1) / vis.sum(1).clamp_min(1.0)  # paper Eq. 1: [B, V, C]
        w = inp["skin"].clamp_min(0.0)
        total = w.sum(-1, keepdim=True)  # [B, J, 1]
        features = torch.matmul(w / total.clamp_min(1e-12), f_v)  # Eq. 2-3: F_S = W_hat F_V
        features = torch.where(total > 0, features, self.unskinned.expand_as(features))
        mask = injection_mask(inp["skin"], inp["joint_mask"])
        return {"joint_features": features, "injection_mask": mask}

    def embed(self, x_t, t, inp, cond):
        """x_t [B, L, J, 3], t [B] -> joint tokens [B, L+1, J, C], the rest token first."""
        B, L, dim = x_t.size(0), x_t.size(1), self.m["dim"]
        rest_embedding = self.rest_in(inp["rest"]).unsqueeze(1)  # [B, 1, J, C]
        place = place_embedding(cond["place"], dim).unsqueeze(1)
        h = torch.cat([rest_embedding, self.motion_in(x_t) + rest_embedding], 1) + place
        time_ = self.time_embed(sinusoidal_embedding(t, dim))
        position = sinusoidal_embedding(torch.arange(L + 1), dim)  # [L+1, C]
        return h + time_.view(B, 1, 1, -1) + position.unsqueeze(1)

    def context(self, inp, cond, L):
        """The per-forward masks and terms every block reads (denoiser.h BlockContext)."""
        B, J, T = inp["rest"].size(0), inp["rest"].size(1), L + 1
        ctx = {"topology": self.topology(inp["hops"], inp["relations"]),
               "joint_keys": inp["joint_mask"].bool().view(B, 1, 1, 1, J)}
        index = torch.arange(T)  # the band, the rest token always seen, padded frames never
        band = (index.unsqueeze(1) - index.unsqueeze(0)).abs() <= self.m["temporal_window"] // 2
        band = band | (index == 0).unsqueeze(0)
        keys = torch.cat([torch.ones(B, 1, dtype=torch.bool), inp["frame_mask"].bool()], 1)
        ctx["temporal_mask"] = (band.unsqueeze(0) & keys.unsqueeze(1)).view(B, 1, 1, T, T)
        # video.cpp place_bias: -d^2 / (2 sigma^2) between each joint's place and each patch
        grid = patch_grid(cond["side"], cond["side"], cond["place"].dtype)
        d2 = (cond["place"].unsqueeze(1).unsqueeze(-2) - grid).pow(2).sum(-1)  # [B, 1, J, P]
        near = -d2 / (2.0 * PLACE_SIGMA * PLACE_SIGMA)
        ctx["joint_patch"] = {"bias": near.unsqueeze(2)}  # [B, 1, 1, J, P]
        ctx["patch_joint"] = {"bias": near.transpose(-1, -2).unsqueeze(2)}  # [B, 1, 1, P, J]
        if self.m["injection"]["enabled"]:
            ctx["joint_features"] = cond["joint_features"]
            ctx["injection_keys"] = cond["injection_mask"].unsqueeze(1).expand(
                B, T, J, J).reshape(B, 1, T * J, J)
        return ctx

    def forward(self, x_t, t, inp, cond):
        """x_t [B, L, J, 3], t [B] -> prediction [B, L, J, 3], zero on padding."""
        h, video = self.embed(x_t, t, inp, cond), cond["video"]
        ctx = self.context(inp, cond, x_t.size(1))
        for block in self.blocks:
            h, video = block(h, video, ctx)
        y = self.out(self.norm_out(h[:, 1:]))
        return y * motion_mask(inp).unsqueeze(-1).to(y.dtype)

    def encode_motion(self, motion, inp):
        """Global [B, L, J, 3] -> model.representation (search_offset without roots: rest)."""
        return motion if self.m["representation"] == "global" else motion - inp["rest"][:, None]

def motion_mask(inp):  # the real (frame, joint) entries [B, L, J]
    return inp["frame_mask"].bool().unsqueeze(2) & inp["joint_mask"].bool().unsqueeze(1)

def cosine_alphas_cumprod(steps):  # gaussian.cpp cosine_betas -> alpha_bar [T] float64
    f = [math.cos((u / steps + 0.008) / 1.008 * math.pi / 2) ** 2 for u in range(steps + 1)]
    betas = [min(1 - f[i + 1] / f[i], 0.999) for i in range(steps)]
    return torch.cumprod(1.0 - torch.tensor(betas, dtype=torch.double), 0)

def diffusion_loss(denoise, x0, mask, alphas_cumprod, prediction):
    """gaussian.cpp loss: x0 [B, L, J, 3], mask [B, L, J] -> the masked MSE of the network's
    target at a random timestep per sample (paper Sec. 4.4)."""
    t = torch.randint(0, alphas_cumprod.size(0), (x0.size(0),))
    noise = torch.randn_like(x0)
    ab = alphas_cumprod.index_select(0, t).to(x0.dtype).view(-1, 1, 1, 1)
    x_t = ab.sqrt() * x0 + (1.0 - ab).sqrt() * noise
    target = (x0 if prediction == "x0" else noise if prediction == "eps"
              else ab.sqrt() * noise - (1.0 - ab).sqrt() * x0)  # v
    error = (denoise(x_t, t) - target).square()
    weight = mask.to(error.dtype).unsqueeze(-1).expand_as(error)
    return (error * weight).sum() / weight.sum().clamp_min(1.0)

def synthetic_batch(batch, frames, joints, image, views, view_size, vertices):
    """synthetic.cpp: random trees, video, views, skin; every joint and frame real.
    -> (inputs, motion [B, L, J, 3] global positions near the rest pose)."""
    B, L, J, V = batch, frames, joints, vertices
    parents = (torch.rand(B, J) * torch.arange(J)).long()  # joint j's parent in [0, j)
    parents[:, 0] = -1
    eye = torch.eye(J, dtype=torch.bool).expand(B, J, J)
    child_of = F.one_hot(parents.clamp_min(0), J).bool() & parents.ge(0).unsqueeze(-1)
    hops = torch.full((B, J, J), J + 1, dtype=torch.long)
    hops[child_of | child_of.transpose(1, 2)] = 1
    hops[eye] = 0
    for k in range(J):  # Floyd-Warshall over a batch of trees (setup, not timed)
        hops = torch.minimum(hops, hops[:, :, k:k + 1] + hops[:, k:k + 1, :])
    sibling = (parents.unsqueeze(2) == parents.unsqueeze(1)) & parents.ge(0).unsqueeze(2)
    relations = torch.where(child_of, PARENT, torch.where(child_of.transpose(1, 2), CHILD,
                                                          torch.where(sibling, SIBLING, NONE)))
    relations[eye] = torch.where(child_of.any(1), SELF, END_EFFECTOR).reshape(-1)
    rest = torch.rand(B, J, 3) - 0.5
    index = torch.arange(J).view(1, J, 1)
    first, second = torch.randint(0, J, (B, 1, V)), torch.randint(0, J, (B, 1, V))
    inp = {"rest": rest, "joint_mask": torch.ones(B, J, dtype=torch.bool),
           "frame_mask": torch.ones(B, L, dtype=torch.bool), "hops": hops,
           "relations": relations, "video": torch.rand(B, L, 3, image, image),
           "views": torch.rand(B, views, 3, view_size, view_size),
           "projections": torch.rand(B, views, V, 2) * 2.0 - 1.0,
           "visibility": torch.rand(B, views, V) > 0.3,
           "skin": (index == first).float() * 0.7 + (index == second).float() * 0.3}
    drift = torch.cumsum(torch.randn(B, L, 1, 3) * 0.05, 1)
    return inp, rest.unsqueeze(1) + drift + torch.randn(B, L, J, 3) * 0.02

def time_steps(model, config, inp, motion, optimizer, count):
    """benchmark.cpp time_steps: [(forward, backward, optimizer) seconds] of each step."""
    mask, times, d = motion_mask(inp), [], config["diffusion"]
    alphas_cumprod = cosine_alphas_cumprod(d["steps"])  # once, as GaussianDiffusion's
    for _ in range(count):
        t0 = time.perf_counter()
        cond = model.condition(inp)
        loss = diffusion_loss(lambda x, t: model(x, t, inp, cond), model.encode_motion(motion, inp),
                              mask, alphas_cumprod, d["prediction"])
        t1 = time.perf_counter()
        loss.backward()
        t2 = time.perf_counter()
        optimizer.step()
        optimizer.zero_grad(set_to_none=False)  # as LibTorch 1.13's zero_grad
        times.append((t1 - t0, t2 - t1, time.perf_counter() - t2))
    return times

def main():
    parser = argparse.ArgumentParser(description="PyTorch twin of `skelmo bench model`")
    parser.error = lambda message: parser.exit(2, f"bench_twin.py: error: {message}\n")
    parser.add_argument("--config", "-c", required=True, action="append",
                        help="config file, e.g. configs/small.yaml; repeat to layer overlays")
    ranges = {"steps": (1, 1000, 5, "timed steps"), "warmup": (0, 1000, 2, "untimed steps first"),
              "joints": (1, 1024, 24, "joints per skeleton"), "threads": (1, 1024, 2, "threads"),
              "batch": (0, 65536, 0, "batch size; 0 = train.batch_size")}
    for name, (_, _, default, text) in ranges.items():
        parser.add_argument(f"--{name}", type=int, default=default, help=text)
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args()
    for name, (low, high, _, _) in ranges.items():
        if not low <= getattr(args, name) <= high:
            parser.error(f"--{name}: {getattr(args, name)} must be in [{low}, {high}]")
    try:
        config = load_config(args.config)
    except ValueError as e:
        parser.error(str(e))
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    data, train = config["data"], config["train"]
    dims = {"batch": args.batch or train["batch_size"], "frames": data["frames"],
            "joints": args.joints, "image": data["image_size"], "views": data["views"],
            "view_size": data["view_size"], "vertices": data["vertex_samples"]}
    model = SkelMoModel(config["model"]).train()
    inp, motion = synthetic_batch(**dims)
    optimizer = torch.optim.AdamW(model.parameters(), train["lr"], (train["beta1"], train["beta2"]),
                                  weight_decay=train["weight_decay"])
    times = time_steps(model, config, inp, motion, optimizer, args.warmup + args.steps)
    best = min(times[args.warmup:], key=sum)
    out = {"framework": "pytorch", "torch": torch.__version__, "threads": torch.get_num_threads(),
           "parameters": sum(p.numel() for p in model.parameters()),
           "step_seconds": sum(best), "forward_seconds": best[0], "backward_seconds": best[1],
           "optimizer_seconds": best[2], "steps": [sum(t) for t in times], "dims": dims}
    text = json.dumps(out, indent=2) + "\n"
    print(text, end="")
    if args.json:  # a temporary name, then renamed: never a truncated results file
        tmp = f"{args.json}.tmp{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, args.json)

if __name__ == "__main__":
    main()
