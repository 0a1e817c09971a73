"""Where the rest pose's error lies: depth (z, along the front camera's axis) or the image plane.

For whole clips of a built dataset (session 11): per group (the val split's unseen family, the
training split's seen families) and motion, the rest pose's MPJPE against the clip (the mean
distance of a joint from its rest position), and the mean |dz| and |(dx, dy)| of that offset.
A front view shows dz only as a change of scale.

  /usr/bin/python3 experiments/small-zoo/depth_share.py [DATASET] [SAMPLES_PER_SPLIT]
  (defaults: datasets/zoo-30k, 400)
"""
import collections
import json
import math
import os
import struct
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "datasets/zoo-30k"
limit = int(sys.argv[2]) if len(sys.argv) > 2 else 400
shards = os.path.join(root, "shards")
if not os.path.isdir(shards):
    sys.exit(f"{root}: no shards/ folder; build the dataset first (datasets/README.md)")

sums = collections.defaultdict(lambda: [0.0, 0.0, 0.0, 0])  # error, |dz|, |dxy|, joint-frames
taken = collections.Counter()
for name in sorted(os.listdir(shards)):
    if min(taken["train"], taken["val"]) >= limit:
        break
    with open(os.path.join(shards, name), "rb") as f:
        size = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(size))
        base = 8 + size
        records = json.loads(header["__metadata__"]["samples"])

        def floats(slot, field):
            entry = header[f"{slot:04d}/{field}"]
            begin, end = entry["data_offsets"]
            f.seek(base + begin)
            data = f.read(end - begin)
            return struct.unpack(f"<{len(data) // 4}f", data), entry["shape"]

        for slot, record in enumerate(records):
            info = record["info"]
            split = info["split"]
            if split not in ("train", "val") or taken[split] >= limit:
                continue
            taken[split] += 1
            positions, shape = floats(slot, "positions")
            rest, _ = floats(slot, "rest")
            frames, joints = shape[0], shape[1]
            group = "unseen family (val)" if split == "val" and info["split_reason"] == \
                "unseen_family" else ("seen families (train)" if split == "train" else None)
            if group is None:
                continue
            s = sums[(group, info["motion"])]
            for l in range(frames):
                for j in range(joints):
                    d = [positions[(l * joints + j) * 3 + k] - rest[j * 3 + k] for k in range(3)]
                    s[0] += math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
                    s[1] += abs(d[2])
                    s[2] += math.sqrt(d[0] ** 2 + d[1] ** 2)
                    s[3] += 1

print("| group | motion | rest-pose MPJPE | mean abs dz | mean abs (dx, dy) |")
print("|---|---|---:|---:|---:|")
for (group, motion), (error, dz, dxy, n) in sorted(sums.items()):
    print(f"| {group} | {motion} | {error / n:.4f} | {dz / n:.4f} | {dxy / n:.4f} |")
