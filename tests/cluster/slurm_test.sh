#!/usr/bin/env bash
# A real Slurm on this machine (SPEC §12, label "cluster"): munge with a generated key, slurmctld and
# slurmd in the foreground from a generated slurm.conf for localhost, all in a temporary folder. It
# renders a 4-task array of a small sequence and a 4-part still with its dependent merge through
# tools/slurm, compares them with single-machine renders bit for bit, re-submits the sequence to see
# it resume, and stops every daemon it started, also when it fails.
#
#   tests/cluster/slurm_test.sh RTWAVE_BINARY
#
# Exit 77 (CTest: skipped, with the reason printed) where it cannot run: not root (slurmd must start
# jobs as their users), or no cgroup filesystem.
set -uo pipefail
rtwave=$(realpath "${1:?the rtwave binary}")
root="$(cd "$(dirname "$0")/../.." && pwd)"
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; [[ -n "${work:-}" ]] && tail -n 30 "$work"/*.log 2>/dev/null; exit 1; }

[[ $(id -u) == 0 ]] || skip "slurmd runs jobs as their users, which needs root (run the cluster test as root, as CI does)"
# Debian's slurmd (22.05) initialises its cgroup plugin whatever slurm.conf asks, and stops without a
# cgroup filesystem (a chroot without /sys, say).
grep -qs " /sys/fs/cgroup" /proc/mounts ||
  skip "slurmd needs a cgroup filesystem at /sys/fs/cgroup, and none is mounted here (a chroot without /sys?)"
for tool in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$tool" >/dev/null || fail "$tool is missing: ./setup.sh installs Debian's munge, slurmctld, slurmd and slurm-client"
done

work=$(mktemp -d /tmp/rtwave-slurm.XXXXXX)
pids=()
stop() {
  # Jobs first: a batch step runs in a slurmstepd that outlives slurmd.
  if [[ -n ${SLURM_CONF:-} ]]; then
    scancel --quiet --full $(squeue -h -o %A 2>/dev/null) 2>/dev/null
    for _ in $(seq 50); do [[ -z $(squeue -h 2>/dev/null) ]] && break; sleep 0.2; done
    scontrol shutdown > /dev/null 2>&1
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  wait 2>/dev/null
  rm -rf "$work"
}
trap stop EXIT
trap 'exit 1' INT TERM

# munge: a fresh key, its socket and files in the folder.
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
mkdir -p "$work/munge" && chmod 700 "$work/munge"
munged --foreground --force --key-file="$work/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/pid" --log-file="$work/munge.log" --seed-file="$work/munge/seed" > "$work/munged.out" 2>&1 &
pids+=($!)

# Ports no other Slurm on the machine uses: from this shell's PID.
ctld_port=$((20000 + $$ % 20000)) slurmd_port=$((20001 + $$ % 20000))
node=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool" "$work/out"
cat > "$work/slurm.conf" <<CONF
ClusterName=rtwave-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
for _ in $(seq 50); do [[ -S "$work/munge/socket" ]] && break; sleep 0.1; done
[[ -S "$work/munge/socket" ]] || fail "munged did not start"
slurmctld -D -i -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 120); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null | head -1)
  [[ $state == idle* ]] && break
  sleep 0.5
done
[[ $state == idle* ]] || fail "the node did not come up (state \"$state\")"
echo "slurm is up: node $node, $cpus CPUs, controller port $ctld_port"

# Waits until job $1 (and its array's tasks) left the queue; fails unless every one COMPLETED.
wait_job() {
  for _ in $(seq 600); do
    [[ -z $(squeue -h -j "$1" 2>/dev/null) ]] && break
    sleep 0.5
  done
  [[ -z $(squeue -h -j "$1" 2>/dev/null) ]] || fail "job $1 did not finish in 5 minutes"
  local states
  states=$(scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c)
  echo "job $1: $states"
  [[ $(scontrol -o show job "$1" | grep -c 'JobState=COMPLETED') == $(scontrol -o show job "$1" | wc -l) ]] ||
    fail "job $1 did not complete: $states"
}

cd "$work/out"
export RTWAVE="$rtwave"
# Khronos' AnimatedTriangle, path-traced: it moves, and it loads in no time.
scene=("$root/tests/data/khronos/AnimatedTriangle.gltf" --size 32x20 --program pathtracer --env 0.6,0.7,0.8)
seq_options=(--frames 0:5 --fps 6)
still_options=(--spp 6 --tonemap agx --time 0.4)

# A sequence of 6 frames over 4 tasks, and a still in 4 parts with its merge.
seq_job=$("$root/tools/slurm/submit.sh" 4 "$work/out/seq_%02d.png" "${scene[@]}" "${seq_options[@]}") || fail "submitting the sequence"
mapfile -t still_jobs < <("$root/tools/slurm/submit.sh" 4 "$work/out/still.png" "${scene[@]}" "${still_options[@]}") ||
  fail "submitting the still"
wait_job "$seq_job"
wait_job "${still_jobs[0]}"
wait_job "${still_jobs[1]}"

# The same, on one machine, without Slurm.
mkdir -p "$work/single"
"$rtwave" render "${scene[@]}" "${seq_options[@]}" -o "$work/single/seq_%02d.png" > /dev/null 2>&1 || fail "the single sequence render"
"$rtwave" render "${scene[@]}" "${still_options[@]}" -o "$work/single/still.png" > /dev/null 2>&1 || fail "the single still render"
for f in 00 01 02 03 04 05; do
  cmp -s "$work/out/seq_$f.png" "$work/single/seq_$f.png" || fail "frame $f from the array differs from the single render"
done
cmp -s "$work/out/still.png" "$work/single/still.png" || fail "the merged still differs from the single render"
echo "the array's 6 frames and the merged 4-part still are bit-identical to the single-machine renders"

# Re-submitted, the sequence finds every frame finished: its tasks complete without rendering.
before=$(stat -c %Y.%s "$work"/out/seq_*.png | md5sum)
seq_again=$("$root/tools/slurm/submit.sh" 4 "$work/out/seq_%02d.png" "${scene[@]}" "${seq_options[@]}") || fail "re-submitting"
wait_job "$seq_again"
[[ $(stat -c %Y.%s "$work"/out/seq_*.png | md5sum) == "$before" ]] || fail "the re-run wrote frames again"
grep -q "nothing to do" rtwave-"$seq_again"_*.log || fail "the re-run's tasks did not say they had nothing to do"
echo "the re-submitted sequence resumed: nothing rendered again"

echo "PASSED"
