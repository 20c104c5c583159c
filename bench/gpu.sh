#!/usr/bin/env bash
# One command for the day a GPU machine is lent (the `device` tool), also working on the CPU adapter:
# runs the GPU correctness tests and the benchmark suite, leaving every table in one folder.
#
#   bench/gpu.sh --bundle           here, after ./setup.sh: copy the shared libraries the binaries
#                                   need into build/gpu-runtime (the GPU machine has no Debian packages)
#   bench/gpu.sh [--cpu] [OUTDIR]   there (or here): tests + suite; OUTDIR defaults to $OUT, else gpu-results
#
# On the GPU machine, carry `build`, `node_modules/bun-webgpu-linux-x64` and `.gl` (the Vulkan loader
# .debs, see the device tool's README). Budget: under 8 minutes on an H100/H200.
set -uo pipefail
cd "$(dirname "$0")/.."

if [[ "${1:-}" == "--bundle" ]]; then
  mkdir -p build/gpu-runtime
  for bin in build/rtwave build/bench/rtwave-bench build/tests/rtwave_gpu_tests build/tests/rtwave_trace_tests; do
    ldd "$bin" | awk '/=> \// {print $3}' | grep -v -E '/(libc|libm|libdl|libpthread|librt|libgcc_s|libstdc\+\+|ld-linux)[.-]' |
      grep -v libwebgpu_wrapper | xargs -r -I{} cp -L -n {} build/gpu-runtime/
  done
  ls build/gpu-runtime
  exit 0
fi

adapter=gpu
slow=1  # the timeouts below are sized for an H100; the CPU adapter takes several times as long
if [[ "${1:-}" == "--cpu" ]]; then adapter=cpu; slow=4; shift; fi
out="${1:-${OUT:-gpu-results}}"
mkdir -p "$out"
log() { echo "== $*" | tee -a "$out/gpu.log"; }

# The Vulkan loader, where the machine has none (unpacked from the carried .debs).
if ! ldconfig -p 2>/dev/null | grep -q libvulkan.so.1 && ls .gl/*.deb > /dev/null 2>&1; then
  for f in .gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
fi
if [[ -z "${VK_DRIVER_FILES:-}" && -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json && ! -d /usr/share/vulkan/icd.d ]]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
fi
export LD_LIBRARY_PATH="$PWD/node_modules/bun-webgpu-linux-x64:$PWD/build/gpu-runtime:${LD_LIBRARY_PATH:-}"
export RTWAVE_ADAPTER="$adapter" XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"

[[ -x build/rtwave ]] || { echo "gpu.sh: build/rtwave is missing: run ./setup.sh (and bench/gpu.sh --bundle) first" >&2; exit 1; }
log "adapter ($adapter)"
build/rtwave info --adapter "$adapter" > "$out/info.txt" 2>&1 || { cat "$out/info.txt"; exit 1; }
head -8 "$out/info.txt" | tee -a "$out/gpu.log"

# Correctness on this adapter. Debian's test models are absent on the GPU machine: their cases are skipped.
filter="*"
[[ -d /usr/share/assimp/models ]] || filter="-*2CylinderEngine*:*BoxTextured*"
status=0
for t in rtwave_gpu_tests rtwave_trace_tests; do
  log "$t"
  timeout $((240 * slow)) "build/tests/$t" --gtest_filter="$filter" > "$out/$t.txt" 2>&1 || status=1
  tail -3 "$out/$t.txt" | tee -a "$out/gpu.log"
done

log "benchmark suite"
timeout $((300 * slow)) build/bench/rtwave-bench --adapter "$adapter" --out "$out" > "$out/suite.txt" 2>&1 || status=1
tail -5 "$out/suite.txt" | tee -a "$out/gpu.log"
log "per-pass tables"
for scene in cubes:8 cubes:16 atrium; do
  timeout $((60 * slow)) build/rtwave bench "$scene" --adapter "$adapter" --frames 20 --json "$out/bench-${scene/:/_}.json" \
    > "$out/bench-${scene/:/_}.txt" 2>&1 || status=1
done
log "done: tables in $out (status $status)"
exit $status
