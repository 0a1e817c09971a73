#!/usr/bin/env python3
"""The protocol's MPJPE on each clip's first model window against the whole clip, model and rest
pose, by split reason and by motion: the trainer's validation sees only the first window.

usage: /usr/bin/python3 experiments/small-zoo/first_window.py EVAL_DIR...
(eval directories written by `skelmo eval` from bd44926 on, with mpjpe_first_window)
"""
import json
import sys
from collections import defaultdict


def load(directory):
    path = directory.rstrip("/") + "/results.json"
    try:
        with open(path) as f:
            return json.load(f)["cases"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"first_window.py: {path}: {e}")


def table(cases):
    groups = defaultdict(lambda: [0, 0.0, 0.0, 0.0, 0.0])  # n, first model, first rest, clip ...
    for c in cases:
        model, rest = c["metrics"]["model"], c["metrics"]["static"]
        if "mpjpe_first_window" not in model:
            sys.exit("first_window.py: no mpjpe_first_window (an eval from before bd44926)")
        values = (model["mpjpe_first_window"][0], rest["mpjpe_first_window"][0],
                  model["mpjpe"][0], rest["mpjpe"][0])
        for key in (c["split_reason"], f"{c['split_reason']}: {c['motion']}", "all"):
            g = groups[key]
            g[0] += 1
            for i, v in enumerate(values):
                g[1 + i] += v
    print("| cases | n | first window: model / rest | whole clip: model / rest |")
    print("|---|---:|---|---|")
    for key in sorted(groups, key=lambda k: (k == "all", k)):
        n, fm, fr, cm, cr = groups[key]
        print(f"| {key} | {n} | {fm / n:.4f} / {fr / n:.4f} ({(fm - fr) / fr * 100:+.1f}%) "
              f"| {cm / n:.4f} / {cr / n:.4f} ({(cm - cr) / cr * 100:+.1f}%) |")


if len(sys.argv) < 2:
    sys.exit(__doc__)
for directory in sys.argv[1:]:
    print(f"\n{directory}\n")
    table(load(directory))
