#!/usr/bin/env bash
# The MPI checks, each against one process of the same build:
#   tune        mpiexec -np 2 tunes ppr_robust (short budget, 2 restarts) to the same gains and
#               journal, compares them with the paper's to the same compare.json, and runs the
#               same --front
#   evaluation  4096 plants under every aggregation, values, gradients, residuals: same bytes;
#               on a noisy real loop (sensing, drive) the same bytes and the same tuned gains
#   resume      a journal cut short continues with another rank count to the same gains
#   failure     a failing rank, a rank off rank 0's path, a crashing rank and an unwritable
#               --out end the run, never hang
#   stop        SIGTERM to one rank stops every rank; rank 0 writes the gains so far
# Usage: run_mpi_test.sh CHECK SLTUNE PROBE SOURCE_DIR
set -euo pipefail
check=$1 sltune=$2 probe=$3 src=$4
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
mpi() { local n=$1; shift; timeout 300 mpiexec -np "$n" --bind-to none "$@"; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp "$1" "$2" || { diff "$1" "$2" | head -20 >&2; fail "$3"; }; }

case $check in
  tune)
    args=(tune "$src/problems/ppr_robust.yaml" --max-evals 60 --restarts 2)
    "$sltune" "${args[@]}" --out "$work/one" >"$work/one.txt"
    mpi 2 "$sltune" "${args[@]}" --out "$work/two" >"$work/two.txt"
    same "$work/one/gains.yaml" "$work/two/gains.yaml" "gains.yaml differs between 1 process and 2 ranks"
    same "$work/one/journal.jsonl" "$work/two/journal.jsonl" "the evaluations differ"
    grep -v ' s, ' "$work/one.txt" | sed "s|$work/one|DIR|" >"$work/one.lines"
    grep -v ' s, ' "$work/two.txt" | sed "s|$work/two|DIR|" >"$work/two.lines"
    same "$work/one.lines" "$work/two.lines" "the printed verdict and gains differ"
    [ "$(grep -c '^tuned:' "$work/two.txt")" = 1 ] || fail "rank 0 alone should print the gains"
    cmp_args=(compare "$src/problems/ppr_robust.yaml" --gains "$work/one/gains.yaml" --paper)
    "$sltune" "${cmp_args[@]}" --out "$work/cmp1" >/dev/null
    mpi 2 "$sltune" "${cmp_args[@]}" --out "$work/cmp2" >/dev/null
    same "$work/cmp1/compare.json" "$work/cmp2/compare.json" "compare differs between 1 process and 2 ranks"
    front=(tune "$src/tests/data/tiny_tune.yaml" --front 1.2,1.5)
    "$sltune" "${front[@]}" --out "$work/f1" >/dev/null
    mpi 2 "$sltune" "${front[@]}" --out "$work/f2" >/dev/null
    for b in 1.2 1.5; do
      same "$work/f1/front/$b/gains.yaml" "$work/f2/front/$b/gains.yaml" "--front $b differs between 1 process and 2 ranks"
    done
    ;;
  evaluation)
    "$probe" "$src/problems/ppr_robust.yaml" 4096 >"$work/one.txt"
    grep -q '^residuals ' "$work/one.txt" || fail "probe printed no residuals"
    for n in 2 3; do
      mpi "$n" "$probe" "$src/problems/ppr_robust.yaml" 4096 >"$work/n$n.txt"
      same "$work/one.txt" "$work/n$n.txt" "evaluation with $n ranks differs from one process"
    done
    # The real loop's noise is a function of (seed, plant, case, sample, joint) alone: the same
    # bits on any rank count, and so the same tune.
    { cat "$src/problems/ppr_robust.yaml"
      printf 'sensing: {position: {noise: 1e-4}, velocity: {from: measured, noise: 1e-3}, seed: 7}\ndrive: {lag: 0.002, rate_limit: 2000}\n'
    } >"$work/loop.yaml"
    "$probe" "$work/loop.yaml" 256 >"$work/loop1.txt"
    mpi 2 "$probe" "$work/loop.yaml" 256 >"$work/loop2.txt"
    same "$work/loop1.txt" "$work/loop2.txt" "with a noisy real loop, 2 ranks differ from one process"
    args=(tune "$work/loop.yaml" --max-evals 8 --restarts 1 --no-box)
    "$sltune" "${args[@]}" --threads 1 --out "$work/l1" >/dev/null
    OMP_NUM_THREADS=2 "$sltune" "${args[@]}" --threads 2 --out "$work/l2" >/dev/null
    mpi 2 "$sltune" "${args[@]}" --out "$work/l3" >/dev/null
    same "$work/l1/gains.yaml" "$work/l2/gains.yaml" "with a noisy real loop, 2 threads tune other gains"
    same "$work/l1/gains.yaml" "$work/l3/gains.yaml" "with a noisy real loop, 2 ranks tune other gains"
    ;;
  resume)
    args=(tune "$src/tests/data/tiny_tune.yaml" --max-evals 60)
    "$sltune" "${args[@]}" --out "$work/full" >/dev/null
    records=$(($(wc -l <"$work/full/journal.jsonl") - 1))
    [ "$records" -gt 20 ] || fail "too few evaluations recorded ($records)"
    for n in 1 2; do  # cut with 1 process (n=2 resumes) and with 2 ranks (n=1 resumes)
      mkdir -p "$work/cut$n"
      if [ "$n" = 2 ]; then cp "$work/full/journal.jsonl" "$work/cut$n/"; else
        mpi 2 "$sltune" "${args[@]}" --out "$work/cut$n" >/dev/null; fi
      head -n $((records / 2 + 1)) "$work/cut$n/journal.jsonl" >"$work/cut$n/j" && mv "$work/cut$n/j" "$work/cut$n/journal.jsonl"
      rm -f "$work/cut$n/gains.yaml"
      if [ "$n" = 2 ]; then mpi 2 "$sltune" "${args[@]}" --resume --out "$work/cut$n" >/dev/null
      else "$sltune" "${args[@]}" --resume --out "$work/cut$n" >/dev/null; fi
      same "$work/full/gains.yaml" "$work/cut$n/gains.yaml" "resumed with $n rank(s): other gains"
      same "$work/full/journal.jsonl" "$work/cut$n/journal.jsonl" "resumed with $n rank(s): other journal"
    done
    ;;
  failure)
    args=(tune "$src/tests/data/tiny_tune.yaml" --max-evals 40)
    set +e
    SLTUNE_FAULT_RANK=1 mpi 2 "$sltune" "${args[@]}" --out "$work/a" >/dev/null 2>"$work/a.err"
    rc=$?
    set -e
    [ "$rc" = 4 ] || { cat "$work/a.err" >&2; fail "a failing rank: exit $rc, expected 4"; }
    grep -q '^sltune: error: rank 1: injected fault' "$work/a.err" || { cat "$work/a.err" >&2; fail "no message naming rank 1"; }
    [ ! -e "$work/a/gains.yaml" ] || fail "gains written by a failed run"
    set +e
    SLTUNE_FAULT_RANK=1 SLTUNE_FAULT=point mpi 2 "$sltune" "${args[@]}" --out "$work/p" >/dev/null 2>"$work/p.err"
    rc=$?
    set -e
    [ "$rc" = 4 ] && grep -q "^sltune: error: rank 1: its optimiser asked for another point than rank 0's" "$work/p.err" ||
      { cat "$work/p.err" >&2; fail "a rank off rank 0's path: exit $rc, expected 4 and a message"; }
    set +e
    SLTUNE_FAULT_RANK=1 SLTUNE_FAULT=abort mpi 2 "$sltune" "${args[@]}" --out "$work/b" >/dev/null 2>"$work/b.err"
    rc=$?
    set -e
    [ "$rc" != 0 ] && [ "$rc" != 124 ] || { cat "$work/b.err" >&2; fail "a crashing rank: exit $rc"; }
    [ ! -e "$work/b/gains.yaml" ] || fail "gains written by a crashed run"
    set +e
    mpi 2 "$sltune" "${args[@]}" --out /proc/sltune-no-such-folder >/dev/null 2>"$work/c.err"
    rc=$?
    set -e
    [ "$rc" = 3 ] || { cat "$work/c.err" >&2; fail "an unwritable --out: exit $rc, expected 3"; }
    [ "$(grep -c 'sltune-no-such-folder' "$work/c.err")" = 1 ] || { cat "$work/c.err" >&2; fail "expected one line naming the folder"; }
    ;;
  stop)
    # SIGTERM to rank 1 alone: every rank stops at the same evaluation, rank 0 writes the gains.
    mpi 2 "$sltune" tune "$src/problems/ppr_robust.yaml" --out "$work/s" >"$work/s.out" 2>"$work/s.err" &
    runner=$!
    for _ in $(seq 1 300); do
      [ -f "$work/s/journal.jsonl" ] && [ "$(wc -l <"$work/s/journal.jsonl")" -gt 100 ] && break
      sleep 0.1
    done
    rank1=""
    for p in $(pgrep -f "sltune tune .*$work/s"); do
      tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' && rank1=$p
    done
    [ -n "$rank1" ] || fail "rank 1 not found"
    kill -TERM "$rank1"
    set +e
    wait "$runner"
    rc=$?
    set -e
    [ "$rc" != 0 ] && [ "$rc" != 124 ] || { cat "$work/s.err" >&2; fail "stopped run: exit $rc"; }
    grep -q '"interrupted": true' "$work/s/report.json" || fail "report.json not marked interrupted"
    grep -q '^tuned:' "$work/s.out" || fail "rank 0 printed no gains"
    "$sltune" check "$src/problems/ppr_robust.yaml" --gains "$work/s/gains.yaml" >/dev/null ||
      fail "the gains written after the stop do not load or break (21)"
    ;;
  *) fail "unknown check $check" ;;
esac
echo "ok: $check"
