#!/usr/bin/env bash
# run_fuzz.sh FUZZER SOURCE_DIR SECONDS: the fuzz target for SECONDS with a fixed seed, seeded
# with every problem and test data file (prefixed with each YAML reader's selector byte), the
# shipped robots and the small URDFs of tests/fuzz/urdf_seeds/ (the URDF reader's byte), the
# trajectory files of tests/fuzz/csv_seeds/ (the CSV reader's byte), and the
# regression inputs under tests/data/bad/. Fails on any finding (libFuzzer writes it to crash-*).
set -euo pipefail
fuzzer=$1 src=$2 seconds=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/corpus"
for f in "$src"/problems/*.yaml "$src"/tests/data/*.yaml; do
  for sel in 0 1 2; do
    { printf "\\x3$sel"; cat "$f"; } > "$work/corpus/$sel-$(basename "$f")"
  done
done
for f in "$src"/robots/*.urdf "$src"/tests/fuzz/urdf_seeds/*.urdf; do
  { printf "\\x33"; cat "$f"; } > "$work/corpus/3-$(basename "$f")"
done
for f in "$src"/tests/fuzz/csv_seeds/*.csv; do
  { printf "\\x34"; cat "$f"; } > "$work/corpus/4-$(basename "$f")"
done
regressions=()
[ -d "$src/tests/data/bad" ] && regressions=("$src/tests/data/bad")
cd "$work"
"$fuzzer" -seed=1 -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=4096 \
  -print_final_stats=1 corpus "${regressions[@]}" 2>&1 | tail -15
