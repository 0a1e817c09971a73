#!/usr/bin/env python3
"""The table of scripts/bench.sh: reads the runs it made and writes OUT/README.md and
OUT/results.json.  scripts/bench_table.py RUNS OUT

Every figure comes from a results.json (or sample.json) of RUNS; ratios are of figures measured in
the same run of bench.sh. The targets are issue 34's.
"""
import datetime
import json
import pathlib
import subprocess
import sys


def load(path):
    try:
        return json.loads(pathlib.Path(path).read_text())
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"scripts/bench_table.py: {path}: cannot read ({e})")


def fastest(runs, key):
    return min(runs, key=lambda r: r[key])


def row(name, value, target="", met=None):
    mark = "" if met is None else ("yes" if met else "**no**")
    return f"| {name} | {value} | {target} | {mark} |"


def step_rows(runs):
    model = fastest([load(p) for p in sorted(runs.glob("model-*/results.json"))], "step_seconds")
    twin = fastest([load(p) for p in sorted(runs.glob("twin-[0-9]*.json"))], "step_seconds")
    kept = fastest([load(p) for p in sorted(runs.glob("twin-kept-*.json"))], "step_seconds")
    share = model["gflops"] / model["peak_gflops"]
    ratio = model["step_seconds"] / twin["step_seconds"]
    ratio_kept = model["step_seconds"] / kept["step_seconds"]
    rows = [
        row("training step, configs/small.yaml (s)", f"{model['step_seconds']:.3f}"),
        row("  its GFLOP/s / the matmul peak's (same process)",
            f"{model['gflops']:.1f} / {model['peak_gflops']:.1f} = {share:.2f}", ">= 0.50",
            share >= 0.5),
        row("  LibTorch step / the PyTorch twin's (alternately, fastest of each)",
            f"{model['step_seconds']:.3f} / {twin['step_seconds']:.3f} = {ratio:.2f}", "<= 0.80",
            ratio <= 0.8),
        row("  the same, the twin with skelmo's allocator settings (MALLOC_MMAP_MAX_=0, ...)",
            f"{model['step_seconds']:.3f} / {kept['step_seconds']:.3f} = {ratio_kept:.2f}",
            "<= 0.80", ratio_kept <= 0.8),
    ]
    parts = ["| part (forward + backward, alone) | ms | share of step | GFLOP | GFLOP/s |",
             "|---|---|---|---|---|"]
    for p in model["parts"]:
        rate = p["flops"] / p["seconds"] / 1e9 if p["seconds"] > 0 else 0
        parts.append(f"| {p['name']} | {p['seconds'] * 1e3:.1f} | "
                     f"{p['seconds'] / model['step_seconds']:.0%} | {p['flops'] / 1e9:.3f} | {rate:.1f} |")
    summary = {"step_seconds": model["step_seconds"], "gflops": model["gflops"],
               "peak_gflops": model["peak_gflops"], "share_of_peak": share,
               "twin_step_seconds": twin["step_seconds"], "libtorch_over_twin": ratio,
               "twin_kept_step_seconds": kept["step_seconds"], "libtorch_over_twin_kept": ratio_kept,
               "parameters": model["parameters"], "twin_parameters": twin["parameters"],
               "threads": model["threads"], "dims": model["dims"]}
    return rows, parts, summary


def demo_row(runs, pattern, target):
    """The fastest of the demo's repeated `skelmo sample` runs matching `pattern`."""
    demo = min((load(p) for p in sorted(runs.glob(pattern))), key=lambda r: r["seconds"]["total"])
    s = demo["seconds"]
    stages = ", ".join(f"{k} {v:.2f}" for k, v in s.items() if k != "total")
    label = (f"`skelmo sample`, the demo's clip ({demo['asset']['joints']} joints, "
             f"{demo['asset']['vertices']} vertices, {demo['frames']} frames, DDIM "
             f"{demo['steps']}), end to end (s)")
    if target is None:
        return row(label, f"{s['total']:.2f} ({stages})"), s
    return row(label, f"{s['total']:.2f} ({stages})", f"<= {target:g}", s["total"] <= target), s


