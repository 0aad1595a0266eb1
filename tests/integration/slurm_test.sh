#!/bin/bash
# examples/slurm/sweep.sbatch, submitted as a job array to a real one-node Slurm cluster, and the
# dependent collect job its header describes, give the same tables as `granrheo sweep --jobs 2`:
# sweep.csv equal but for the timing columns, summary.csv byte for byte.
#
# The cluster is private to the test: its own munge key and socket, slurm.conf, state, spool and
# logs (in a directory under /tmp, linked from the scratch dir; the logs are copied there at the
# end), on free ports, daemons in the foreground and killed at the end; the host's /etc/munge
# and /etc/slurm are not touched. It needs Debian's slurm-wlm and munge
# (slurmctld, slurmd, munged, sbatch, squeue, sinfo) and root: slurmd starts jobs as the
# submitting user, which only root can. A daemon that cannot start, or a node that never becomes
# idle, skips the test (77) with the reason.
# Usage: slurm_test.sh GRANRHEO SOURCE_DIR SCRATCH_DIR
set -euo pipefail

granrheo=$(realpath "$1")
src=$(realpath "$2")
scratch=$3
source "$src/tests/integration/common.sh"

skip() {
  echo "skipped: $*"
  exit 77
}

for cmd in slurmctld slurmd munged munge sbatch squeue sinfo scontrol scancel python3; do
  PATH=$PATH:/usr/sbin command -v "$cmd" >/dev/null || skip "$cmd is not installed"
done
export PATH=$PATH:/usr/sbin
[[ $(id -u) -eq 0 ]] || skip "slurmd needs root to start jobs, and this runs as $(id -un)"

rm -rf "$scratch"
mkdir -p "$scratch"
scratch=$(realpath "$scratch")
munged_pid="" slurmctld_pid="" slurmd_pid="" cluster=""
cleanup() {
  # Jobs first, while the controller can still cancel them: a job step left running would
  # outlive slurmd.
  if [[ -n $slurmctld_pid ]] && kill -0 "$slurmctld_pid" 2>/dev/null; then
    scancel --quiet --user=root 2>/dev/null || true
    for _ in $(seq 100); do
      [[ -z $(squeue -h 2>/dev/null) ]] && break
      sleep 0.1
    done
  fi
  local pid
  for pid in $slurmd_pid $slurmctld_pid $munged_pid; do
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  # The logs stay in the scratch dir, for a look after a failure.
  if [[ -n $cluster ]]; then
    rm -f "$scratch/cluster"
    cp -r "$cluster/log" "$scratch/cluster-log" 2>/dev/null || true
    rm -rf "$cluster"
  fi
}
trap cleanup EXIT

# The cluster's files in a short directory under /tmp, linked from the scratch dir: munged and
# slurmd make Unix sockets there (slurmd one per job step, in its spool dir), and a socket's
# path holds at most 107 bytes, which a build dir's path can use up.
cluster=$(mktemp -d /tmp/granrheo-slurm.XXXXXX)
chmod 755 "$cluster"
ln -s "$cluster" "$scratch/cluster"
mkdir -p "$cluster"/{munge,state,spool,log} "$scratch/logs"

# last_line FILE...: the last non-empty line of the first file that has one (why a daemon
# stopped, usually).
last_line() {
  local f line
  for f in "$@"; do
    line=$(grep -v '^[[:space:]]*$' "$f" 2>/dev/null | tail -n 1 || true)
    [[ -n $line ]] && { echo "$line"; return; }
  done
  echo "(no log)"
}

# munge: a key of the test's own (1 KiB from /dev/urandom, as mungekey makes it), a private
# socket. --force: munged refuses to run as root otherwise.
dd if=/dev/urandom of="$cluster/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$cluster/munge/munge.key"
chmod 755 "$cluster/munge"
sock=$cluster/munge/munge.socket
munged -F --force --socket="$sock" --key-file="$cluster/munge/munge.key" \
  --pid-file="$cluster/munge/munged.pid" --seed-file="$cluster/munge/munged.seed" \
  --log-file="$cluster/log/munged.log" >"$cluster/log/munged.out" 2>&1 &
munged_pid=$!
for _ in $(seq 300); do
  munge -S "$sock" -n 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1 && break
  kill -0 "$munged_pid" 2>/dev/null ||
    skip "munged exited: $(last_line "$cluster/log/munged.out" "$cluster/log/munged.log")"
  sleep 0.1
done
munge -S "$sock" -n 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1 ||
  skip "munged did not answer on $sock within 30 s: $(last_line "$cluster/log/munged.log")"

# Two free TCP ports, so that the test neither needs the standard ones nor meets another
# Slurm on this host.
read -r ctld_port d_port < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss:
    s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in ss])')

node=$(hostname -s)
cpus=$(nproc)
# The loopback address: the host's name need not resolve. linuxproc and task/none: no cgroups
# and no systemd in a container. RealMemory small, so that slurmd's count never drains the
# node; ReturnToService=2 brings it up as soon as it registers.
cat >"$cluster/slurm.conf" <<EOF
ClusterName=granrheo-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=100 State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$cluster/slurm.conf

# -c: a clean state (no jobs or node states from an earlier run).
slurmctld -D -c >"$cluster/log/slurmctld.out" 2>&1 &
slurmctld_pid=$!
slurmd -D -c -N "$node" >"$cluster/log/slurmd.out" 2>&1 &
slurmd_pid=$!

