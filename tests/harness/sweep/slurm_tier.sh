#!/bin/bash
# slurm_tier.sh HIL SWEEP_TESTS_DIR OUT LOCAL_FIG3 LOCAL_FIG4: the sweeps on a real one-node Slurm
# cluster, brought up here in a scratch folder (munged, slurmctld, slurmd; no systemd), used as
# docs/sweeps.md says:
#   1. fig3 with `hil sweep --submit slurm --wait`: the job array of shards, the report job after it
#      (afterany); the merged report equals the local `hil sweep` of the same file (LOCAL_FIG3, the
#      folder of harness.sweep.fig3_stiffness_ratio): runs.csv, junit.xml, checks.csv byte for byte;
#   2. fig4 with `--scripts-only`, the scripts copied to another folder and submitted from there by
#      hand (sbatch --parsable, then sbatch --dependency=afterany:$jid), hil found on PATH; the same
#      comparison with LOCAL_FIG4; the scripts name no path but the output folder (and /bin/sh);
#   3. slurm_faults.yaml (4 shards, submitted held): shard 1 fails before hil starts, shard 2 is
#      cancelled while it runs, shard 3 before it starts: the report fails and shows those runs as
#      missing or failed, never as passed, and `--wait` exits 1;
#   4. sbatch refusing (an unknown partition): exit 2, nothing left behind.
# Every daemon started here is stopped on every exit path (trap), by its pid file.
# Exit 0 passed, 1 failed, 77 skipped (no Slurm or munge, not root and no sudo) with the reason;
# under HIL_CI=1 a skip is a failure.
set -u
hil=$(realpath "$1") here=$(cd "$2" && pwd) out=$(realpath -m "$3") local3=$4 local4=$5
t0=$(date +%s)

skip() {
  echo "SKIPPED: $*"
  if [ "${HIL_CI:-}" = 1 ]; then
    echo "HIL_CI=1: a skipped Slurm tier is a failure"
    exit 1
  fi
  exit 77
}
for t in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$t" > /dev/null || skip "$t not found (Debian packages slurm-wlm and munge; ./hil deps installs them)"
done
id munge > /dev/null 2>&1 || skip "no munge user (is the munge package installed?)"
if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
  as_munge() { runuser -u munge -- "$@"; }
elif command -v sudo > /dev/null && sudo -n true 2> /dev/null; then
  SUDO=(sudo -n)
  as_munge() { sudo -n -u munge -- "$@"; }
else
  skip "the Slurm daemons need root: not root, and no sudo without a password"
fi

S=$(mktemp -d /tmp/hil-slurm.XXXXXX) || exit 1
chmod 755 "$S"
mkdir -p "$S/munge" "$S/state" "$S/spool" "$S/log"
export SLURM_CONF=$S/slurm.conf

