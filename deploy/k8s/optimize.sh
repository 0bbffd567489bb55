#!/bin/bash
# An optimisation over Kubernetes: for every journal unit (a batch of
# `population` candidates), an Indexed Job of N pods, each evaluating its
# share (optimize-step-job.yaml), then a merge Job (optimize-merge-job.yaml);
# at the end a Job that writes the tables (optimize-tables-job.yaml). Paths
# are inside the shared volume (mounted at /data in the pods):
#
#   deploy/k8s/optimize.sh studies/optimize_short_struts.yaml results/optimize_short_struts 8
#
# The jobs are named after OUT (stewart-<tag>-step-<unit>, …); the jobs of
# an earlier run into the same OUT are deleted first, and the run goes on
# from the units merged so far.
set -euo pipefail
STUDY=${1:?usage: optimize.sh STUDY.yaml OUT N}
OUT=${2:?usage: optimize.sh STUDY.yaml OUT N}
N=${3:?usage: optimize.sh STUDY.yaml OUT N}
HERE=$(cd "$(dirname "$0")" && pwd)
# A DNS-label tag from OUT's last component.
TAG=$(basename "$OUT" | tr 'A-Z_.' 'a-z--' | tr -cd 'a-z0-9-' | cut -c1-30 | sed 's/-*$//')
TAG=${TAG:-run}
# Escapes a value for the right-hand side of a sed s### command.
esc() { printf '%s' "$1" | sed -e 's/[#&\\]/\\&/g'; }
apply() {
  sed -e "s#@TAG@#$(esc "$TAG")#g; s#@UNIT@#$2#g; s#@SHARDS@#$N#g" \
    -e "s#@STUDY@#$(esc "$STUDY")#g; s#@OUT@#$(esc "$OUT")#g" "$HERE/$1" |
    kubectl apply -f - >/dev/null
}
# Waits for job $1 to complete (returns 0) or fail (returns 1).
finished() {
  while :; do
    c=$(kubectl get "job/$1" -o jsonpath='{range .status.conditions[*]}{.type}={.status} {end}')
    case " $c" in
      *" Complete=True"*) return 0 ;;
      *" Failed=True"*) return 1 ;;
    esac
    sleep 5
  done
}
kubectl get jobs -o name | grep -E "^job.batch/stewart-$TAG-(step-[0-9]+|merge-[0-9]+|tables)$" |
  xargs -r kubectl delete >/dev/null
u=0
while :; do
  apply optimize-step-job.yaml "$u"
  finished "stewart-$TAG-step-$u" || { echo "the shards of unit $u failed: kubectl logs job/stewart-$TAG-step-$u" >&2; exit 1; }
  apply optimize-merge-job.yaml "$u"
  finished "stewart-$TAG-merge-$u" || true
  said=$(kubectl logs "job/stewart-$TAG-merge-$u")
  echo "$said"
  if grep -q "every unit is in\|already merged" <<<"$said"; then
    break
  fi
  grep -q "merged unit" <<<"$said" || { echo "the merge of unit $u failed" >&2; exit 1; }
  u=$((u + 1))
done
apply optimize-tables-job.yaml tables
finished "stewart-$TAG-tables"
