#!/usr/bin/env python3
"""The sampler's choice among its candidates (sample/animate.h), replayed from `skelmo eval` runs.

  /usr/bin/python3 scripts/candidate_rule.py EVAL_DIR ... [--advantages 0,0.3,0.5,0.7,1]

Each EVAL_DIR holds a results.json of `skelmo eval --methods model,static` with
sample.choose_by_silhouette on: every case records each candidate's video cost and MPJPE
(candidate_{model,searched,search}_{cost,mpjpe}). For each value of sample.rigid_advantage the
rule is replayed on every case (the rest pose's search where its cost is below that share of the
better articulated candidate's, else the cheaper of the model's and the model searched, ties to
the model), and the mean MPJPE is printed with its ratio to the rest pose held (static), next to
each candidate alone and the oracle (the lowest MPJPE of the three per case). Per EVAL_DIR and
over all of them. Standard library only.
"""
import argparse
import json
import sys

CANDIDATES = ("model", "searched", "search")


def fail(message):
    """Bad input: one line on stderr, exit 2."""
    print(message, file=sys.stderr)
    sys.exit(2)


def cases(path):
    """(rest MPJPE, {candidate: (cost, mpjpe)}) per case and sample."""
    try:
        with open(path + "/results.json") as f:
            results = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}/results.json: cannot be read ({e})")
    out = []
    for case in results["cases"]:
        metrics = case["metrics"]
        model, rest = metrics["model"], metrics["static"]["mpjpe"][0]
        if "candidate_model_cost" not in model:
            fail(f"{path}/results.json: case {case['id']} records no candidates "
                 "(run with sample.choose_by_silhouette on, at ea28a25 or later)")
        for k in range(len(model["candidate_model_cost"])):
            out.append((rest, {c: (model[f"candidate_{c}_cost"][k], model[f"candidate_{c}_mpjpe"][k])
                               for c in CANDIDATES}))
    return out


def chosen(candidates, advantage):
    model, searched, search = (candidates[c][0] for c in CANDIDATES)
    if search < advantage * min(model, searched):
        return "search"
    return "searched" if searched < model else "model"


def report(name, rows, advantages):
    rest = sum(r for r, _ in rows) / len(rows)
    line = lambda label, value: print(f"| {name} | {label} | {value:.4f} | {value / rest:.2f}x |")
    line("rest pose held", rest)
    for c in CANDIDATES:
        line(f"{c} alone", sum(cand[c][1] for _, cand in rows) / len(rows))
    line("oracle", sum(min(v[1] for v in cand.values()) for _, cand in rows) / len(rows))
    for a in advantages:
        line(f"rule, rigid_advantage {a:g}",
             sum(cand[chosen(cand, a)][1] for _, cand in rows) / len(rows))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--advantages", default="0,0.3,0.5,0.7,0.8,1")
    args = parser.parse_args()
    advantages = [float(a) for a in args.advantages.split(",")]
    print("| cases | choice | MPJPE | / rest pose |\n|---|---|---:|---:|")
    every = []
    for run in args.runs:
        rows = cases(run)
        every += rows
        report(f"{run} ({len(rows)})", rows, advantages)
    if len(args.runs) > 1:
        report(f"all ({len(every)})", every, advantages)


if __name__ == "__main__":
    main()
