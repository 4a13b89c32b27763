#!/bin/sh
# docs_snippets.sh HIL SOURCE_DIR OUT: the Kubernetes Indexed Job, GitHub Actions matrix and GitLab
# `parallel:` snippets of docs/sweeps.md, as written there: each one's `hil sweep` line is taken from
# the page and run, with `--dry-run`, once per shard with the variables its engine sets (Kubernetes:
# JOB_COMPLETION_INDEX = 0..completions-1 and the HIL_SHARD_COUNT of the snippet, which must equal its
# completions; GitHub: ${{ matrix.shard }} = each matrix entry; GitLab: CI_NODE_INDEX = 1..parallel,
# CI_NODE_TOTAL = parallel). The shards must list every run of the sweep exactly once.
hil=$1 src=$(cd "$2" && pwd) out=$3
doc=$src/docs/sweeps.md
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$out"; mkdir -p "$out"
[ -f "$doc" ] || fail "no $doc"
cd "$src" || exit 1
unset HIL_SHARD_INDEX HIL_SHARD_COUNT SLURM_ARRAY_TASK_ID JOB_COMPLETION_INDEX CI_NODE_INDEX CI_NODE_TOTAL

# dry COMMAND: the shell command with `hil sweep` (or `./hil sweep`) replaced by this hil's dry run;
# prints the run ids it lists.
dry() {
  dry_cmd=$(printf '%s\n' "$1" | sed -E "s#(\./)?hil sweep #'$hil' sweep --dry-run #")
  sh -c "$dry_cmd" > "$out/one.txt" 2> "$out/one.err" || fail "'$dry_cmd' failed: $(cat "$out/one.err")"
  tail -n +2 "$out/one.txt" | cut -d' ' -f1
}
# check NAME SWEEP_FILE: the ids in $out/NAME.ids are the sweep's, each once.
check() {
  "$hil" sweep "$2" --dry-run | tail -n +2 | cut -d' ' -f1 | sort > "$out/all.ids"
  sort "$out/$1.ids" > "$out/$1.sorted"
  [ -s "$out/all.ids" ] || fail "$1: the sweep has no runs"
  cmp -s "$out/all.ids" "$out/$1.sorted" ||
    fail "$1: the shards do not hold every run once: $(tr '\n' ' ' < "$out/$1.sorted") vs $(tr '\n' ' ' < "$out/all.ids")"
  echo "ok: $1: $(wc -l < "$out/all.ids") runs, each in one shard"
}
sweep_of() { printf '%s\n' "$1" | grep -oE 'scenarios/[A-Za-z0-9_.-]+\.yaml' | head -n 1; }

# Kubernetes.
line=$(grep -F '"sh", "-c", "hil sweep' "$doc") || fail "no Kubernetes command in $doc"
cmd=$(printf '%s\n' "$line" | sed -E 's/.*"sh", "-c", "(.*)"\].*/\1/')
n=$(grep -E '^  completions: [0-9]+$' "$doc" | grep -oE '[0-9]+')
count=$(grep -F 'name: HIL_SHARD_COUNT' "$doc" | sed -E 's/.*value: "([0-9]+)".*/\1/')
[ -n "$n" ] && [ "$n" = "$count" ] || fail "Kubernetes: HIL_SHARD_COUNT ($count) is not the Job's completions ($n)"
: > "$out/kubernetes.ids"
i=0
while [ $i -lt "$n" ]; do
  JOB_COMPLETION_INDEX=$i HIL_SHARD_COUNT=$count dry "$cmd" >> "$out/kubernetes.ids"
  i=$((i + 1))
done
check kubernetes "$(sweep_of "$cmd")"

# GitHub Actions.
line=$(grep -E '^ *- run: \./hil sweep .*--shard \$\{\{ matrix\.shard \}\}/' "$doc") ||
  fail "no GitHub Actions command in $doc"
cmd=$(printf '%s\n' "$line" | sed -E 's/^ *- run: //')
entries=$(grep -E 'matrix: \{shard: \[' "$doc" | sed -E 's/.*\[(.*)\].*/\1/' | tr -d ' ' | tr ',' ' ')
[ -n "$entries" ] || fail "no GitHub matrix"
: > "$out/github.ids"
for k in $entries; do
  dry "$(printf '%s\n' "$cmd" | sed "s/\${{ matrix.shard }}/$k/g")" >> "$out/github.ids"
done
check github "$(sweep_of "$cmd")"

# GitLab CI.
line=$(grep -E '^    - \./hil sweep .*--shard auto.*CI_NODE_INDEX' "$doc") || fail "no GitLab command in $doc"
cmd=$(printf '%s\n' "$line" | sed -E 's/^    - //')
n=$(grep -E '^  parallel: [0-9]+$' "$doc" | grep -oE '[0-9]+')
[ -n "$n" ] || fail "no GitLab parallel:"
: > "$out/gitlab.ids"
i=1
while [ $i -le "$n" ]; do
  CI_NODE_INDEX=$i CI_NODE_TOTAL=$n dry "$cmd" >> "$out/gitlab.ids"
  i=$((i + 1))
done
check gitlab "$(sweep_of "$cmd")"
