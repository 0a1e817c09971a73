"""How much of the rest pose's error a front video can show (session 5).

Splits the rest pose's MPJPE over 16-frame training windows of the zoo dataset into the
per-frame centroid shift (its image-plane part and its depth part) and the pose around the
centroid, and measures what knowing the window's first frame would give. Reads the shards
directly (dataset format 2). Needs python3-numpy (Debian apt).

  /usr/bin/python3 experiments/small-zoo/observability.py [DATASET] [SHARDS]
"""
import collections
import json
import os
import struct
import sys

import numpy as np

root = sys.argv[1] if len(sys.argv) > 1 else "datasets/zoo-small"
shards = int(sys.argv[2]) if len(sys.argv) > 2 else 12
folder = os.path.join(root, "shards")
rows = collections.defaultdict(list)
for name in sorted(os.listdir(folder))[:shards]:
    f = open(os.path.join(folder, name), "rb")
    n = struct.unpack("<Q", f.read(8))[0]
    header = json.loads(f.read(n))
    records = json.loads(header["__metadata__"]["samples"])

    def tensor(slot, field):
        entry = header["%04d/%s" % (slot, field)]
        begin, end = entry["data_offsets"]
        f.seek(8 + n + begin)
        return np.frombuffer(f.read(end - begin), dtype="<f4").reshape(entry["shape"])

    for slot, record in enumerate(records):
        if record["info"]["split"] != "train":
            continue
        positions, rest = tensor(slot, "positions"), tensor(slot, "rest")  # [L, J, 3], [J, 3]
        for start in (0, 12, 24):
            p = positions[start:start + 16]
            if len(p) < 16:
                continue
            offset = p - rest[None]                      # [16, J, 3]
            centroid = offset.mean(1)                    # [16, 3]
            row = (np.linalg.norm(offset, axis=-1).mean(),
                   np.linalg.norm(centroid[:, :2], axis=-1).mean(),
                   np.abs(centroid[:, 2]).mean(),
                   np.linalg.norm(offset - centroid[:, None], axis=-1).mean(),
                   np.linalg.norm(centroid - centroid[0], axis=-1).mean(),
                   np.linalg.norm(p - p[0:1], axis=-1).mean())
            rows[record["info"]["motion"]].append(row)
            rows["all"].append(row)

print("| motion | windows | rest MPJPE | centroid x,y | centroid z | pose about the centroid "
      "| centroid change in the window | first frame held |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for motion in sorted(rows, key=lambda m: (m == "all", m)):
    mean = np.array(rows[motion]).mean(0)
    print("| %s | %d | " % (motion, len(rows[motion])) + " | ".join("%.4f" % v for v in mean) + " |")
