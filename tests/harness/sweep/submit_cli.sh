#!/bin/sh
# submit_cli.sh HIL HERE OUT: `hil sweep --submit slurm` against stand-ins for sbatch, squeue and
# scancel (no cluster; the Slurm tier, slurm_tier.sh, meets the real one): the commands and the
# environment it gives sbatch, what it prints, --wait's exit status from the report job's end, and
# every refusal (exit 2, a clear message, nothing left in the output folder, nothing left submitted).
hil=$(realpath "$1") here=$(cd "$2" && pwd) out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"; mkdir -p "$out/bin" "$out/empty"
out=$(cd "$out" && pwd)
fig3=$here/../../../scenarios/fig3_stiffness_ratio.yaml
unset HIL SLURM_CONF

# Stand-ins. sbatch: records its arguments and HIL; refuses what $FAKE_REFUSE names ("array",
# "report"); the array is job 41, the report 42 (which writes the report log, as the job would).
cat > "$out/bin/sbatch" << 'EOS'
#!/bin/sh
script=
for a in "$@"; do script=$a; done
kind=array
case "$*" in *--dependency=*) kind=report ;; esac
echo "$* HIL=${HIL:-unset}" >> "$FAKE_LOG/sbatch.args"
if [ "${FAKE_REFUSE:-}" = "$kind" ]; then
  echo "sbatch: error: Batch job submission failed: Invalid account or account/partition combination specified" >&2
  exit 1
fi
if [ $kind = array ]; then echo "41;testcluster"; else
  printf 'PASS  fake report\n' > "$(dirname "$script")/report.log"
  echo 42
fi
EOS
# squeue: the answers in $FAKE_LOG/squeue.N (N = 1, 2, ...), the last one repeated.
cat > "$out/bin/squeue" << 'EOS'
#!/bin/sh
n=$(($(cat "$FAKE_LOG/squeue.count" 2> /dev/null || echo 0) + 1))
echo $n > "$FAKE_LOG/squeue.count"
echo "$*" > "$FAKE_LOG/squeue.args"
f=$FAKE_LOG/squeue.$n
[ -f "$f" ] || f=$(ls "$FAKE_LOG"/squeue.[0-9]* | sort -t. -k2 -n | tail -n 1)
cat "$f"
EOS
cat > "$out/bin/scancel" << 'EOS'
#!/bin/sh
echo "$*" >> "$FAKE_LOG/scancel.args"
EOS
chmod +x "$out/bin/sbatch" "$out/bin/squeue" "$out/bin/scancel"
export FAKE_LOG=$out/log
fresh() { rm -rf "$FAKE_LOG"; mkdir -p "$FAKE_LOG"; }

# expect2 WHAT PATTERN DIR ARGS...: exit 2, the message, DIR not created (hil runs with PATH=$hil_path).
hil_path=$PATH
expect2() {
  what=$1 pattern=$2 dir=$3; shift 3
  env PATH="$hil_path" "$hil" "$@" > "$out/msg.txt" 2>&1; rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, not 2: $(cat "$out/msg.txt")"
  grep -q -- "$pattern" "$out/msg.txt" || fail "$what: message lacks '$pattern': $(cat "$out/msg.txt")"
  [ ! -e "$dir" ] || fail "$what: left $dir"
}

# No sbatch on PATH.
fresh
hil_path=$out/empty
expect2 "no sbatch" "sbatch not found on PATH" "$out/o1" sweep "$fig3" --submit slurm --out "$out/o1"
export PATH="$out/bin:$PATH"
hil_path=$PATH

