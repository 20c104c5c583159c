#!/usr/bin/env bash
# One task of a Slurm job array renders its part of a job with rtwave (SPEC §12): every N-th frame of
# a sequence, or a still's sample range into an .exr of exact sums (merge.sbatch adds them). The
# task's part comes from $SLURM_ARRAY_TASK_ID and $SLURM_ARRAY_TASK_COUNT, which rtwave reads itself.
#
#   sbatch --array=0-15 tools/slurm/render_array.sbatch SCENE [rtwave render options...]
#
# A sequence: `--frames 0:239 --fps 24 -o frames/f_%04d.png`; a still: `--spp 4096 -o parts/part_%02d.exr`
# (the number is the part's index). submit.sh submits a still's array with its merge.
#
# On GPU nodes, ask for one GPU a task (rtwave picks it over the CPU adapter):
#   sbatch --gres=gpu:1 --array=0-15 ...   (or uncomment the line below)
# Without a GPU rtwave renders on lavapipe, Mesa's CPU Vulkan driver, with the task's cores.
#SBATCH --job-name=rtwave-render
#SBATCH --cpus-per-task=1
##SBATCH --gres=gpu:1
#SBATCH --output=rtwave-%A_%a.log
#SBATCH --requeue
set -uo pipefail
RTWAVE="${RTWAVE:-rtwave}"
# Mesa keeps compiled shaders per machine: share one cache among a node's tasks.
export MESA_SHADER_CACHE_DIR="${MESA_SHADER_CACHE_DIR:-${TMPDIR:-/tmp}/rtwave-mesa-cache-$(id -u)}"

"$RTWAVE" render "$@"
status=$?
# 3: every output of this part was already finished by an earlier run (a re-submitted array): done.
if [[ $status == 3 ]]; then exit 0; fi
exit "$status"
