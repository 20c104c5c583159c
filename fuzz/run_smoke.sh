#!/bin/sh
# Fuzzes TARGET for SECONDS from the seed files given, in a fresh corpus directory: the smoke run
# CTest does (label "fuzz"). A crash leaves its input in ARTIFACTS (add it to tests/scene/regressions/).
#   run_smoke.sh TARGET SECONDS ARTIFACTS SEED...
set -eu
target=$1 seconds=$2 artifacts=$3
shift 3
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
for seed in "$@"; do cp "$seed" "$corpus/"; done
mkdir -p "$artifacts"
exec "$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$corpus"
