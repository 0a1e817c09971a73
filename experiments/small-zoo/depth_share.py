"""Where the rest pose's error lies: depth (z, along the front camera's axis) or the image plane.

For whole clips of a built dataset (session 11): per group (the val split's unseen family, the
training split's seen families) and motion, the rest pose's MPJPE against the clip (the mean
distance of a joint from its rest position), and the mean |dz| and |(dx, dy)| of that offset.
A front view shows dz only as a change of scale.

Then the same on 16-frame windows (the trainer's validation; every 4th start), beside two
oracles that take the truth's centroid depth (the mean dz over joints, per frame): "depth change"
adds only its change within the window to the rest pose (the most a reader of looming could
add), "all but the window's depth" is the truth itself moved by the window's mean centroid depth
(its error is that offset alone: what no reader of a front view can know, since the framing's
scale jitter of +-12% hides a depth of +-0.25 at 2 m).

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

WINDOW = 16
sums = collections.defaultdict(lambda: [0.0, 0.0, 0.0, 0])  # error, |dz|, |dxy|, joint-frames
windows = collections.defaultdict(lambda: [0.0, 0.0, 0.0, 0])  # rest, depth change, hidden, count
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
            offsets = [[[positions[(l * joints + j) * 3 + k] - rest[j * 3 + k] for k in range(3)]
                        for j in range(joints)] for l in range(frames)]
            for frame in offsets:
                for d in frame:
                    s[0] += math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
                    s[1] += abs(d[2])
                    s[2] += math.sqrt(d[0] ** 2 + d[1] ** 2)
                    s[3] += 1
            depth = [sum(d[2] for d in frame) / joints for frame in offsets]  # centroid dz
            w = windows[(group, info["motion"])]
            for begin in range(0, frames - WINDOW + 1, 4):
                span = range(begin, begin + WINDOW)
                mean_depth = sum(depth[l] for l in span) / WINDOW
                for l in span:
                    change = depth[l] - mean_depth
                    for d in offsets[l]:
                        w[0] += math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
                        w[1] += math.sqrt(d[0] ** 2 + d[1] ** 2 + (d[2] - change) ** 2)
                        w[2] += abs(mean_depth)
                        w[3] += 1

print("| group | motion | rest-pose MPJPE | mean abs dz | mean abs (dx, dy) |")
print("|---|---|---:|---:|---:|")
for (group, motion), (error, dz, dxy, n) in sorted(sums.items()):
    print(f"| {group} | {motion} | {error / n:.4f} | {dz / n:.4f} | {dxy / n:.4f} |")

print()
print(f"{WINDOW}-frame windows: the rest pose's MPJPE, and with the truth's centroid depth change "
      "added; the error of the truth moved by the window's mean centroid depth")
print("| group | motion | rest pose | + depth change | all but the window's depth |")
print("|---|---|---:|---:|---:|")
totals = collections.defaultdict(lambda: [0.0, 0.0, 0.0, 0])
for (group, motion), w in sorted(windows.items()):
    print(f"| {group} | {motion} | {w[0] / w[3]:.4f} | {w[1] / w[3]:.4f} | {w[2] / w[3]:.4f} |")
    totals[group] = [a + b for a, b in zip(totals[group], w)]
for group, w in sorted(totals.items()):
    print(f"| {group} | all | {w[0] / w[3]:.4f} | {w[1] / w[3]:.4f} | {w[2] / w[3]:.4f} |")
