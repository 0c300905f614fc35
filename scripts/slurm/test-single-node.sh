#!/usr/bin/env bash
# The SLURM path for real: installs Debian's slurm-wlm and munge (as root), starts a
# one-node cluster on loopback (munged, slurmctld, slurmd), submits a sweep as a
# 3-task job array plus the dependent merge (submit.sh), waits for both, and
# compares the merged file with an unsharded run. Stops the daemons it started.
# Usage: scripts/slurm/test-single-node.sh [CONFIG.toml]   (default: figures/2c.toml)
# Exit 0: the round trip agrees; 1: it ran and disagrees (or a job failed); 3: no
# cluster could be started here (the reason printed).
set -euo pipefail
nocluster() { echo "cannot start a single-node SLURM cluster here: $*" >&2; exit 3; }
root=$(cd "$(dirname "$0")/../.." && pwd)
config=$(realpath "${1:-$root/figures/2c.toml}")
t0=$(date +%s)
cd "$root"
cargo build --release -q
bin=$root/target/release/epiflex
[[ $(id -u) -eq 0 ]] || nocluster "needs root (apt-get, munge, slurmd)"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq || nocluster "apt-get update failed"
  apt-get install -y -qq slurm-wlm munge >/dev/null || nocluster "apt-get install slurm-wlm munge failed"
fi

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) * 9 / 10 ))
work=$(mktemp -d /tmp/epiflex-slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge: a key, its run directory, the daemon as the munge user
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  install -d -o munge -g munge -m 700 /etc/munge /var/lib/munge /var/log/munge
  install -d -o munge -g munge -m 755 /run/munge
  [[ -s /etc/munge/munge.key ]] || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none; }
  chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
  runuser -u munge -- munged --force
  sleep 1
  pids+=("$(cat /run/munge/munged.pid)")
fi
munge -n | unmunge | grep -q Success || nocluster "munge does not authenticate (munge -n | unmunge)"

mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=epiflex
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -i || nocluster "slurmctld did not start ($(tail -3 /var/log/slurm/slurmctld.log 2>/dev/null))"
sleep 1
pids+=("$(cat /run/slurmctld.pid)")
slurmd || nocluster "slurmd did not start ($(tail -3 /var/log/slurm/slurmd.log 2>/dev/null))"
sleep 1
pids+=("$(cat /run/slurmd.pid)")
up=
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && { up=1; break; }
  sleep 1
done
[[ -n $up ]] || nocluster "the node did not come up: $(sinfo 2>&1 | tail -2)"
sinfo

read -r array merge < <(EPIFLEX=$bin scripts/slurm/submit.sh "$config" 3 "$work/out")
echo "submitted array $array, merge $merge"
for _ in $(seq 600); do
  [[ -z $(squeue -h -j "$array,$merge" 2>/dev/null) ]] && break
  sleep 1
done
[[ -z $(squeue -h -j "$array,$merge" 2>/dev/null) ]] || { echo "jobs still queued after 600 s" >&2; squeue; exit 1; }
[[ -f $work/out/all.csv ]] || { echo "no merged file: the jobs failed" >&2; cat "$work"/out/slurm-*.out >&2 || true; exit 1; }

"$bin" sweep "$config" --out "$work/whole.csv" >/dev/null 2>&1
if cmp "$work/out/all.csv" "$work/whole.csv"; then
  echo "SLURM round trip: the merged shards equal the unsharded run ($(($(wc -l < "$work/whole.csv") - 1)) points) in $(( $(date +%s) - t0 )) s"
else
  diff "$work/out/all.csv" "$work/whole.csv" | head >&2
  exit 1
fi
