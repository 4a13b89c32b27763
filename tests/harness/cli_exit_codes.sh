#!/bin/sh
# cli_exit_codes.sh HIL HIL_PLANT HIL_CONTROLLER: the exit-code convention on every verb and binary:
# --help exits 0 and prints a usage; an unknown option exits 2 with a message on stderr (never a
# CLI11 code such as 105 or 109), naming the option; a mistyped verb exits 2 with "did you mean".
hil=$1 plant=$2 controller=$3
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
verbs=$("$hil" --help | awk '/^verbs:/ { on = 1; next } on && NF { print $1 } on && !NF { exit }')
[ -n "$verbs" ] || bad "hil --help lists no verbs"
n=0
for v in $verbs; do
  n=$((n + 1))
  out=$("$hil" "$v" --help 2>&1); rc=$?
  [ $rc -eq 0 ] || bad "hil $v --help exited $rc"
  echo "$out" | grep -qi "usage\|options" || bad "hil $v --help printed no usage"
  err=$("$hil" "$v" --no-such-option 2>&1 >/dev/null); rc=$?
  [ $rc -eq 2 ] || bad "hil $v --no-such-option exited $rc (want 2)"
  [ -n "$err" ] || bad "hil $v --no-such-option: nothing on stderr"
done
# With its required arguments given, the unknown option itself is named.
err=$("$hil" decode some.log --no-such-option 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] || bad "hil decode some.log --no-such-option exited $rc"
echo "$err" | grep -q -- "--no-such-option" || bad "hil decode some.log --no-such-option: stderr does not name it: $err"
for b in "$plant" "$controller"; do
  "$b" --help >/dev/null 2>&1; rc=$?
  [ $rc -eq 0 ] || bad "$(basename "$b") --help exited $rc"
  "$b" --no-such-option >/dev/null 2>&1; rc=$?
  [ $rc -eq 2 ] || bad "$(basename "$b") --no-such-option exited $rc (want 2)"
done
err=$("$hil" rnu 2>&1); rc=$?
[ $rc -eq 2 ] || bad "hil rnu exited $rc"
echo "$err" | grep -q "did you mean 'run'" || bad "hil rnu: no 'did you mean': $err"
"$hil" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || bad "hil with no verb exited $rc"
[ $fails -eq 0 ] || exit 1
echo "ok: $n verbs and 2 binaries follow the exit-code convention"
