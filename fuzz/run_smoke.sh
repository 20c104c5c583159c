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
# -timeout: the largest scene rtwave accepts (2^20 instances, a few bytes of glTF node graph) takes
# ~25 s to load and build in this sanitized build (~2 s in Release); slower than that is a finding.
exec "$target" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$corpus"
