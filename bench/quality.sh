#!/usr/bin/env bash
# The FE quality table: runs the default pipeline on the demo phantom and on every segmentation
# in a folder (default: tests/data), then prints per input the tet count, min/max dihedral angle
# and the counts of tets under 5 / 10 degrees and over 165 / 170 degrees, computed independently
# from tets.vtu (meshio + numpy: tests/io/check_tets.py dihedral, not report.json), the worst
# per-label tet volume against the voxel volume (labels of >= 1000 voxels, from the report), the
# input components the mesh lost (report.json agreement), the contacts found and left with
# --resolve-contacts, and the time per stage (report.json timing_seconds).
#   bench/quality.sh [DATA_DIR] [OUT_DIR] [extra labelmesh options...]
#   DEMO_SIZE=96 (default) sets the phantom size; SKIP_DEMO=1 skips it.
set -uo pipefail
shopt -s nullglob  # an empty folder: no rows, not a row for "*.nii.gz"
here=$(cd "$(dirname "$0")/.." && pwd)
data=${1:-$here/tests/data}
out=${2:-$here/out/quality}
shift 2 2>/dev/null || shift $#
bin=${LABELMESH:-$here/build/pipelines/labelmesh}  # LABELMESH=/path/to/labelmesh compares another build
py=/usr/bin/python3
mkdir -p "$out"
row() {  # name outdir
  "$py" - "$2" "$1" "$here/tests/io/check_tets.py" <<'PY'
import json, subprocess, sys
d, name, checker = sys.argv[1], sys.argv[2], sys.argv[3]
r = json.load(open(d + "/report.json"))
q = json.loads(subprocess.run([sys.executable, checker, "dihedral", d + "/tets.vtu"], capture_output=True,
                              text=True).stdout.strip().splitlines()[-1])
big = {l["label"] for l in r["input"]["labels"] if l["label"] != 0 and l["voxels"] >= 1000}
vox = {l["label"]: l["volume_mm3"] for l in r["input"]["labels"]}
worst = max([abs(l["volume_mm3"] / vox[l["label"]] - 1) * 100 for l in r["tets"]["per_label"] if l["label"] in big] or [0])
ts = r["timing_seconds"]
stages = " ".join(f"{k}={ts[k]:.2f}" for k in ("simplify", "tets", "slivers", "split_encroached", "quality", "total") if k in ts)
lost = r.get("agreement", {}).get("summary", {}).get("lost_components", "-")
c = r.get("contacts")
contacts = f'{c["contacts_before"]} -> {c["contacts_after"]} ({c["voxels_changed"]} voxels)' if c else "-"
print(f'| {name} | {q["tets"]} | {q["min_dihedral_deg"]:.2f} | {q["max_dihedral_deg"]:.2f} | {q["under_5"]} | '
      f'{q["under_10"]} | {q["over_165"]} | {q["over_170"]} | {worst:.3f}% | {lost} | {contacts} | {stages} |')
PY
}
echo "| input | tets | min dihedral | max dihedral | under 5 | under 10 | over 165 | over 170 | worst tet vol vs voxel | lost components | contacts (--resolve-contacts) | seconds |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
if [ "${SKIP_DEMO:-0}" != 1 ]; then
  size=${DEMO_SIZE:-96}
  if "$bin" demo --size "$size" -o "$out/demo$size" -q "$@" 2>"$out/demo$size.err"; then
    row "demo $size" "$out/demo$size"
  else
    echo "| demo $size | FAILED (exit $?): $(tail -1 "$out/demo$size.err") |"
  fi
fi
for f in "$data"/*.nii.gz; do
  name=$(basename "$f" .nii.gz)
  if "$bin" mesh "$f" -o "$out/$name" -q "$@" 2>"$out/$name.err"; then
    row "$name" "$out/$name"
  else
    echo "| $name | FAILED (exit $?): $(tail -1 "$out/$name.err") |"
  fi
done