state=""
for _ in $(seq 600); do
  kill -0 "$slurmctld_pid" 2>/dev/null ||
    skip "slurmctld exited: $(last_line "$cluster/log/slurmctld.out" "$cluster/log/slurmctld.log")"
  kill -0 "$slurmd_pid" 2>/dev/null ||
    skip "slurmd exited: $(last_line "$cluster/log/slurmd.out" "$cluster/log/slurmd.log")"
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [[ $state == idle ]] && break
  sleep 0.1
done
if [[ $state != idle ]]; then
  why="state ${state:-unknown}"
  reason=$(sinfo -h -n "$node" -o %E 2>/dev/null || true)
  [[ -n $reason && $reason != none ]] && why="$why, reason: $reason"
  skip "node $node not idle after 60 s ($why); slurmd: $(last_line "$cluster/log/slurmd.log")"
fi

small_sweep "$scratch/small.toml"
n=$(($("$granrheo" sweep "$scratch/small.toml" --out "$scratch/slurm" --list | wc -l) - 1))

# As the script's header says: the array, then collect once every task has ended. The jobs get
# this environment (sbatch's default --export=ALL): GRANRHEO and SLURM_CONF.
export GRANRHEO=$granrheo
array=$(sbatch --parsable --chdir="$scratch" --output="$scratch/logs/point-%A_%a.out" \
  --array=0-$((n - 1)) "$src/examples/slurm/sweep.sbatch" small.toml slurm)
array=${array%%;*}
collect=$(sbatch --parsable --chdir="$scratch" --output="$scratch/logs/collect-%j.out" \
  --dependency=afterany:"$array" --wrap "$granrheo collect slurm")
collect=${collect%%;*}

# Seconds of work on two cores; ten minutes means something is stuck.
for _ in $(seq 6000); do
  pending=$(squeue -h -j "$array,$collect" -o %r 2>/dev/null || true)
  [[ -z $pending ]] && break
  # Slurm holds a job whose launch failed (slurmstepd could not start): a fault of this host's
  # cluster, not of the script, and the jobs would wait for ever.
  if grep -q 'launch failed' <<<"$pending"; then
    why=$(grep 'fatal' "$cluster/log/slurmd.log" | tail -n 1 || true)
    [[ -n $why ]] || why=$(grep 'error' "$cluster/log/slurmd.log" | tail -n 1 || true)
    skip "slurmd could not launch the jobs: ${why:-(no error in slurmd.log)}"
  fi
  sleep 0.1
done
if [[ -n $(squeue -h -j "$array,$collect" 2>/dev/null) ]]; then
  squeue -j "$array,$collect" -o "%i %T %R" >&2 || true
  echo "the jobs did not end within 600 s" >&2
  exit 1
fi

# Every task and the collect job completed with exit code 0 (the controller keeps ended jobs
# for MinJobAge, 300 s; no accounting database is needed).
jobs=$(scontrol -o show job "$array"; scontrol -o show job "$collect")
ended=$(grep -c 'JobState=COMPLETED .*ExitCode=0:0' <<<"$jobs" || true)
if [[ $ended -ne $((n + 1)) ]]; then
  while read -r job; do
    grep -o '\b\(JobId\|ArrayTaskId\|JobState\|ExitCode\)=[^ ]*' <<<"$job" | tr '\n' ' '
    echo
  done <<<"$jobs" >&2
  tail -n 5 "$scratch"/logs/*.out >&2 || true
  echo "$ended of $((n + 1)) jobs completed with exit code 0" >&2
  exit 1
fi

"$granrheo" sweep "$scratch/small.toml" --out "$scratch/pool" --jobs 2 --quiet
same_tables "$scratch/pool" "$scratch/slurm"
echo "slurm: $n array tasks and the collect job, tables identical to the local pool's"

# examples/snakemake/Snakefile under Snakemake's own Slurm executor (--slurm), as its header
# describes: every point a batch job. Status checks once a second (the executor's default is
# one in 30 s). mem_mb below the node's RealMemory; no slurm_account, since this cluster keeps
# no accounts (the executor then finds none with sacct and submits without -A; it looks the
# user up in USER). Its state, and the HOME and cache it writes, stay in the scratch dir.
if ! command -v snakemake >/dev/null; then
  echo "snakemake --slurm not tried: snakemake is not installed"
  exit 0
fi
mkdir -p "$scratch/smk/home" "$scratch/smk/cache"
rc=0
USER=${USER:-$(id -un)} HOME=$scratch/smk/home XDG_CACHE_HOME=$scratch/smk/cache \
  timeout 600 snakemake -s "$src/examples/snakemake/Snakefile" --directory "$scratch/smk" \
  --slurm --jobs 4 --max-status-checks-per-second 1 \
  --default-resources slurm_partition=debug runtime=10 mem_mb=50 \
  --config sweep="$scratch/small.toml" out="$scratch/snakemake-slurm" granrheo="$granrheo" \
  >"$scratch/snakemake-slurm.log" 2>&1 || rc=$?
if [[ $rc -ne 0 ]]; then
  tail -n 30 "$scratch/snakemake-slurm.log" >&2
  echo "snakemake --slurm exited $rc (124: still running after 600 s)" >&2
  exit 1
fi
same_tables "$scratch/pool" "$scratch/snakemake-slurm"
echo "snakemake --slurm: $n point jobs, tables identical to the local pool's"