# Options that do not go together, and what a script cannot hold.
expect2 "--shards alone" "need --submit" "$out/o2" sweep "$fig3" --shards 2 --out "$out/o2"
expect2 "--wait alone" "need --submit" "$out/o2" sweep "$fig3" --wait --out "$out/o2"
expect2 "--submit with --shard" "--shard is for one" "$out/o2" sweep "$fig3" --submit slurm --shard 0/2 --out "$out/o2"
expect2 "--submit with --jobs" "cpus-per-task" "$out/o2" sweep "$fig3" --submit slurm --jobs 2 --out "$out/o2"
expect2 "--submit with --dry-run" "exclude each other" "$out/o2" sweep "$fig3" --submit slurm --dry-run --out "$out/o2"
expect2 "--submit pbs" "slurm" "$out/o2" sweep "$fig3" --submit pbs --out "$out/o2"
expect2 "--slurm-arg=--array" "sets --array itself" "$out/o2" sweep "$fig3" --submit slurm --slurm-arg=--array=0-1 --out "$out/o2"
expect2 "--slurm-arg=debug" "must start with '-'" "$out/o2" sweep "$fig3" --submit slurm --slurm-arg=debug --out "$out/o2"
expect2 "a space in --out" "a space" "$out/o 2" sweep "$fig3" --submit slurm --out "$out/o 2"
mkdir -p "$out/busy"; echo keep > "$out/busy/file"
expect2 "a non-empty --out" "not an empty folder" "$out/busy/slurm" sweep "$fig3" --submit slurm --out "$out/busy"
[ "$(ls "$out/busy")" = file ] || fail "a refused --out was changed"
[ ! -e "$FAKE_LOG/sbatch.args" ] || fail "sbatch was called for refused options"

# sbatch refuses the array: its reason, exit 2, nothing left.
fresh
export FAKE_REFUSE=array
expect2 "sbatch refuses the array" "Invalid account" "$out/o3" sweep "$fig3" --submit slurm --out "$out/o3"
grep -q "nothing was submitted" "$out/msg.txt" || fail "the refusal does not say nothing was submitted"
# sbatch refuses the report: the array is cancelled again.
fresh
FAKE_REFUSE=report
expect2 "sbatch refuses the report" "sbatch refused the report job" "$out/o4" sweep "$fig3" --submit slurm --out "$out/o4"
[ "$(cat "$FAKE_LOG/scancel.args")" = 41 ] || fail "the array was not cancelled after the report was refused"
unset FAKE_REFUSE

# Submitted: the commands, HIL = this hil, the job ids, where the report will be.
fresh
"$hil" sweep "$fig3" --submit slurm --out "$out/o5" --slurm-arg=--partition=batch > "$out/o5.txt" || fail "submit: exit $?"
o=$out/o5
hil_abs=$(realpath "$hil")
[ "$(sed -n 1p "$FAKE_LOG/sbatch.args")" = "--parsable --export=ALL $o/slurm/array.sbatch HIL=$hil_abs" ] ||
  fail "sbatch for the array: $(sed -n 1p "$FAKE_LOG/sbatch.args")"
[ "$(sed -n 2p "$FAKE_LOG/sbatch.args")" = "--parsable --export=ALL --dependency=afterany:41 $o/slurm/report.sbatch HIL=$hil_abs" ] ||
  fail "sbatch for the report: $(sed -n 2p "$FAKE_LOG/sbatch.args")"
grep -q "^  array job:  41 (3 tasks: $o/slurm/array.sbatch)$" "$out/o5.txt" || fail "no array job line: $(cat "$out/o5.txt")"
grep -q "^  report job: 42 (--dependency=afterany:41: $o/slurm/report.sbatch)$" "$out/o5.txt" || fail "no report job line"
grep -q "^  report:     $o/report/" "$out/o5.txt" || fail "no report line"
grep -q '^#SBATCH --partition=batch$' "$o/slurm/array.sbatch" || fail "--slurm-arg is not in the array script"
grep -q '^#SBATCH --partition=batch$' "$o/slurm/report.sbatch" || fail "--slurm-arg is not in the report script"
[ -s "$o/shards/sweep.json" ] && [ -s "$o/input/fig3_stiffness_ratio.yaml" ] && [ -s "$o/input/fig8_wall_contact.yaml" ] ||
  fail "the output folder lacks the sweep's files: $(find "$o")"
# HIL from the environment, and --shards.
fresh
HIL=/opt/hil/bin/hil "$hil" sweep "$fig3" --submit slurm --shards 2 --out "$out/o6" > "$out/o6.txt" || fail "submit with HIL"
grep -q "HIL=/opt/hil/bin/hil$" "$FAKE_LOG/sbatch.args" || fail "HIL was not passed on: $(cat "$FAKE_LOG/sbatch.args")"
grep -q '^#SBATCH --array=0-1$' "$out/o6/slurm/array.sbatch" || fail "--shards 2 is not --array=0-1"
grep -q -- '--shard "$shard/2"' "$out/o6/slurm/array.sbatch" || fail "--shards 2: the script's shard count"

