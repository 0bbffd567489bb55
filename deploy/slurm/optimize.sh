#!/bin/bash
# An optimisation over a Slurm cluster: one job array of N tasks per
# journal unit (a batch of `population` candidates: a generation, or part of
# one after a CMA-ES restart; deploy/slurm/optimize-step.sbatch, each task
# evaluating its share), `stewart merge` after each, and `stewart run` at the end to write
# the tables, which equal the run on one machine for the same seed (all
# columns but eval_seconds). Run it where sbatch works (a login node):
#
#   deploy/slurm/optimize.sh studies/optimize_short_struts.yaml results/optimize_short_struts 8
#
# Stopped and started again, it goes on from the generations merged so far.
# STEWART names the binary (default: stewart on PATH); SBATCH_ARGS adds
# options to every sbatch (a partition, an account).
set -euo pipefail
STUDY=${1:?usage: optimize.sh STUDY.yaml OUT N}
OUT=${2:?usage: optimize.sh STUDY.yaml OUT N}
N=${3:?usage: optimize.sh STUDY.yaml OUT N}
STEWART=${STEWART:-stewart}
HERE=$(cd "$(dirname "$0")" && pwd)
export STEWART
mkdir -p "$OUT"
while :; do
  # shellcheck disable=SC2086
  sbatch --wait --parsable --array=0-$((N - 1)) ${SBATCH_ARGS:-} \
    --output="$OUT/slurm-%A_%a.log" "$HERE/optimize-step.sbatch" "$STUDY" "$OUT" >/dev/null
  if ! said=$("$STEWART" merge "$OUT"/shard-*-of-"$N" --out "$OUT" 2>&1); then
    if grep -q "already merged" <<<"$said"; then
      break
    fi
    echo "$said" >&2
    exit 1
  fi
  echo "$said"
  grep -q "every unit is in" <<<"$said" && break
done
"$STEWART" run "$STUDY" --out "$OUT" --progress none
