#!/bin/sh
# check_explain.sh HIL REFERENCE_MD: hil check --explain KEY prints the entry docs/reference.md shows
# for a scenario key, a world key and a metric (exit 0: same range, default, unit), and refuses an
# unknown name with exit 2 and the closest name ("did you mean").
hil=$1 ref=$2
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
field() { echo "$1" | sed -n "s/^  $2: *//p"; }
for key in harness.stall_timeout_s buses.bitrate 'expect[].fault' physics.dt_us 'walls[].stiffness_N_per_m' \
           esc.battery.initial_soc contact_force failsafe_delay; do
  out=$("$hil" check --explain "$key" 2>&1); rc=$?
  [ $rc -eq 0 ] || { bad "--explain $key exited $rc: $out"; continue; }
  row=$(grep -F "| \`$key\` |" "$ref" | head -n 1)
  [ -n "$row" ] || { bad "$key has no row in $ref"; continue; }
  for f in range default unit meaning; do
    v=$(field "$out" "$f")
    [ -z "$v" ] && continue
    v=$(printf '%s' "$v" | sed 's/</\&lt;/g; s/>/\&gt;/g; s/|/\\|/g')
    case "$row" in *"| $v |"*) ;; *) bad "--explain $key: $f '$v' is not in its row: $row" ;; esac
  done
done
err=$("$hil" check --explain contact_forse 2>&1); rc=$?
[ $rc -eq 2 ] || bad "--explain contact_forse exited $rc"
echo "$err" | grep -q "did you mean 'contact_force'" || bad "--explain contact_forse: $err"
err=$("$hil" check --explain 'walls[].stifness_N_per_m' 2>&1); rc=$?
[ $rc -eq 2 ] || bad "--explain walls[].stifness_N_per_m exited $rc"
echo "$err" | grep -q "did you mean 'walls\[\].stiffness_N_per_m'" || bad "--explain stifness: $err"
"$hil" check >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || bad "hil check with neither FILE nor --explain exited $rc"
[ $fails -eq 0 ] || exit 1
echo "ok: --explain prints the reference entries"