# A relative HIL with a folder in it is made absolute (the jobs run in another folder).
fresh
(cd "$out" && HIL=bin/hil-1.2 "$hil" sweep "$fig3" --submit slurm --out "$out/o11" > "$out/o11.txt") || fail "submit with a relative HIL"
grep -q "HIL=$out/bin/hil-1.2$" "$FAKE_LOG/sbatch.args" || fail "a relative HIL: $(cat "$FAKE_LOG/sbatch.args")"

# --wait: the report job's end decides the exit status.
fresh
printf '41_[0-2] PENDING 0 None\n42 PENDING 0 Dependency\n' > "$FAKE_LOG/squeue.1"
printf '41_0 COMPLETED 0 None\n41_1 RUNNING 0 None\n41_2 PENDING 0 Resources\n42 PENDING 0 Dependency\n' > "$FAKE_LOG/squeue.2"
printf '41_0 COMPLETED 0 None\n41_1 COMPLETED 0 None\n41_2 COMPLETED 0 None\n42 COMPLETED 0 None\n' > "$FAKE_LOG/squeue.3"
"$hil" sweep "$fig3" --submit slurm --out "$out/o7" --wait > "$out/o7.txt" 2> "$out/o7.err"; rc=$?
[ $rc -eq 0 ] || fail "--wait with a completed report: exit $rc: $(cat "$out/o7.txt" "$out/o7.err")"
grep -q 'shards 3 pending, 0 running, 0 done, 0 failed; report PENDING (Dependency)' "$out/o7.err" || fail "progress: $(cat "$out/o7.err")"
grep -q 'shards 1 pending, 1 running, 1 done, 0 failed; report PENDING (Dependency)' "$out/o7.err" || fail "progress: $(cat "$out/o7.err")"
grep -q '^PASS  fake report$' "$out/o7.txt" || fail "--wait does not print the report's log"
grep -q "^hil sweep: report job 42 COMPLETED (exit 0): $out/o7/report/$" "$out/o7.txt" || fail "no final line: $(cat "$out/o7.txt")"
grep -q -- "-j 41,42" "$FAKE_LOG/squeue.args" || fail "squeue was not asked about both jobs: $(cat "$FAKE_LOG/squeue.args")"
fresh
printf '41_0 COMPLETED 0 None\n41_1 CANCELLED 36608 None\n41_2 FAILED 256 None\n42 FAILED 256 None\n' > "$FAKE_LOG/squeue.1"
"$hil" sweep "$fig3" --submit slurm --out "$out/o8" --wait > "$out/o8.txt" 2> "$out/o8.err"; rc=$?
[ $rc -eq 1 ] || fail "--wait with a failed report: exit $rc, not 1"
grep -q "^hil sweep: report job 42 FAILED (exit 1)" "$out/o8.txt" || fail "no final line: $(cat "$out/o8.txt")"
grep -q "2 of 3 shards did not complete" "$out/o8.txt" || fail "the failed shards are not counted: $(cat "$out/o8.txt")"
# The report job cancelled before it ran: squeue forgets it; exit 1.
fresh
printf '41_[0-2] PENDING 0 None\n42 PENDING 0 Dependency\n' > "$FAKE_LOG/squeue.1"
printf '41_0 RUNNING 0 None\n41_[1-2] PENDING 0 None\n' > "$FAKE_LOG/squeue.2"
"$hil" sweep "$fig3" --submit slurm --out "$out/o9" --wait > "$out/o9.txt" 2> "$out/o9.err"; rc=$?
[ $rc -eq 1 ] || fail "--wait with a cancelled report: exit $rc, not 1"
grep -q "^hil sweep: report job 42 CANCELLED" "$out/o9.txt" || fail "no final line: $(cat "$out/o9.txt")"

# --scripts-only: no sbatch needed.
env PATH="$out/empty" "$hil" sweep "$fig3" --submit slurm --scripts-only --out "$out/o10" > "$out/o10.txt" || fail "--scripts-only: exit $?"
grep -q "jid=\$(sbatch --parsable $out/o10/slurm/array.sbatch)" "$out/o10.txt" || fail "--scripts-only: $(cat "$out/o10.txt")"
[ -x "$out/o10/slurm/array.sbatch" ] && [ -x "$out/o10/slurm/report.sbatch" ] || fail "--scripts-only: no scripts"
echo "ok"