stop_pid_file() {  # stop_pid_file FILE: SIGTERM, then SIGKILL after 10 s; only the process it names
  local f=$1 pid i
  [ -s "$f" ] || return 0
  pid=$(cat "$f")
  "${SUDO[@]}" kill "$pid" 2> /dev/null || return 0
  for i in $(seq 100); do
    "${SUDO[@]}" kill -0 "$pid" 2> /dev/null || return 0
    sleep 0.1
  done
  "${SUDO[@]}" kill -9 "$pid" 2> /dev/null
}
waiter=
# Every wait below ends by this deadline, under ctest's TIMEOUT (900 s), whose kill could not be
# trapped (the daemons would outlive it).
deadline=$((t0 + 780))
left() {
  local l=$((deadline - $(date +%s)))
  [ $l -gt 0 ] && echo $l || echo 1
}
cleanup() {
  local rc=$? i
  [ -n "$waiter" ] && kill "$waiter" 2> /dev/null
  if [ -s "$S/slurmctld.pid" ]; then
    # Jobs first (their slurmstepd outlive slurmd), then the daemons.
    scancel --user="$(id -un)" 2> /dev/null
    for i in $(seq 100); do
      [ -z "$(squeue -h -t RUNNING,COMPLETING,CONFIGURING -o %i 2> /dev/null)" ] && break
      sleep 0.1
    done
  fi
  stop_pid_file "$S/slurmd.pid"
  stop_pid_file "$S/slurmctld.pid"
  stop_pid_file "$S/munge/munged.pid"
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    mkdir -p "$out/cluster-logs"
    cp "$S"/log/*.log "$S"/munge/munged.log "$out/cluster-logs/" 2> /dev/null
    echo "the cluster's logs: $out/cluster-logs/"
    tail -n 15 "$S"/log/*.log 2> /dev/null
  fi
  "${SUDO[@]}" rm -rf "$S"
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM
fail() {
  echo "FAIL: $*"
  exit 1
}

# --- the cluster ---------------------------------------------------------------------------------
"${SUDO[@]}" chown munge:munge "$S/munge"
as_munge mungekey -c -k "$S/munge/munge.key" || fail "mungekey -c"
as_munge munged --key-file="$S/munge/munge.key" --socket="$S/munge/munge.socket" \
  --pid-file="$S/munge/munged.pid" --log-file="$S/munge/munged.log" --seed-file="$S/munge/munged.seed" ||
  fail "munged did not start: $(tail -n 3 "$S/munge/munged.log")"

free_port() {  # a TCP port nothing listens on (loopback), in 20000-59999
  local p i
  for i in $(seq 200); do
    p=$((20000 + RANDOM % 40000))
    (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null || { echo $p; return 0; }
  done
  return 1
}
ctl_port=$(free_port) || fail "no free port"
node_port=$(free_port) || fail "no free port"
[ "$ctl_port" != "$node_port" ] || node_port=$((ctl_port + 1))
host=$(hostname -s)
cat > "$S/slurm.conf" << CONF
ClusterName=hiltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$S/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=5
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=hil Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
"${SUDO[@]}" env SLURM_CONF="$SLURM_CONF" slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
"${SUDO[@]}" env SLURM_CONF="$SLURM_CONF" slurmd -f "$SLURM_CONF" -N "$host" || fail "slurmd did not start"
for i in $(seq 300); do
  [ "$(sinfo -h -o %T 2> /dev/null)" = idle ] && break
  sleep 0.1
done
[ "$(sinfo -h -o %T)" = idle ] || fail "the node is not idle: $(sinfo 2>&1)"
echo "cluster up in $(($(date +%s) - t0)) s: $(sinfo -h -o 'partition %P, node %N, %c CPUs, %T')"

# wait_job ID SECONDS: until squeue lists the job in a final state; prints that state.
wait_job() {
  local id=$1 n=$(($2 * 10)) st i
  for i in $(seq $n); do
    [ "$(date +%s)" -lt $deadline ] || break
    st=$(squeue -h --states=all -j "$id" -o %T 2> /dev/null)
    case "$st" in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) echo "$st"; return 0 ;; esac
    sleep 0.1
  done
  echo "still ${st:-unknown} after $2 s"
  return 1
}
same_report() {  # same_report LOCAL_SWEEP_FOLDER SLURM_REPORT
  local f
  for f in runs.csv junit.xml checks.csv; do
    [ -s "$1/summary/$f" ] || fail "no $1/summary/$f (the local sweep)"
    cmp "$1/summary/$f" "$2/$f" || fail "$2/$f differs from the local sweep's $1/summary/$f"
  done
}
no_foreign_paths() {  # no_foreign_paths OUT SCRIPT...: no absolute path but OUT's and /bin/sh
  local o=$1 f p
  shift
  for f in "$@"; do
    p=$(sed "s|$o||g" "$f" | grep -oE "(^|[[:space:]=\"'])/[A-Za-z0-9_./-]*" | sed -E "s|^[[:space:]=\"']||" |
      grep -vx '/bin/sh' | grep -vE '^/(slurm|shards|input|report)(/|$)')
    [ -z "$p" ] || fail "$f names paths of this machine besides its output folder: $p"
  done
}

rm -rf "$out"
mkdir -p "$out/bin"

# --- 1. fig3: hil sweep --submit slurm --wait ------------------------------------------------------
t=$(date +%s)
timeout "$(left)" "$hil" sweep "$here/../../../scenarios/fig3_stiffness_ratio.yaml" --submit slurm --out "$out/fig3" --wait \
  > "$out/fig3.txt" 2> "$out/fig3.err"
rc=$?
cat "$out/fig3.txt"
[ $rc -eq 0 ] || fail "fig3 on Slurm: exit $rc: $(cat "$out/fig3.err")"
grep -qE '^  array job:  [0-9]+ \(3 tasks' "$out/fig3.txt" || fail "fig3: no array job line"
grep -qE '^  report job: [0-9]+ \(--dependency=afterany:[0-9]+' "$out/fig3.txt" || fail "fig3: no report job line"
grep -qE '^hil sweep: report job [0-9]+ COMPLETED \(exit 0\)' "$out/fig3.txt" || fail "fig3: no final line"
grep -qE 'fig3_stiffness_ratio on Slurm: shards [0-9]+ pending' "$out/fig3.err" || fail "fig3: no progress line"
same_report "$local3" "$out/fig3/report"
no_foreign_paths "$out/fig3" "$out/fig3/slurm/array.sbatch" "$out/fig3/slurm/report.sbatch"
echo "ok: fig3 on Slurm ($(($(date +%s) - t)) s): the merged report equals the local sweep's"

# --- 2. fig4: the scripts copied elsewhere and submitted by hand, hil on PATH ------------------------
t=$(date +%s)
"$hil" sweep "$here/../../../scenarios/fig4_mass_ratio.yaml" --submit slurm --scripts-only --out "$out/fig4" \
  > "$out/fig4.txt" || fail "fig4 --scripts-only: exit $?"
grep -qF "jid=\$(sbatch --parsable $out/fig4/slurm/array.sbatch)" "$out/fig4.txt" || fail "fig4: no sbatch line"
ln -s "$hil" "$out/bin/hil"
mkdir -p "$out/login"
cp "$out/fig4/slurm/array.sbatch" "$out/fig4/slurm/report.sbatch" "$out/login/"
no_foreign_paths "$out/fig4" "$out/login/array.sbatch" "$out/login/report.sbatch"
(
  cd "$out/login" || exit 1
  unset HIL
  export PATH="$out/bin:$PATH"
  jid=$(sbatch --parsable array.sbatch) || exit 1
  rid=$(sbatch --parsable --dependency=afterany:"$jid" report.sbatch) || exit 1
  echo "$jid $rid"
) > "$out/fig4.ids" || fail "fig4: sbatch by hand failed"
read -r jid4 rid4 < "$out/fig4.ids"
st=$(wait_job "$rid4" "$(left)") || fail "fig4's report job $rid4: $st"
[ "$st" = COMPLETED ] || fail "fig4's report job $rid4 ended $st: $(cat "$out/fig4/slurm/report.log")"
same_report "$local4" "$out/fig4/report"
echo "ok: fig4 on Slurm ($(($(date +%s) - t)) s, jobs $jid4 and $rid4): the merged report equals the local sweep's"

# --- 3. shards that fail or are cancelled ------------------------------------------------------------
t=$(date +%s)
{
  echo '#!/bin/sh'
  echo '# Shard 1 runs on a node without hil.'
  echo 'if [ "${SLURM_ARRAY_TASK_ID:-}" = 1 ]; then echo "hil-flaky: hil: not found" >&2; exit 127; fi'
  echo "exec '$hil' \"\$@\""
} > "$out/bin/hil-flaky"
chmod +x "$out/bin/hil-flaky"
faults=$out/faults
HIL=$out/bin/hil-flaky timeout "$(left)" "$hil" sweep "$here/slurm_faults.yaml" --submit slurm --shards 4 --slurm-arg=--hold \
  --out "$faults" --wait > "$out/faults.txt" 2> "$out/faults.err" &
waiter=$!
for i in $(seq 300); do
  grep -q '^  report job:' "$out/faults.txt" 2> /dev/null && break
  kill -0 $waiter 2> /dev/null || break
  sleep 0.1
done
aid=$(sed -nE 's/^  array job:  ([0-9]+) .*/\1/p' "$out/faults.txt")
rid=$(sed -nE 's/^  report job: ([0-9]+) .*/\1/p' "$out/faults.txt")
[ -n "$aid" ] && [ -n "$rid" ] || fail "slurm_faults: not submitted: $(cat "$out/faults.txt" "$out/faults.err")"
grep -q '^#SBATCH --hold$' "$faults/slurm/array.sbatch" || fail "--slurm-arg=--hold is not in the array script"
scancel "${aid}_3" || fail "scancel ${aid}_3"
scontrol release "$aid" || fail "scontrol release $aid"
scontrol release "$rid" || fail "scontrol release $rid"
started=$faults/shards/2/0002-dur600-seed1/sweep_run.json
for i in $(seq 1200); do  # shard 2 has started its 600 s run: cancel it
  [ -e "$started" ] && break
  sleep 0.1
done
[ -e "$started" ] || fail "shard 2 did not start: $(squeue -r --states=all -j "$aid")"
scancel "${aid}_2" || fail "scancel ${aid}_2"
wait $waiter
rc=$?
waiter=
cat "$out/faults.txt"
[ $rc -eq 1 ] || fail "slurm_faults --wait: exit $rc, not 1: $(tail -n 5 "$out/faults.err")"
grep -qE "^hil sweep: report job $rid FAILED \(exit 1\)" "$out/faults.txt" || fail "slurm_faults: the report did not fail"
grep -q "3 of 4 shards did not complete" "$out/faults.txt" || fail "slurm_faults: the failed shards are not counted"
csv=$faults/report/runs.csv
grep -q '^0000-dur6-seed1,slurm_faults,hover,1,6,true,completed,' "$csv" || fail "run 0000 did not pass: $(cat "$csv")"
for id in 0001-dur6-seed2 0002-dur600-seed1 0003-dur600-seed2; do
  if grep -q "^$id,.*,true," "$csv"; then fail "run $id of a failed or cancelled shard passes: $(grep "^$id," "$csv")"; fi
done
if grep -q '^0001-dur6-seed2,' "$csv"; then fail "run 0001 of a shard that never ran has a row: $(grep '^0001' "$csv")"; fi
grep -qE 'missing: 0001-dur6-seed2, (0002-dur600-seed1, )?0003-dur600-seed2' "$faults/report/junit.xml" ||
  fail "the missing runs are not named: $(grep -o 'missing: [^"<]*' "$faults/report/junit.xml")"
