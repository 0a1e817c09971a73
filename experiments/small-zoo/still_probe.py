"""Does the model add motion that its video does not show? (session 7)

For zoo characters doing `idle` (they barely move), samples the model twice: with the real
driving video, and with a still video (its first frame held for every frame). Prints, in
normalized units, averaged over joints and frames: how far the truth and the prediction move from
their own first frame, and the prediction's error against the truth (for the still video: against
the truth's first frame held, the motion a still video shows).

  /usr/bin/python3 experiments/small-zoo/still_probe.py [CHECKPOINT] [SEEDS]
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

checkpoint = sys.argv[1] if len(sys.argv) > 1 else "experiments/small-zoo/model.pt"
seeds = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "11,12,13").split(",")]
families = ["humanoid", "quadruped", "insect", "spider", "fish"]  # seen, seen, val, test, test


def skelmo(*args):
    subprocess.run(["build/skelmo", *args], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def frames_by_name(path, names):
    """[F][J][3] joint positions of a joints.json, in the order of `names`."""
    data = json.load(open(path))
    index = [data["joint_names"].index(n) for n in names]
    return [[frame[i] for i in index] for frame in data["frames"]]


def distance(a, b):
    return sum(math.dist(p, q) for fa, fb in zip(a, b) for p, q in zip(fa, fb)) / (
        len(a) * len(a[0]))


def held(motion):
    return [motion[0]] * len(motion)


work = tempfile.mkdtemp()
print("| family | characters | truth moves | prediction moves, real video | error, real video "
      "| prediction moves, still video | error, still video |")
print("|---|---:|---:|---:|---:|---:|---:|")
for family in families:
    sums = [0.0] * 5
    for seed in seeds:
        case = os.path.join(work, f"{family}-{seed}")
        skelmo("zoo", "sample", "--family", family, "--motion", "idle", "--seed", str(seed),
               "--frames", "40", "--size", "128", "--out", case)
        first = sorted(os.listdir(os.path.join(case, "frames")))[0]
        os.makedirs(os.path.join(case, "still"))
        for k in range(40):
            shutil.copy(os.path.join(case, "frames", first),
                        os.path.join(case, "still", f"{k:04d}.png"))
        truth_file = json.load(open(os.path.join(case, "joints.json")))
        names = truth_file["joint_names"]
        truth = truth_file["frames"]
        for video in ("frames", "still"):
            skelmo("sample", "--checkpoint", checkpoint, "--asset",
                   os.path.join(case, "character.glb"), "--video", os.path.join(case, video),
                   "--steps", "10", "--out", os.path.join(case, "out-" + video))
        real = frames_by_name(os.path.join(case, "out-frames", "joints.json"), names)
        still = frames_by_name(os.path.join(case, "out-still", "joints.json"), names)
        sums[0] += distance(truth, held(truth))
        sums[1] += distance(real, held(real))
        sums[2] += distance(real, truth)
        sums[3] += distance(still, held(still))
        sums[4] += distance(still, held(truth))
    cells = " | ".join(f"{s / len(seeds):.4f}" for s in sums)
    print(f"| {family} | {len(seeds)} | {cells} |")
shutil.rmtree(work)
