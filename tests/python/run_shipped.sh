#!/usr/bin/env bash
# Runs every shipped study and `stewart reproduce` with one binary into one
# folder (for tests/python/compare_results.py): run_shipped.sh BIN OUT_DIR
set -euo pipefail
bin=$(realpath "$1")
out=$2
cd "$(dirname "$0")/../.."
mkdir -p "$out" "$out.logs"
for s in studies/*.yaml; do
  name=$(basename "$s" .yaml)
  case $name in track_design) continue ;; esac
  "$bin" run "$s" --out "$out/$name" --progress none >"$out.logs/$name.log" 2>&1 || { echo "$name failed"; cat "$out.logs/$name.log"; exit 1; }
done
"$bin" reproduce --out "$out/reproduce" >"$out.logs/reproduce.stdout" 2>"$out.logs/reproduce.log"
