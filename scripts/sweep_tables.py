#!/usr/bin/env python3
"""The tables of an ablation sweep's README, from experiments/<name>/results-<variant>.json.

  scripts/sweep_tables.py experiments/ablations [--reference full]

Table 1: each variant's model (after IK) per split, mean +- spread over cases.
Table 2: each variant's difference from the reference, paired over the same test cases
(variant - reference; positive = the variant is worse), with a 95% bootstrap interval over
cases: the cases vary far more between each other than the variants do, so only the paired
difference says whether a variant is really better or worse. Seeded: the same JSONs give the
same intervals; the bootstrap is scripts/paired.py's, the one every table in experiments/ uses.
Plain Python (no numpy), as sweep.sh runs it.
"""
import argparse
import glob
import json
import os
import random
import sys

sys.dont_write_bytecode = True  # importing paired.py leaves no scripts/__pycache__ in the tree
from paired import RESAMPLES, difference_cell  # noqa: E402 (scripts/paired.py, beside this file)

GROUPS = [("unseen_family", "unseen family"), ("unseen_motion", "unseen motion"), ("overall", "all")]


def load(path):
    with open(path) as f:
        return json.load(f)


def variant_name(path):
    return os.path.basename(path)[len("results-") : -len(".json")]


def summary_cell(results, group, metric):
    by_split = results["methods"]["model"]["by_split"]
    node = by_split["overall"] if group == "overall" else by_split["categories"].get(group, {})
    if metric not in node:
        return "-"
    m = node[metric]["mean_of_k"]
    return f"{m['mean']:.4f} +- {m['std']:.4f}"


def per_case(results, metric):
    """{case id: (split reason, mean over the k samples)} for the model."""
    out = {}
    for case in results["cases"]:
        values = case["metrics"]["model"].get(metric)
        if values:
            out[case["id"]] = (case["split_reason"], sum(values) / len(values))
    return out


def paired_cell(reference, variant, group, metric, rng):
    ref, var = per_case(reference, metric), per_case(variant, metric)
    ids = sorted(i for i in ref if i in var and (group == "overall" or ref[i][0] == group))
    if not ids:
        return "-"
    return difference_cell([var[i][1] - ref[i][1] for i in ids], rng, mark=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="experiments/<name> with results-<variant>.json")
    parser.add_argument("--reference", default="full", help="the variant the others are compared to")
    args = parser.parse_args()
    paths = sorted(glob.glob(os.path.join(args.folder, "results-*.json")))
    results = {variant_name(p): load(p) for p in paths}

    print("| variant | MPJPE unseen family | MPJPE unseen motion | MPJPE all | CD all | MPJPE swapped video |")
    print("|---|---|---|---|---|---|")
    for name, r in results.items():
        cells = [summary_cell(r, g, "mpjpe") for g, _ in GROUPS]
        cells += [summary_cell(r, "overall", "cd"), summary_cell(r, "overall", "mpjpe_swapped")]
        print(f"| {name} | " + " | ".join(cells) + " |")

    reference = results.get(args.reference)
    others = [n for n in results if n != args.reference]
    if reference is None or not others:
        return
    print()
    print(f"Difference from {args.reference} in MPJPE after IK, paired over the same test cases "
          f"(variant - {args.reference}: mean [95% bootstrap interval over cases, "
          f"{RESAMPLES} resamples]; positive = the variant is worse; marked where the interval "
          "excludes 0):")
    print()
    print("| variant | " + " | ".join(label for _, label in GROUPS) + " |")
    print("|---|" + "---|" * len(GROUPS))
    for name in others:
        rng = random.Random(0)
        cells = [paired_cell(reference, results[name], g, "mpjpe", rng) for g, _ in GROUPS]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
