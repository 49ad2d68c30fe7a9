#!/usr/bin/env bash
# Test of the plotting package (tools/plot, run as `sltune plot`):
#  1. the paper's three cases simulated: every per-case figure;
#  2. tests/data/tiny_tune.yaml simulated with its own and with tuned gains, tuned, compared,
#     verified and its two fronts tuned (peak budgets, settled allowances): the simulation,
#     overlay, comparison, tuning, verification and front figures (compare.md removed first: the
#     report is built from compare.json).
# check_report.py checks that every figure exists, decodes, is 1600x1000 px and that report.md and
# report.html show each one. render_failure.py: a figure that cannot be rendered (in any of the
# processes that render them) is named once and left out, exit 1. Also checks that a folder with
# nothing to plot exits 2, and (test_folders.py, pytest) that runs are found in any folder, one
# report per problem, and what cannot be placed is refused in one line.
#
# Usage: tests/plot/plot_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR SOURCE_DIR" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
py=/usr/bin/python3
sltune=$build/sltune

work=$(mktemp -d "${TMPDIR:-/tmp}/sltune_plot_test.XXXXXX")
trap 'rm -rf "$work"' EXIT

fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

if "$py" -c 'import matplotlib, numpy' 2>/dev/null; then
  ok "$py has matplotlib and numpy"
else
  bad "$py lacks matplotlib or numpy (apt-get install python3-matplotlib)"
  exit 1
fi

run() {  # run LOG COMMAND...: the command must succeed
  local log=$1
  shift
  if (cd "$src" && "$@") >"$log" 2>&1; then
    ok "$*"
  else
    bad "$* failed:"; cat "$log"
    exit 1
  fi
}

paper=$work/paper_run
run "$work/simulate.log" "$sltune" simulate problems/ppr_paper.yaml --out "$paper/paper"
run "$work/plot_paper.log" "$sltune" plot "$paper"
"$py" "$src/tests/plot/check_report.py" "$paper" sim || fail=1
n=$(ls "$paper"/figures/paper_case_*.png | wc -l)
[[ $n -eq 12 ]] && ok "12 per-case figures of the paper's cases" || bad "$n per-case figures, expected 12"

tiny=$work/tiny_run
problem=tests/data/tiny_tune.yaml
run "$work/tune.log" "$sltune" tune "$problem" --out "$tiny/tune"
run "$work/sim_own.log" "$sltune" simulate "$problem" --out "$tiny/paper"
run "$work/sim_tuned.log" "$sltune" simulate "$problem" --gains "$tiny/tune/gains.yaml" --out "$tiny/tuned"
run "$work/compare.log" "$sltune" compare "$problem" --gains "$tiny/tune/gains.yaml" --paper --out "$tiny/compare"
rm "$tiny/compare/compare.md"
# verify's exit code is its sign-off (1: the tuned set violates on certificate plants, as this
# tiny problem's does against its own gains' peaks); its files and figures are made either way.
(cd "$src" && "$sltune" verify "$problem" --gains "$tiny/tune/gains.yaml" --paper --points 16 \
   --iterations 4 --out "$tiny/verify") >"$work/verify.log" 2>&1 && rc=0 || rc=$?
if grep -qE '^tune: (diverges|.*at most [1-9])' "$work/verify.log"; then want=1; else want=0; fi
if [ "$rc" = "$want" ]; then ok "verify (exit $rc, its sign-off)"; else bad "verify exit $rc, expected $want:"; cat "$work/verify.log"; exit 1; fi
run "$work/front.log" "$sltune" tune "$problem" --front 1.2,1.5 --from "$tiny/tune" --out "$tiny/front"
run "$work/settled.log" "$sltune" tune "$problem" --front-of settled --front 1.5,3 --out "$tiny/front_settled"
run "$work/plot_tiny.log" "$sltune" plot "$tiny"
"$py" "$src/tests/plot/check_report.py" "$tiny" sim overlay compare tune verify front || fail=1
"$py" "$src/tests/plot/render_failure.py" "$src" "$tiny" || fail=1
"$py" "$src/tests/plot/browser_check.py" "$tiny" || fail=1

# A folder with nothing to plot: one line, exit 2.
mkdir -p "$work/empty"
set +e
out=$("$sltune" plot "$work/empty" 2>&1)
rc=$?
set -e
if [[ $rc -eq 2 && $(printf '%s\n' "$out" | wc -l) -eq 1 ]]; then
  ok "an empty folder: exit 2, one line ($out)"
else
  bad "an empty folder: expected exit 2 and one line, got exit $rc and: $out"
fi

if "$py" -m pytest -q -p no:cacheprovider "$src/tests/plot/test_folders.py" >"$work/folders.log" 2>&1; then
  ok "test_folders.py: $(tail -n 1 "$work/folders.log")"
else
  bad "test_folders.py:"; cat "$work/folders.log"
fi

if [[ $fail -ne 0 ]]; then
  echo "plot_test: FAILED"
  exit 1
fi
echo "plot_test: all checks passed"
