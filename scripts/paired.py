#!/usr/bin/env python3
"""Paired comparison of `skelmo eval` runs on the same cases, with 95% bootstrap intervals.

  /usr/bin/python3 scripts/paired.py [--by-motion] [--cases A:B] EVAL_DIR[:METHOD] ...

Each EVAL_DIR holds a results.json of `skelmo eval --methods model,static ...` on the same cases
(the same --split, --limit and data.root). Prints, per group of cases (each split reason, e.g.
unseen family and held-out characters, in order of first appearance, then all), the rest pose
held (static, from the first directory), each run's model MPJPE after IK, and each run's
difference from the rest pose and from the first run: mean [95% bootstrap interval over cases].
--by-motion groups by family and motion instead. --cases A:B keeps the cases A to B-1 in the
eval's order (`skelmo eval --limit N` takes the first N of one fixed shuffle, so `--cases 48:` of
a --limit 100 run are the cases a --limit 48 run never saw). EVAL_DIR:METHOD compares that method
of the run instead of its model (e.g. `runs/e-test-searchonly:search`).

The one bootstrap of experiments/: scripts/sweep_tables.py draws its intervals with
bootstrap_interval too. Percentile bootstrap of the mean difference over cases, 10,000
resamples, seeded, so the same results give the same intervals. Standard library only.
"""
import argparse
import json
import random
import sys

RESAMPLES = 10000


def mean(values):
    return sum(values) / len(values)


def bootstrap_interval(differences, rng, resamples=RESAMPLES):
    """95% percentile bootstrap interval of the mean of `differences` (cases drawn with
    replacement by `rng`, a random.Random)."""
    n = len(differences)
    means = sorted(mean([differences[rng.randrange(n)] for _ in range(n)])
                   for _ in range(resamples))
    return means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def difference_cell(differences, rng, mark=False):
    """'+0.0012 [-0.0003, +0.0027]': the mean difference and its interval; with `mark`, ' (worse)'
    or ' (better)' where the interval excludes 0 (positive = worse)."""
    low, high = bootstrap_interval(differences, rng)
    text = f"{mean(differences):+.4f} [{low:+.4f}, {high:+.4f}]"
    if mark:
        text += " (worse)" if low > 0 else " (better)" if high < 0 else ""
    return text


def load(directory, group, cases_slice):
    """{case id: (group, {method: mpjpe})} of one eval directory."""
    try:
        with open(f"{directory}/results.json") as f:
            cases = json.load(f)["cases"][cases_slice]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"{directory}/results.json: not a skelmo eval result ({e})")
    return {c["id"]: (group(c), {m: v["mpjpe"][0] for m, v in c["metrics"].items()})
            for c in cases}


def case_slice(text):
    """'A:B' (either side may be empty) -> slice(A, B)."""
    try:
        start, end = text.split(":")
        return slice(int(start) if start else None, int(end) if end else None)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not A:B, e.g. 48:")


def main():
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__.split("\n\n", 2)[2])
    parser.add_argument("--by-motion", action="store_true", help="group by family and motion")
    parser.add_argument("--cases", type=case_slice, default=slice(None), metavar="A:B",
                        help="keep the cases A to B-1 in the eval's order")
    parser.add_argument("directories", nargs="+", metavar="EVAL_DIR[:METHOD]")
    args = parser.parse_args()
    directories = [d.split(":")[0] for d in args.directories]
    methods = [(d.split(":") + ["model"])[1] for d in args.directories]
    group = (lambda c: f"{c['family']} {c['motion']}") if args.by_motion else (
        lambda c: c["split_reason"])
    runs = [load(d, group, args.cases) for d in directories]
    ids = sorted(runs[0])
    for run, directory in zip(runs, directories):
        if sorted(run) != ids:
            sys.exit(f"{directory}/results.json: its cases differ from {directories[0]}'s")
    # group -> case ids (split reasons in order of first appearance, motions sorted), then all
    groups = {}
    for i in sorted(ids, key=lambda i: runs[0][i][0]) if args.by_motion else ids:
        groups.setdefault(runs[0][i][0], []).append(i)
    groups["all"] = ids
    rng = random.Random(0)
    print("| cases | n | rest pose held | run | model | model - rest pose | model - first run |")
    print("|---|---:|---:|---|---:|---|---|")
    for group, members in groups.items():
        rest = [runs[0][i][1]["static"] for i in members]
        first = [runs[0][i][1][methods[0]] for i in members]
        for run, directory, method in zip(runs, args.directories, methods):
            model = [run[i][1][method] for i in members]
            to_rest = difference_cell([m - r for m, r in zip(model, rest)], rng)
            to_first = (difference_cell([m - f for m, f in zip(model, first)], rng)
                        if run is not runs[0] else "")
            print(f"| {group} | {len(members)} | {mean(rest):.4f} | {directory} | "
                  f"{mean(model):.4f} | {to_rest} | {to_first} |")


if __name__ == "__main__":
    main()