def sampler_rows(runs):
    # The target is at DDIM-50; the bundled model's default (DDIM-1) beside it.
    default_row, default = demo_row(runs, "demo/sample-*/sample.json", None)
    ddim50_row, ddim50 = demo_row(runs, "demo/ddim50-*/sample.json", 3.0)
    rows = [ddim50_row, default_row]
    summary = {"demo": ddim50, "demo_default": default}
    for name, target in (("sample-24", None), ("sample-43", 4.0)):
        r = load(runs / name / "results.json")
        total = r["rows"][0]["seconds"]["total"]
        speedup = r["optimize_seconds"] / total
        label = (f"`bench sample` (random weights), {r['joints']} joints, {r['vertices']} vertices, "
                 f"DDIM {r['rows'][0]['steps']}: sampler (s)")
        if target is not None:
            rows.append(row(label, f"{total:.2f}", f"<= {target:g}", total <= target))
        else:
            rows.append(row(label, f"{total:.2f}"))
        rows.append(row("  the optimization baseline (fit::OptimizeOptions' defaults) on the same "
                        "case / the sampler",
                        f"{r['optimize_seconds']:.2f} / {total:.2f} = {speedup:.1f}x", ">= 20x",
                        speedup >= 20))
        summary[name] = {"sampler": r["rows"][0]["seconds"], "optimize_seconds":
                         r["optimize_seconds"], "speedup": speedup, "joints": r["joints"],
                         "vertices": r["vertices"]}
    return rows, summary


def other_rows(runs):
    render = load(runs / "render" / "results.json")
    data = load(runs / "data" / "results.json")
    rows = []
    for r in render["rows"]:
        blender = (f"; Blender Workbench {r['blender_over_skelmo']:.0f}x slower per frame"
                   if "blender_over_skelmo" in r else f"; Blender: {r.get('blender_note', '-')}")
        rows.append(row(f"renderer, {render['vertices']} vertices at {r['size']} px (frames/s, 1 core)",
                        f"{r['skin_raster_fps']:.0f}{blender}"))
    rows.append(row("dataset build (zoo samples/s)", f"{data['build_samples_per_second']:.1f}"))
    rows.append(row("  the training step / the loader's batch", f"{data['loader_over_step']:.1f}x"))
    return rows, {"render": render["rows"], "data": data}


def sweep_rows(runs):
    lines = []
    for axis, pattern in (("joints", "joints-*"), ("frames", "frames-*")):
        found = sorted(runs.glob(pattern), key=lambda p: int(p.name.split("-")[1]))
        if not found:
            continue
        lines += [f"| {axis} | sampler total (s) | search | sampling |", "|---|---|---|---|"]
        for p in found:
            r = load(p / "results.json")
            s = r["rows"][0]["seconds"]
            lines.append(f"| {p.name.split('-')[1]} | {s['total']:.2f} | {s['search']:.2f} | "
                         f"{s['sampling']:.2f} |")
        lines.append("")
    return lines


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: scripts/bench_table.py RUNS OUT")
    runs, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    step, parts, step_summary = step_rows(runs)
    sampler, sampler_summary = sampler_rows(runs)
    other, other_summary = other_rows(runs)
    sweep = sweep_rows(runs)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    commit += "+dirty" if dirty else ""
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    text = [
        "# Speed: SkelMo against its limits and its peers (issue 34)",
        "",
        "Regenerated by one command on a quiet machine (it refuses to start under load):",
        "```\nscripts/bench.sh\n```",
        f"Measured {when} at {commit}, {step_summary['threads']} threads, "
        f"{load(runs / 'model-1' / 'results.json')['blas']}. Ratios are of figures from the same "
        "run; the targets are issue 34's. Analysis and history: LOG.md.",
        "",
        "| measure | value | target | met |", "|---|---|---|---|",
        *step, *sampler, *other,
        "",
        "## The training step by part (fastest run)",
        "",
        *parts,
        "",
    ]
    if sweep:
        text += ["## The sampler's cost as the character and the video grow (DDIM 10)", "", *sweep]
    out.mkdir(parents=True, exist_ok=True)
    (out / "README.md").write_text("\n".join(text) + "\n")
    summary = {"commit": commit, "measured": when, "step": step_summary,
               "sampler": sampler_summary, **other_summary}
    (out / "results.json").write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
