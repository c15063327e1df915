#!/usr/bin/env bash
# Installs the Debian 12 packages labelmesh needs to build, test and check its outputs.
# Only missing packages are installed; run as root or with sudo available.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libinsighttoolkit5-dev   # ITK 5.2: NIfTI/NRRD/MetaImage/DICOM readers (io)
  libcgal-dev libgmp-dev libmpfr-dev  # CGAL 5.5: exact predicates, box intersection (meshing)
  libtet1.5-dev            # TetGen 1.5 (tetra), AGPL
  libeigen3-dev libtbb-dev zlib1g-dev
  libpng-dev               # PNG pictures in report.html (io/encode_png)
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev  # CLI, JSON report, TOML config
  libgtest-dev libbenchmark-dev  # tests and benchmarks
  python3 python3-vtk9 python3-meshio gmsh  # independent readers used by the tests
  chromium                 # headless browser test of report.html
  xvfb                     # xvfb-run: offscreen VTK renders of a surface for a look at it
  snakemake                # cohort workflow (pipelines/workflow) behind `labelmesh batch`
  calculix-ccx  # the FE solver the tests run on tets.inp (tests/pipelines/ccx_static.py)
  clang-14 libclang-rt-14-dev  # libFuzzer harnesses (scripts/run-fuzzers.sh)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
echo "install-deps: done"
