#!/bin/bash
# An optimisation over Kubernetes: for every generation, an Indexed Job of N
# pods (each evaluating its share, optimize-step-job.yaml), then a merge Job
# (optimize-merge-job.yaml); at the end a Job that writes the tables
# (optimize-tables-job.yaml). Paths are inside the shared volume (mounted at
# /data in the pods):
#
#   deploy/k8s/optimize.sh studies/optimize_short_struts.yaml results/optimize_short_struts 8
#
# Started again, it goes on from the generations merged so far (delete the
# jobs of the generation it stopped in first).
set -euo pipefail
STUDY=${1:?usage: optimize.sh STUDY.yaml OUT N}
OUT=${2:?usage: optimize.sh STUDY.yaml OUT N}
N=${3:?usage: optimize.sh STUDY.yaml OUT N}
HERE=$(cd "$(dirname "$0")" && pwd)
apply() {
  sed -e "s#GENERATION#$2#g; s#SHARDS#$N#g; s#STUDY#$STUDY#g; s#OUT#$OUT#g" "$HERE/$1" |
    kubectl apply -f - >/dev/null
}
# Waits for job $1 to succeed (0) or fail (1).
finished() {
  while :; do
    s=$(kubectl get "job/$1" -o jsonpath='{.status.succeeded}/{.status.failed}')
    case "$s" in
      [1-9]*/*) return 0 ;;
      */[1-9]*) [ "$2" = once ] && return 1 ;;
    esac
    sleep 5
  done
}
g=0
while :; do
  apply optimize-step-job.yaml "$g"
  finished "stewart-optimize-step-$g" retry
  apply optimize-merge-job.yaml "$g"
  finished "stewart-optimize-merge-$g" once || true
  said=$(kubectl logs "job/stewart-optimize-merge-$g")
  echo "$said"
  if grep -q "every unit is in\|already merged" <<<"$said"; then
    break
  fi
  grep -q "merged unit" <<<"$said" || { echo "the merge of generation $g failed" >&2; exit 1; }
  g=$((g + 1))
done
apply optimize-tables-job.yaml tables
finished stewart-optimize-tables once