grep -q '^FAIL ' "$faults/slurm/report.log" || fail "hil report's summary does not say FAIL: $(tail -n 3 "$faults/slurm/report.log")"
grep -q 'hil-flaky: hil: not found' "$faults/slurm/shard-1.log" || fail "shard 1's log lacks its error"
grep -q 'CANCELLED' "$faults/slurm/shard-2.log" || fail "shard 2's log does not say it was cancelled"
echo "ok: failed and cancelled shards show as missing or failed runs ($(($(date +%s) - t)) s): $(grep '^FAIL ' "$faults/slurm/report.log")"

# --- 4. sbatch refuses -------------------------------------------------------------------------------
"$hil" sweep "$here/../../../scenarios/fig3_stiffness_ratio.yaml" --submit slurm --slurm-arg=--partition=nosuch \
  --out "$out/refused" > "$out/refused.txt" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "an unknown partition: exit $rc, not 2"
grep -q "sbatch refused the job array" "$out/refused.txt" || fail "no clear error: $(cat "$out/refused.txt")"
grep -qi "partition" "$out/refused.txt" || fail "sbatch's reason is not shown: $(cat "$out/refused.txt")"
[ ! -e "$out/refused" ] || fail "a refused submission left $out/refused"
echo "ok: sbatch's refusal is exit 2: $(cat "$out/refused.txt")"

echo "ok: the Slurm tier passed in $(($(date +%s) - t0)) s"
