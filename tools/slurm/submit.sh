#!/usr/bin/env bash
# Submits an rtwave job to Slurm: a job array of N tasks, and for a still (no --frames) the merge of
# its parts as a job that runs once every task has succeeded (--dependency=afterok).
#
#   tools/slurm/submit.sh N OUTPUT SCENE [rtwave render options...]
#
#   tools/slurm/submit.sh 16 poster.png atrium --size 7680x4320 --spp 1024 --tonemap agx
#       16 parts (parts/poster_00.exr ...), then poster.png
#   tools/slurm/submit.sh 8 frames/f_%04d.png atrium --frames 0:239 --fps 24 --spp 64
#       every 8th frame per task
#
# Extra sbatch options go in $SBATCH_OPTIONS (e.g. "--gres=gpu:1 --partition=gpu"). Prints the job
# ids: the array's, and the merge's. Re-running it re-renders only what is not finished.
set -euo pipefail
if (( $# < 3 )); then
  sed -n '2,14p' "$0" >&2
  exit 2
fi
here="$(cd "$(dirname "$0")" && pwd)"
parts=$1 output=$2
shift 2
read -r -a extra <<< "${SBATCH_OPTIONS:-}"
sequence=0
for arg in "$@"; do [[ $arg == --frames ]] && sequence=1; done
if (( sequence )); then
  sbatch --parsable "${extra[@]}" --array="0-$((parts - 1))" "$here/render_array.sbatch" "$@" -o "$output"
  exit 0
fi
stem="${output%.*}"
partdir="$(dirname "$output")/parts"
mkdir -p "$partdir"
pattern="$partdir/$(basename "$stem")_%02d.exr"
array=$(sbatch --parsable "${extra[@]}" --array="0-$((parts - 1))" "$here/render_array.sbatch" "$@" -o "$pattern")
array=${array%%;*}
list=()
for ((k = 0; k < parts; ++k)); do list+=("$(printf "$pattern" "$k")"); done
merge=$(sbatch --parsable --dependency="afterok:$array" "$here/merge.sbatch" -o "$output" "${list[@]}")
echo "$array"
echo "${merge%%;*}"
