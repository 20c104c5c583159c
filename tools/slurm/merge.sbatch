#!/usr/bin/env bash
# Adds the parts of a still into the image one render of all their samples makes, bit for bit:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID tools/slurm/merge.sbatch -o still.png parts/part_*.exr
#
# (submit.sh does both submissions.) It runs on the CPU only: no GPU to ask for.
#SBATCH --job-name=rtwave-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=rtwave-merge-%j.log
set -euo pipefail
RTWAVE="${RTWAVE:-rtwave}"
exec "$RTWAVE" merge "$@"
