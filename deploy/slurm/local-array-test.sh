#!/bin/bash
# Runs the Slurm array workflow without a Slurm cluster: each shard is
# started with the environment a job array gives its tasks, then the shards
# are merged and compared with an unsharded run. Usage (from the repository):
#
#   deploy/slurm/local-array-test.sh target/release/stewart studies/sweep_r2_phi.yaml 4
set -euo pipefail
STEWART=${1:?stewart binary}
STUDY=${2:?study file}
N=${3:-4}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for ((k = 0; k < N; k++)); do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=$N \
    "$STEWART" run "$STUDY" --out "$WORK/sharded" --progress none >/dev/null
done
"$STEWART" merge "$WORK"/sharded/shard-*-of-"$N" --out "$WORK/merged" >/dev/null
"$STEWART" run "$STUDY" --out "$WORK/all" --progress none >/dev/null
# Compare everything but the timing column.
strip() { cut -d, -f"$(head -1 "$1" | tr , '\n' | grep -nv '^eval_seconds$' | cut -d: -f1 | paste -sd,)" "$1"; }
if diff <(strip "$WORK/merged/designs.csv") <(strip "$WORK/all/designs.csv") >/dev/null; then
  echo "ok: $N shards merged equal the unsharded run"
else
  echo "MISMATCH between merged shards and the unsharded run" >&2
  exit 1
fi
