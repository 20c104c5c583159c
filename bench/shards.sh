#!/usr/bin/env bash
# What splitting a job costs (SPEC §12, issue 28), on this machine: N parts rendered one after
# another against one render of the whole job, for a still and a sequence (every part loads the
# scene, builds its BVHs and creates its pipelines again), and the merge of 16 parts of a 4K still.
# Every ratio is of two times measured in this run. Pipelines come from Mesa's shader cache (a first
# render warms it).
#
#   bench/shards.sh [OUTDIR]    (default bench-results/shards; tables in OUTDIR/shards.md)
set -euo pipefail
cd "$(dirname "$0")/.."
rtwave=${RTWAVE:-./build/rtwave}
out=${1:-bench-results/shards}
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", b / a }'; }
run() { "$rtwave" "$@" > /dev/null 2>&1 || { s=$?; [[ $s == 3 ]] || { echo "failed ($s): rtwave $*" >&2; exit 1; }; }; }

parts=4
# Jobs of about a minute on one machine: a part's fixed start (device, scene, BVHs, pipelines) is
# what sharding adds, so shorter jobs show larger ratios.
still=(render atrium --size 640x360 --spp 32 --tonemap agx)
sequence=(render atrium --size 320x180 --frames 0:15 --fps 8 --spp 4)
run render atrium --size 32x18 -o "$work/warm.png"  # the shader cache

t0=$(now); run "${still[@]}" -o "$work/still.png"; t1=$(now)
for ((k = 0; k < parts; ++k)); do run "${still[@]}" --shard "$k/$parts" -o "$work/part_$k.exr"; done
t2=$(now); run merge "$work"/part_*.exr -o "$work/merged.png"; t3=$(now)
cmp -s "$work/still.png" "$work/merged.png" || { echo "the merged still differs from the single render" >&2; exit 1; }

t4=$(now); run "${sequence[@]}" -o "$work/seq_%02d.png"; t5=$(now)
for ((k = 0; k < parts; ++k)); do run "${sequence[@]}" --shard "$k/$parts" -o "$work/shard_%02d.png"; done
t6=$(now)

# 16 parts of a 3840x2160 still (the triangle scene path-traced: cheap to render, as large to merge).
big=(render triangle --program pathtracer --size 3840x2160 --spp 16)
for ((k = 0; k < 16; ++k)); do run "${big[@]}" --shard "$k/16" -o "$work/big_$(printf %02d $k).exr"; done
part_mb=$(du -m "$work/big_00.exr" | cut -f1)
t7=$(now); run merge "$work"/big_*.exr -o "$work/big.exr"; t8=$(now)
run merge "$work"/big_*.exr -o "$work/big.png"; t9=$(now)

{
  echo "## Sharding on one machine ($(nproc) cores, $("$rtwave" info 2>/dev/null | awk -F': *' '/adapter/ {print $2; exit}'))"
  echo
  echo "| job | one render (s) | $parts parts, one after another (s) | ratio |"
  echo "|---|---|---|---|"
  echo "| still: ${still[*]:1} | $(seconds "$t0" "$t1") | $(seconds "$t1" "$t2") (+ merge $(seconds "$t2" "$t3")) | $(ratio "$(seconds "$t0" "$t1")" "$(seconds "$t1" "$t3")") |"
  echo "| sequence: ${sequence[*]:1} | $(seconds "$t4" "$t5") | $(seconds "$t5" "$t6") | $(ratio "$(seconds "$t4" "$t5")" "$(seconds "$t5" "$t6")") |"
  echo
  echo "Merging 16 parts of a 3840x2160 still (${part_mb} MB each): $(seconds "$t7" "$t8") s to .exr, $(seconds "$t8" "$t9") s to .png."
} | tee "$out/shards.md"
