#!/usr/bin/env python3
"""One table over the views of scripts/real_render_bench.sh (issue 31).

  /usr/bin/python3 scripts/views_table.py EVAL_DIR ...   > README-part.md

Each EVAL_DIR holds a results.json of `skelmo eval` (methods model and static at least, the
sampler's candidates recorded). Per EVAL_DIR (a view), the mean over cases of MPJPE after IK,
raw and root-aligned (each frame moved so the root joint is at the origin), and its ratio to the
rest pose held: the sampler's output, the model alone (its candidate before the root search),
the optimization baseline when it ran, and the sampler with another case's video (before IK,
raw only); then the heading error of each (which way the output faces). Standard library only.
"""
import json
import sys

ROWS = (  # (label, method, metric prefix)
    ("rest pose held", "static", "mpjpe"),
    ("model alone", "model", "candidate_model_mpjpe"),
    ("sampler", "model", "mpjpe"),
    ("optimization baseline", "optimize", "mpjpe"),
)


def fail(message):
    """Bad input: one line on stderr, exit 2."""
    print(message, file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path + "/results.json") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}/results.json: cannot be read ({e})")


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def column(results):
    """label -> (raw, root-aligned, heading error) means over cases, and the swapped video's raw
    mean."""
    out = {}
    for label, method, metric in ROWS:
        raw, aligned, heading = [], [], []
        for case in results["cases"]:
            m = case["metrics"].get(method, {})
            if metric in m:
                raw.append(m[metric][0])
                aligned.append(m[metric + "_root_aligned"][0])
                key = metric.replace("mpjpe", "heading_error_degrees")
                heading.append(m[key][0] if key in m else float("nan"))
        if raw:
            out[label] = (mean(raw), mean(aligned), mean(heading))
    swapped = [c["metrics"]["model"]["mpjpe_swapped"][0] for c in results["cases"]
               if "mpjpe_swapped" in c["metrics"].get("model", {})]
    return out, mean(swapped)


def main():
    dirs = sys.argv[1:]
    if not dirs:
        fail("views_table.py: give the eval folders, one per view")
    runs = [load(d) for d in dirs]
    columns = [column(r) for r in runs]
    heads = []
    for d, r in zip(dirs, runs):
        p = r["protocol"]
        heads.append(f"{p['heading']:g} deg ({p['cases']} cases)")
    print(f"Protocol: {runs[0]['protocol']['camera']}; DDIM-{runs[0]['protocol']['ddim_steps']}; "
          f"checkpoint {runs[0]['protocol'].get('checkpoint', '-')}.\n")
    print("MPJPE after IK (normalized units), raw / root-aligned, and the ratio to the rest pose "
          "held (raw / root-aligned):\n")
    print("| | " + " | ".join(heads) + " |")
    print("|---|" + "---:|" * len(heads))
    for label, _, _ in ROWS:
        cells = []
        for values, _ in columns:
            if label not in values:
                cells.append("-")
                continue
            raw, aligned, _ = values[label]
            rest_raw, rest_aligned, _ = values["rest pose held"]
            cells.append(f"{raw:.4f} / {aligned:.4f} ({raw / rest_raw:.2f}x / "
                         f"{aligned / rest_aligned:.2f}x)")
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("| sampler with another case's video, before IK | "
          + " | ".join(f"{s:.4f}" for _, s in columns) + " |")
    print("\nWhich way the output faces: the turn about the vertical between it and the truth, "
          "degrees, mean over frames and cases (eval's heading_error_degrees; 90 = a side view read "
          "as a front one):\n")
    print("| | " + " | ".join(heads) + " |")
    print("|---|" + "---:|" * len(heads))
    for label, _, _ in ROWS:
        cells = [f"{values[label][2]:.1f}" if label in values else "-" for values, _ in columns]
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
