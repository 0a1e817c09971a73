#!/usr/bin/env bash
# Checks every GLB of an import (skelmo import 0ad --out DIR): the Khronos glTF validator's
# errors and warnings, and what Blender 3.4 imports (bones, actions), against index.json.
# Writes DIR/check.md (one row per character) and exits 1 when any file fails.
#   scripts/check_import.sh datasets/0ad      (needs scripts/setup.sh --bench for Blender)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: scripts/check_import.sh IMPORT_DIR}
[[ -f $dir/index.json ]] || { echo "$dir/index.json: no such file (run skelmo import first)" >&2; exit 2; }
reports=$(mktemp)
trap 'rm -f "$reports"' EXIT
for f in "$dir"/*.glb; do
  echo "$(basename "$f") $(node tests/tools/validate.js "$f")" >>"$reports"
done
blender -b --factory-startup --python scripts/blender_check.py -- "$dir"/*.glb 2>/dev/null |
  grep '^\[blender\] .*\.glb: ' >>"$reports" || true
python3 - "$dir" "$reports" <<'PY'
import json, re, sys
folder, reports = sys.argv[1], sys.argv[2]
index = json.load(open(f"{folder}/index.json"))
validator, blender = {}, {}
for line in open(reports):
    if line.startswith("[blender] "):
        m = re.match(r"\[blender\] .*/([^/]+\.glb): (\d+) bones, (\d+) vertices, (\d+) actions", line)
        if m:
            blender[m.group(1)] = (int(m.group(2)), int(m.group(4)))
    else:
        name, report = line.split(" ", 1)
        validator[name] = json.loads(report)
rows, failed = [], 0
for c in index["characters"]:
    f = c["file"]
    v = validator.get(f, {"numErrors": -1, "numWarnings": -1})
    bones, actions = blender.get(f, (0, 0))
    ok = v["numErrors"] == 0 and bones == c["joints"] and actions >= len(c["clips"])
    failed += not ok
    rows.append(f"| {c['name']} | {c['species']} | {c['joints']} | {len(c['clips'])} | "
                f"{v['numErrors']} | {v['numWarnings']} | {bones} | {actions} | {'ok' if ok else 'FAIL'} |")
with open(f"{folder}/check.md", "w") as out:
    out.write("| character | species | joints | clips | validator errors | warnings | "
              "Blender bones | Blender actions | |\n|---|---|---|---|---|---|---|---|---|\n")
    out.write("\n".join(rows) + "\n")
print(f"{len(rows)} characters, {failed} failing -> {folder}/check.md")
sys.exit(1 if failed else 0)
PY
