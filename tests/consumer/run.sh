#!/usr/bin/env bash
# Installs sltune from BUILD into a scratch prefix, builds tests/consumer against it with
# find_package(sltune), runs it on PROBLEM and checks that it wrote a gain file.
set -euo pipefail
build=$1 src=$2 problem=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/consumer" "$problem" "$work/gains.yaml"
grep -q "ros__parameters:" "$work/gains.yaml"
grep -q "k1d: " "$work/gains.yaml"
echo "consumer: tuned through find_package(sltune)"
