#!/bin/bash
# One journal unit of an optimisation (a batch of `population` candidates)
# as a Slurm job array: each task evaluates its share of the next unit (the
# candidates whose index is K modulo N) into OUT/shard-K-of-N.
# deploy/slurm/optimize.sh submits one such array per unit and merges it; by
# hand:
#
#   sbatch --wait --array=0-7 deploy/slurm/optimize-step.sbatch studies/optimize_short_struts.yaml results/optimize_short_struts
#   stewart merge results/optimize_short_struts/shard-*-of-8 --out results/optimize_short_struts
#
# `stewart run` reads SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT, replays the generations merged so far from
# OUT/journal.jsonl and evaluates only its share. A resubmitted task finds
# its share done.
#SBATCH --job-name=stewart-optimize
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=stewart-%A_%a.log
set -euo pipefail
STUDY=${1:?usage: sbatch --array=0-(N-1) optimize-step.sbatch STUDY.yaml OUT}
OUT=${2:?usage: sbatch --array=0-(N-1) optimize-step.sbatch STUDY.yaml OUT}
STEWART=${STEWART:-stewart}
exec "$STEWART" run "$STUDY" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}" --progress plain
