#!/usr/bin/env bash
# The same bits from every build: a short tune of problems/ppr_robust.yaml (208 evaluations:
# SBPLX on the batched rollouts, then SLSQP on their Jet gradients) must reproduce, evaluation by evaluation, the
# objective and the checksum of the whole journal record (point, objective, gradient,
# constraints and their gradients) committed in ppr_robust.records, and the gains in
# ppr_robust.gains.yaml.
# Usage:
#   golden.sh SRC SLTUNE [OTHER]   check SLTUNE; with OTHER (another build: tools/test's
#                                  x86-64-v3 one) check it too, and that it resumes a journal
#                                  SLTUNE wrote, cut short, to the same records and gains
#   golden.sh --update SRC SLTUNE  rewrite the golden files, for a change meant to change
#                                  results (say so in its commit)
set -euo pipefail
update=0
[ "${1:-}" = --update ] && { update=1; shift; }
src=$1 sltune=$2 other=${3:-}
here=$src/tests/golden
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
args=(tune "$src/problems/ppr_robust.yaml" --optimizer nlopt:LN_SBPLX --optimizer nlopt:LD_SLSQP
      --max-evals 30 --restarts 1 --threads 2)

# "i grad objective checksum" per record (nlohmann writes the keys in order: ..., f, grad, i, ...).
records() {
  tail -n +2 "$1/journal.jsonl" |
    sed -E 's/.*"f":"([^"]*)","grad":(true|false),"i":([0-9]+),.* ([0-9a-f]{16})$/\3 \2 \1 \4/'
}
gains() { grep -v '"problem_file"' "$1/gains.yaml"; }
check() {  # DIR WHAT
  records "$1" >"$work/records"
  cmp -s "$work/records" "$here/ppr_robust.records" || {
    diff "$here/ppr_robust.records" "$work/records" | head -4 >&2
    fail "$2: the evaluations differ from tests/golden/ppr_robust.records (first difference above: golden <, this >)"
  }
  gains "$1" | cmp -s - "$here/ppr_robust.gains.yaml" || fail "$2: gains.yaml differs from tests/golden/ppr_robust.gains.yaml"
}

tune() {  # SLTUNE DIR [OPTION]: a tune whose progress is shown only when it fails
  "$1" "${args[@]}" --out "$2" ${3:-} >/dev/null 2>"$2.err" || { cat "$2.err" >&2; fail "$1 ${3:-} failed"; }
}
tune "$sltune" "$work/a"
if [ $update = 1 ]; then
  records "$work/a" >"$here/ppr_robust.records"
  gains "$work/a" >"$here/ppr_robust.gains.yaml"
  echo "golden: wrote $(wc -l <"$here/ppr_robust.records") records and the gains"
  exit 0
fi
[ "$(wc -l <"$here/ppr_robust.records")" -ge 200 ] || fail "the golden file holds fewer than 200 evaluations"
check "$work/a" "$sltune"
[ -n "$other" ] || exit 0
tune "$other" "$work/b"
check "$work/b" "$other"
mkdir "$work/c"
head -n 101 "$work/a/journal.jsonl" >"$work/c/journal.jsonl"  # the header and 100 records
tune "$other" "$work/c" --resume
check "$work/c" "$other resuming $sltune's journal"
