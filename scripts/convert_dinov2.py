#!/usr/bin/env python3
"""Convert an official DINOv2 ViT-S/14 checkpoint to the weights file SkelMo reads.

C++ cannot read a Python torch.save, so this writes the safetensors layout (an 8-byte
little-endian header length, a JSON header {name: {dtype, shape, data_offsets}}, the raw
little-endian data) with the standard library alone; no safetensors package is needed.

    /usr/bin/python3 scripts/convert_dinov2.py dinov2_vits14_pretrain.pth dinov2_vits14.safetensors

then set model.video.backbone: dinov2, model.video.patch: 14, model.video.weights: <the output>.
The parameter names of skelmo/model/dinov2.h are the official ones, so keys are only cleaned:
prefixes such as "module." or "backbone." are dropped, and mask_token (used only in pretraining)
is left out; chunked block names (blocks.<chunk>.<index>.*) become blocks.<index>.*. Checkpoints with register tokens (dinov2_*_reg4) are a different model and refused.
"""
import argparse
import json
import os
import re
import struct
import sys

# torch dtype -> (safetensors dtype, struct format character)
DTYPES = {"float32": ("F32", "f"), "float64": ("F64", "d"), "float16": ("F16", "e"),
          "int64": ("I64", "q"), "int32": ("I32", "i"), "int16": ("I16", "h"),
          "int8": ("I8", "b"), "uint8": ("U8", "B"), "bool": ("BOOL", "?")}
DROPPED = {"mask_token"}
PREFIXES = ("module.", "backbone.", "teacher.backbone.", "student.backbone.")


def clean(state):
    """The checkpoint's tensors under SkelMo's names, as float32."""
    for key in ("model", "teacher", "state_dict"):
        if isinstance(state, dict) and key in state and isinstance(state[key], dict):
            state = state[key]
    out = {}
    for name, tensor in state.items():
        for prefix in PREFIXES:
            if name.startswith(prefix):
                name = name[len(prefix):]
        # Chunked checkpoints (block_chunks > 0) store blocks.<chunk>.<index>.*: keep the index.
        name = re.sub(r"^blocks\.\d+\.(\d+)\.", r"blocks.\1.", name)
        if name in DROPPED or name.startswith("dino_head") or name.startswith("ibot_head"):
            continue
        if name.startswith("register_tokens"):
            sys.exit("convert_dinov2: %s: checkpoints with register tokens are not supported" % name)
        out[name] = tensor.detach().float().contiguous()
    return out


def write_safetensors(path, tensors):
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        tensor = tensors[name]
        dtype, fmt = DTYPES[str(tensor.dtype).replace("torch.", "")]
        values = tensor.flatten().tolist()
        data = struct.pack("<%d%s" % (len(values), fmt), *values)
        header[name] = {"dtype": dtype, "shape": list(tensor.shape),
                        "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for blob in blobs:
            f.write(blob)
    os.replace(tmp, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("checkpoint", help="official .pth (e.g. dinov2_vits14_pretrain.pth)")
    parser.add_argument("output", help="weights file for model.video.weights")
    args = parser.parse_args()
    import torch  # only needed here; Debian's python3-torch works

    state = torch.load(args.checkpoint, map_location="cpu")
    tensors = clean(state)
    if "pos_embed" not in tensors or "patch_embed.proj.weight" not in tensors:
        sys.exit("convert_dinov2: %s does not look like a DINOv2 ViT (no pos_embed/patch_embed)"
                 % args.checkpoint)
    write_safetensors(args.output, tensors)
    dim = tensors["cls_token"].shape[-1]
    print("wrote %d tensors (width %d) to %s" % (len(tensors), dim, args.output))


if __name__ == "__main__":
    main()
