#!/usr/bin/env bash
# labelmesh against the anchors available here, on the same generated volumes (bench/make_phantom.py:
# an N^3 uint8 ball cut into 8 labels by oblique planes, uncompressed .mha), in one run. Per size
# and tool the median of RUNS runs (default 3) is printed, and the ratios labelmesh / VTK:
#   VTK FE     vtkDiscreteFlyingEdges3D, all 8 labels in one pass (python3-vtk9, in-process timing)
#   VTK sinc   vtkWindowedSincPolyDataFilter on that output, 3D Slicer's closed-surface settings
#              (see bench/vtk_anchor.py for the exact settings and how they differ from Slicer's)
#   lm read    labelmesh reading the .mha (report.json timing_seconds.read)
#   lm extract `labelmesh mesh --no-tets --no-simplify --smooth none`: timing_seconds.extract
#   lm smooth  `labelmesh mesh --no-tets --no-simplify` (windowed sinc, the default): .smooth, and
#              .validate (the global self-intersection check of the smoothed surface)
#   lm tets    `labelmesh mesh` with the defaults (tets and every stage): timing_seconds.total, the
#              tet count and the report's smallest / largest dihedral angle
#   Mesh_3     CGAL::make_mesh_3 on the labelled image (build/bench/labelmesh_mesh3_anchor: facet and
#              cell size MESH3_SIZE voxels (2), facet distance 0.5 voxel, angle 30, radius-edge 3,
#              default perturbation and exudation, TBB on THREADS threads); not on "atlas" unless
#              MESH3_ATLAS=1 (minutes)
#   lm simplify  that run's simplification stage (all its guards), against
#   meshopt    meshopt_simplify (no guards) on the smoothed surface of the `lm smooth` run, to the
#              same 10% (build/bench/labelmesh_meshopt_anchor; built when libmeshoptimizer-dev is
#              installed, else skipped)
#   bench/compare.sh [SIZES...]        e.g. bench/compare.sh 128 256 512 atlas   (default: 128 256)
# "atlas" is the atlas-sized phantom (bench/make_atlas_phantom.py: 140 parcels, 318 x 388 x 310).
# Environment: RUNS (3), THREADS (2), LABELMESH (build/pipelines/labelmesh), WORK (/tmp/labelmesh_compare).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${LABELMESH:-$here/build/pipelines/labelmesh}
runs=${RUNS:-3}
threads=${THREADS:-2}
work=${WORK:-/tmp/labelmesh_compare}
py=/usr/bin/python3  # the system python has python3-vtk9 and numpy
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(128 256)
mkdir -p "$work"
# The stages after the measured ones (agreement, and the flips, relaxation and vertex separation
# of the unsimplified surface: minutes at 512^3) are off; they do not change what is timed.
after="--no-agreement --no-flip-edges --no-relax-vertices --min-vertex-gap-voxels 0"

