#!/usr/bin/env bash
# Installs sltune from BUILD into a scratch prefix, builds tests/consumer against it with
# find_package(sltune) and runs it on PROBLEM (it checks the gains it tunes; see main.cpp).
# Also checks that the plotting package is installed and runs from there.
set -euo pipefail
build=$1 src=$2 problem=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/consumer" "$problem" "$work/tune"
echo "consumer: tuned through find_package(sltune) with journal, resume and stop; the gains check out"

plot=$work/prefix/share/sltune/plot
mkdir "$work/empty"
set +e
out=$(/usr/bin/python3 "$plot" "$work/empty" 2>&1)
rc=$?
set -e
if [[ $rc -ne 2 || $out != *"nothing to plot"* ]]; then
  echo "installed plotting package $plot: expected exit 2 and 'nothing to plot', got $rc: $out" >&2
  exit 1
fi
echo "consumer: the installed plotting package runs ($out)"
