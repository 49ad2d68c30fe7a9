#!/usr/bin/env bash
# The layers of docs/ARCHITECTURE.md, model <- control <- sim <- eval <- tune <- io <- app: a
# header or source of one layer includes no layer after it in that list (sltune/LAYER/... or,
# for the internal headers, LAYER/... and ../LAYER/...). Usage: check_layers.sh SOURCE_DIR
set -euo pipefail
cd "$1"
layers=(model control sim eval tune io app)
status=0
for i in "${!layers[@]}"; do
  layer=${layers[$i]}
  later=("${layers[@]:$((i + 1))}")
  [ ${#later[@]} -gt 0 ] || continue
  pattern="#include \"(sltune/|\.\./)?($(IFS='|'; echo "${later[*]}"))/"
  dirs=()
  for d in "include/sltune/$layer" "src/$layer"; do [ -d "$d" ] && dirs+=("$d"); done
  files=$(find "${dirs[@]}" -name '*.[ch]pp')
  [ -n "$files" ] || { echo "FAIL: layer $layer has no files"; exit 1; }
  if found=$(grep -nE "$pattern" $files); then
    echo "FAIL: $layer includes a later layer:"
    echo "$found"
    status=1
  fi
done
[ $status = 0 ] && echo "ok: ${layers[*]}"
exit $status