median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
field() { $py -c "import json,sys; r=json.load(open(sys.argv[1])); v=r
for k in sys.argv[2].split('.'): v=v[k]
print(v)" "$1" "$2"; }

printf '%-6s %-11s %10s %12s\n' size tool median_s triangles
for n in "${sizes[@]}"; do
  vol=$work/phantom_$n.mha
  labels=8
  if [ "$n" = atlas ]; then
    labels=140
    [ -f "$vol" ] || $py "$here/bench/make_atlas_phantom.py" "$vol" "$labels"
  else
    [ -f "$vol" ] || $py "$here/bench/make_phantom.py" "$n" "$vol"
  fi
  : > "$work/vtk_$n.txt"
  for ((i = 0; i < runs; ++i)); do $py "$here/bench/vtk_anchor.py" "$vol" "$labels" "$threads" >> "$work/vtk_$n.txt"; done
  vtk_fe=$($py -c "import json,sys; [print(json.loads(l)['fe_s']) for l in open(sys.argv[1])]" "$work/vtk_$n.txt" | median)
  vtk_sinc=$($py -c "import json,sys; [print(json.loads(l)['sinc_s']) for l in open(sys.argv[1])]" "$work/vtk_$n.txt" | median)
  vtk_read=$($py -c "import json,sys; [print(json.loads(l)['read_s']) for l in open(sys.argv[1])]" "$work/vtk_$n.txt" | median)
  vtk_tri=$($py -c "import json,sys; print(json.loads(open(sys.argv[1]).readline())['fe_triangles'])" "$work/vtk_$n.txt")
  ext=(); rd=(); sm=(); va=()
  for ((i = 0; i < runs; ++i)); do
    "$bin" mesh "$vol" -q --threads "$threads" --no-tets --no-simplify --smooth none $after -o "$work/lm_raw_$n" > /dev/null
    ext+=("$(field "$work/lm_raw_$n/report.json" timing_seconds.extract)")
    rd+=("$(field "$work/lm_raw_$n/report.json" timing_seconds.read)")
    "$bin" mesh "$vol" -q --threads "$threads" --no-tets --no-simplify $after -o "$work/lm_smooth_$n" > /dev/null
    sm+=("$(field "$work/lm_smooth_$n/report.json" timing_seconds.smooth)")
    va+=("$(field "$work/lm_smooth_$n/report.json" timing_seconds.validate)")
  done
  lm_tri=$(field "$work/lm_raw_$n/report.json" surface.raw.triangles)
  lm_ext=$(printf '%s\n' "${ext[@]}" | median); lm_read=$(printf '%s\n' "${rd[@]}" | median)
  lm_sm=$(printf '%s\n' "${sm[@]}" | median); lm_va=$(printf '%s\n' "${va[@]}" | median)
  printf '%-6s %-11s %10.3f %12s\n' "$n" "VTK read" "$vtk_read" "" "$n" "VTK FE" "$vtk_fe" "$vtk_tri" \
    "$n" "VTK sinc" "$vtk_sinc" "" "$n" "lm read" "$lm_read" "" "$n" "lm extract" "$lm_ext" "$lm_tri" \
    "$n" "lm smooth" "$lm_sm" "" "$n" "lm validate" "$lm_va" ""
  awk -v a="$lm_ext" -v b="$vtk_fe" -v c="$lm_sm" -v d="$vtk_sinc" -v e="$lm_read" -v f="$vtk_read" \
      -v t="$lm_tri" -v u="$vtk_tri" -v n="$n" 'BEGIN {
    printf "%-6s ratios labelmesh/VTK: extract %.2f  smooth %.2f  read %.2f  triangles %.2f\n", n, a / b, c / d, e / f, t / u }'
  # Tets: the whole default run against CGAL Mesh_3; its simplification against meshoptimizer.
  tt=(); ts=(); m3=(); mo=()
  for ((i = 0; i < runs; ++i)); do
    "$bin" mesh "$vol" -q --threads "$threads" -o "$work/lm_tets_$n" > /dev/null
    tt+=("$(field "$work/lm_tets_$n/report.json" timing_seconds.total)")
    ts+=("$(field "$work/lm_tets_$n/report.json" timing_seconds.simplify)")
    if [ "$n" != atlas ] || [ "${MESH3_ATLAS:-0}" = 1 ]; then
      "$here/build/bench/labelmesh_mesh3_anchor" "$vol" "${MESH3_SIZE:-2}" "$threads" > "$work/mesh3_$n.json"
      m3+=("$($py -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$work/mesh3_$n.json")")
    fi
    if [ -x "$here/build/bench/labelmesh_meshopt_anchor" ]; then
      "$here/build/bench/labelmesh_meshopt_anchor" "$work/lm_smooth_$n/surface.vtp" 0.1 > "$work/meshopt_$n.json"
      mo+=("$($py -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$work/meshopt_$n.json")")
    fi
  done
  lm_tt=$(printf '%s\n' "${tt[@]}" | median); lm_ts=$(printf '%s\n' "${ts[@]}" | median)
  lm_q=$($py -c "import json,sys; r=json.load(open(sys.argv[1])); q=r['quality']['per_label']
print(r['tets']['count'], '%.2f/%.2f' % (min(p['min_dihedral_deg'] for p in q), max(p['max_dihedral_deg'] for p in q)))" "$work/lm_tets_$n/report.json")
  printf '%-6s %-11s %10.3f %12s  dihedral %s\n' "$n" "lm tets" "$lm_tt" ${lm_q}
  if [ ${#m3[@]} -gt 0 ]; then
    m3_s=$(printf '%s\n' "${m3[@]}" | median)
    m3_q=$($py -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['tets'], '%.2f/%.2f' % (r['min_dihedral_deg'], r['max_dihedral_deg']))" "$work/mesh3_$n.json")
    printf '%-6s %-11s %10.3f %12s  dihedral %s\n' "$n" "Mesh_3" "$m3_s" ${m3_q}
    awk -v a="$lm_tt" -v b="$m3_s" -v n="$n" 'BEGIN { printf "%-6s ratio labelmesh whole run / CGAL Mesh_3: %.2f\n", n, a / b }'
  fi
  printf '%-6s %-11s %10.3f\n' "$n" "lm simplify" "$lm_ts"
  if [ ${#mo[@]} -gt 0 ]; then
    mo_s=$(printf '%s\n' "${mo[@]}" | median)
    mo_t=$($py -c "import json,sys; r=json.load(open(sys.argv[1])); print('%d -> %d' % (r['triangles_in'], r['triangles_out']))" "$work/meshopt_$n.json")
    printf '%-6s %-11s %10.3f %12s\n' "$n" "meshopt" "$mo_s" "$mo_t"
    awk -v a="$lm_ts" -v b="$mo_s" -v n="$n" 'BEGIN { printf "%-6s ratio labelmesh simplify / meshoptimizer: %.2f\n", n, a / b }'
  fi
done
echo "threads $threads, $runs runs each, medians; $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
