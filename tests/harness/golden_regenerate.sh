#!/bin/sh
# golden_regenerate.sh BUILD_DIR [RUNS]: runs every scenario (scenarios/*.yaml, scenarios/faults/*.yaml;
# not the sweep files) RUNS times (default 4) with BUILD_DIR's hil and rewrites
# tests/harness/golden/outputs.txt from the runs (golden_outputs.py --write: an output is kept only
# where every run agrees; the runs whose bus follows the wall clock somewhere differ in a part of
# their runs only, hence more than two). For a change that is meant to move outputs; commit the
# file with the change.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:?usage: golden_regenerate.sh BUILD_DIR [RUNS]}
runs=${2:-4}
hil=$build/harness/hil
[ -x "$hil" ] || { echo "golden_regenerate.sh: no $hil (build first: ./hil build)" >&2; exit 2; }
scratch=$(mktemp -d "${TMPDIR:-/tmp}/hil-golden.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# The scenarios; then RUNS passes over them at once (a loaded machine, as under ctest -j, shows
# which outputs follow the wall clock).
names=""
for f in "$root"/scenarios/*.yaml "$root"/scenarios/faults/*.yaml; do
  grep -q '^sweep:' "$f" && continue
  names="$names $(basename "$f" .yaml)"
done
pass() {
  for n in $names; do
    f=$root/scenarios/$n.yaml
    [ -f "$f" ] || f=$root/scenarios/faults/$n.yaml
    rc=0
    "$hil" run "$f" --out "$scratch/$1/$n" -q >/dev/null 2>&1 || rc=$?
    [ $rc -eq 0 ] || { echo "golden_regenerate.sh: $n exited $rc in pass $1 (every scenario must pass first)" >&2; return 1; }
  done
}
pids=""
r=0
while [ $r -lt "$runs" ]; do
  r=$((r + 1))
  pass $r &
  pids="$pids $!"
done
failed=0
for p in $pids; do wait "$p" || failed=1; done
[ $failed -eq 0 ] || exit 1
# shellcheck disable=SC2086
python3 "$root/tests/harness/golden_outputs.py" --write "$root/tests/harness/golden/outputs.txt" \
  "$(seq -s, -f "$scratch/%g" 1 "$runs")" $names
