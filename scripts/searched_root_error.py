#!/usr/bin/env python3
"""How far the searched root held is from the truth, against the rest pose held, over whole clips.

  /usr/bin/python3 scripts/searched_root_error.py DATASET [--split train|val] [--by reason|family|motion]

Reads a dataset made by `skelmo dataset tracks` (shards with `roots`, datasets/README.md) with the
standard library alone and prints, per group of samples that have a search, the mean joint error
of the rest pose and of the rest pose moved by the searched root (model.representation=
search_offset's origin), in normalized units. Samples without a search (no plain backdrop) are
left out: their origin is the rest pose. experiments/representation cites it.
"""
import argparse
import json
import math
import struct


def shard_reader(path):
    """name -> (values, shape) of a safetensors-layout F32 tensor."""
    data = open(path, "rb").read()
    n = struct.unpack("<Q", data[:8])[0]
    header = json.loads(data[8 : 8 + n])

    def get(name):
        begin, end = header[name]["data_offsets"]
        values = struct.unpack("<%df" % ((end - begin) // 4), data[8 + n + begin : 8 + n + end])
        return values, header[name]["shape"]

    return header, get


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", help="a dataset made by skelmo dataset tracks")
    parser.add_argument("--split", default="val", help="the split to read (default val)")
    parser.add_argument("--by", default="reason", choices=["reason", "family", "motion"],
                        help="group by split reason, family or family and motion")
    args = parser.parse_args()
    manifest = json.load(open(args.dataset + "/manifest.json"))["samples"]
    groups = {}
    readers = {}
    for s in manifest:
        if s["split"] != args.split:
            continue
        if s["shard"] not in readers:
            readers[s["shard"]] = shard_reader("%s/shards/shard-%05d.safetensors" % (args.dataset, s["shard"]))
        header, get = readers[s["shard"]]
        name = lambda key: "%04d/%s" % (s["slot"], key)
        if name("roots") not in header:
            continue  # no search: the rest pose is the origin
        roots, _ = get(name("roots"))  # [L, 3, 4]
        truth, shape = get(name("positions"))  # [L, J, 3]
        rest, _ = get(name("rest"))  # [J, 3]
        frames, joints = shape[0], shape[1]
        errors = [0.0, 0.0]
        for l in range(frames):
            m = roots[l * 12 : (l + 1) * 12]
            for j in range(joints):
                p = rest[j * 3 : j * 3 + 3]
                moved = [m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3] for r in range(3)]
                t = truth[(l * joints + j) * 3 : (l * joints + j) * 3 + 3]
                errors[0] += math.dist(p, t)
                errors[1] += math.dist(moved, t)
        key = {"reason": s["split_reason"], "family": s["category"], "motion": s["category"] + " " + s["motion"]}[args.by]
        groups.setdefault(key, []).append([e / (frames * joints) for e in errors])
    print("| %s | n | rest pose held | searched root held |" % args.by)
    print("|---|---:|---:|---:|")
    for key in sorted(groups):
        v = groups[key]
        print("| %s | %d | %.4f | %.4f |" % (key, len(v), sum(e[0] for e in v) / len(v), sum(e[1] for e in v) / len(v)))


if __name__ == "__main__":
    main()
