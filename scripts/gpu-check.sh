#!/usr/bin/env bash
# GPU check for a machine with a real GPU: builds in release, runs the GPU tests with a GPU
# required, runs the GPU benches, and writes a short report.
#
#   scripts/gpu-check.sh [OUTDIR]        (default OUTDIR: $OUT if set, else ./gpu-report)
#
# Needs a Vulkan loader and driver. Where `ldconfig -p | grep libvulkan` prints nothing, unpack
# loader packages first (see the device notes: Debian's libvulkan1 as a .deb under .gl/ is
# unpacked here automatically), and point VK_DRIVER_FILES at the vendor ICD if none is found.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-${OUT:-gpu-report}}
mkdir -p "$out"
log="$out/gpu-check.log"
: >"$log"
say() { echo "$@" | tee -a "$log"; }

if ! ldconfig -p | grep -q libvulkan && ls .gl/*.deb >/dev/null 2>&1; then
  for f in .gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
fi
if [ -z "${VK_DRIVER_FILES:-}" ] && [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
fi
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan} FMF_REQUIRE_GPU=1 NODEVICE_SELECT=1

say "# fmfray GPU check — $(date -u +%FT%TZ)"
say "host: $(uname -srm), $(nproc) CPUs"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | sed 's/^/gpu: /' | tee -a "$log"

say "## build"
cargo build --release --all-targets 2>&1 | tail -n 3 | tee -a "$log"

say "## GPU tests (FMF_REQUIRE_GPU=1)"
cargo test --release --test gpu_parity --test cli --test shaders_valid --test raytrace --test tpmc --test shadow_agreement -- --nocapture 2>&1 | grep -E 'test result|panicked|worst|chunk|GPU|gpu|FAILED|differ' | tee -a "$log"
status=${PIPESTATUS[0]}

say "## adapter"
target/release/fmfray sweep meshes/box_wing.obj --backend gpu --alpha 0 2>&1 >/dev/null | grep 'backend gpu' | tee -a "$log"

say "## CLI timing: 1.31M-triangle icosphere, 1000 attitudes"
target/release/fmfray mesh icosphere --level 8 --out /tmp/fmf_ico8.obj
target/release/fmfray sweep /tmp/fmf_ico8.obj --backend gpu --alpha -49.9:50:0.1 -q --timing --out /tmp/fmf_db.csv 2>&1 | grep timing | tee -a "$log"

say "## ray engine: shadows (bench-shadow, newton) and TPMC (1M triangles: bench tpmc_device below)"
target/release/fmfray bench-shadow --model newton --backend gpu 2>/dev/null | tee "$out/bench_shadow.md" | grep -E 'raycast|map' | tee -a "$log" >/dev/null
target/release/fmfray tpmc meshes/box_wing.obj --backend gpu --alpha -10:10:5 --beta 0:90:15 --particles 4000000 -q 2>&1 >/dev/null | grep 'tpmc (' | tee -a "$log"

say "## benches"
cargo bench --bench gpu_sweep 2>&1 | grep -E 'gpu_sweep:|^gpu|time:|thrpt:' | tee "$out/gpu_sweep.txt" | tee -a "$log" >/dev/null
cargo bench --bench tpmc -- tpmc_device 2>&1 | grep -E 'tpmc_device|time:|thrpt:' | tee "$out/tpmc_device.txt" | tee -a "$log" >/dev/null
say "(full bench output in $out/gpu_sweep.txt, $out/tpmc_device.txt, $out/bench_shadow.md)"
say "tests exit status: $status"
exit "$status"
