#!/usr/bin/env bash
# Runs `labelmesh mesh` with default options on every segmentation in a folder (default:
# tests/data) and prints one line per file from its report.json: raw/final triangles, tets,
# per-stage seconds, Hausdorff distance, worst per-label volume change, min dihedral, peak memory.
#   bench/run_data.sh [DATA_DIR] [OUT_DIR] [extra labelmesh options...]
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
data=${1:-$here/tests/data}
out=${2:-$here/out/bench}
shift 2 2>/dev/null || shift $#
bin=$here/build/pipelines/labelmesh
mkdir -p "$out"
for f in "$data"/*.nii.gz; do
  name=$(basename "$f" .nii.gz)
  if "$bin" mesh "$f" -o "$out/$name" -q "$@" 2>"$out/$name.err"; then
    python3 - "$out/$name/report.json" "$name" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); s = r["surface"]; t = r.get("tets", {}); sim = r.get("simplification", {})
big = {l["label"] for l in r["input"]["labels"] if l["label"] != 0 and l["voxels"] >= 1000}
worst = max([abs(l["volume_mm3"] / l["voxel_mm3"] - 1) * 100 for l in t.get("per_label", []) if l["label"] in big] or [0])
ts = r["timing_seconds"]
print(f'{sys.argv[2]:45s} raw {s["raw"]["triangles"]:>8} final {s["triangles"]:>7} tets {t.get("count", 0):>8} '
      f'selfint {s["self_intersecting_pairs"]} open {s["open_edges"]["total"]} labels {len(t.get("per_label", []))}/{len(r["input"]["labels"]) - (1 if r["input"]["labels"][0]["label"] == 0 else 0)} '
      f'worst_tetvol_vs_voxel(>=1000vox) {worst:.2f}% hausdorff {sim.get("hausdorff_mm", 0):.2f}mm '
      f'min_dihedral {t.get("min_dihedral_deg", 0):.2f} peak {r["peak_memory_mb"]:.0f}MB '
      + " ".join(f"{k}={v:.2f}" for k, v in ts.items()))
PY
  else
    echo "$name FAILED (exit $?): $(tail -1 "$out/$name.err")"
  fi
done
