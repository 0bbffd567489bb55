#!/bin/bash
# Starts a one-node Slurm cluster on loopback (Debian's slurm-wlm and munge),
# submits a study as a real job array, waits for it, merges the shards and
# compares them with an unsharded run; given an optimisation study too, runs
# it with deploy/slurm/optimize.sh (a job array per generation) and compares
# its tables with the run on one machine. Needs root. Usage (from the
# repository):
#
#   deploy/slurm/one-node-cluster-test.sh target/release/stewart studies/sweep_h_d.yaml 3 [tests/data/optimize_cluster.yaml]
set -euo pipefail
STEWART=$(readlink -f "${1:?stewart binary}")
STUDY=$(readlink -f "${2:?study file}")
N=${3:-3}
OPT_STUDY=${4:+$(readlink -f "$4")}
export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq >/dev/null
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi
WORK=$(mktemp -d)
ETC=/etc/slurm
mkdir -p "$ETC" /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /etc/munge
# munge: a fresh key, the daemon in the foreground-less mode.
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown -R munge:munge /etc/munge /run/munge 2>/dev/null || true
chmod 0700 /etc/munge; chmod 0400 /etc/munge/munge.key
pgrep -x munged >/dev/null || su -s /bin/sh munge -c "/usr/sbin/munged" 2>/dev/null || /usr/sbin/munged --force
HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/{print $2}' /proc/meminfo) / 1024 - 512 ))
cat >"$ETC/slurm.conf" <<CONF
ClusterName=local
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
cleanup() {
  pkill -x slurmd 2>/dev/null || true
  pkill -x slurmctld 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
slurmctld -i
slurmd
for i in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE 'idle|mix' && break
  sleep 1
done
sinfo
cd "$WORK"
JOB=$(STEWART="$STEWART" sbatch --parsable --array=0-$((N - 1)) --cpus-per-task=1 \
  --output="$WORK/task-%a.log" "$OLDPWD/deploy/slurm/sweep.sbatch" "$STUDY")
echo "submitted array job $JOB"
for i in $(seq 300); do
  [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break
  sleep 1
done
cat "$WORK"/task-*.log
NAME=$(grep -E '^name:' "$STUDY" | awk '{print $2}')
OUTDIR=$(grep -E '^\s+dir:' "$STUDY" | awk '{print $2}')
OUTDIR=${OUTDIR:-results/$NAME}
"$STEWART" merge "$WORK/$OUTDIR"/shard-*-of-"$N" --out "$WORK/merged"
"$STEWART" run "$STUDY" --out "$WORK/all" --progress none >/dev/null
strip() { cut -d, -f"$(head -1 "$1" | tr , '\n' | grep -nv '^eval_seconds$' | cut -d: -f1 | paste -sd,)" "$1"; }
if diff <(strip "$WORK/merged/designs.csv") <(strip "$WORK/all/designs.csv"); then
  echo "ok: Slurm array of $N tasks merged equals the unsharded run"
else
  echo "MISMATCH between the Slurm array run and the unsharded run" >&2
  exit 1
fi
if [ -n "$OPT_STUDY" ]; then
  T0=$(date +%s)
  STEWART="$STEWART" "$OLDPWD/deploy/slurm/optimize.sh" "$OPT_STUDY" "$WORK/opt-cluster" "$N"
  "$STEWART" run "$OPT_STUDY" --out "$WORK/opt-one" --progress none >/dev/null
  for t in evaluations.csv pareto.csv best.yaml; do
    if [ "$t" = best.yaml ]; then
      same=$(cmp -s "$WORK/opt-cluster/$t" "$WORK/opt-one/$t" && echo yes || echo no)
    else
      same=$(diff -q <(strip "$WORK/opt-cluster/$t") <(strip "$WORK/opt-one/$t") >/dev/null && echo yes || echo no)
    fi
    if [ "$same" != yes ]; then
      echo "MISMATCH in $t between the optimisation over Slurm arrays and the run on one machine" >&2
      exit 1
    fi
  done
  echo "ok: the optimisation over $N-task Slurm arrays equals the run on one machine ($(( $(date +%s) - T0 )) s)"
fi
