#!/bin/sh
# check_broken.sh HIL FILE SCRATCH: a broken scenario must be refused by `hil check` and `hil run`
# with exit 2 and the message its first line announces ("# error: TEXT"), and `hil run` must start
# nothing (no run folder is created).
hil=$1 file=$2 scratch=$3
expect=$(head -n 1 "$file" | sed -n 's/^# error: //p')
[ -n "$expect" ] || { echo "no '# error:' line in $file"; exit 1; }
out=$("$hil" check "$file" 2>&1); rc=$?
[ $rc -eq 2 ] || { echo "hil check exited $rc, want 2: $out"; exit 1; }
case "$out" in *"$expect"*) ;; *) echo "hil check said: $out"; echo "want it to contain: $expect"; exit 1 ;; esac
rm -rf "$scratch"
out=$("$hil" run "$file" --out "$scratch" 2>&1); rc=$?
[ $rc -eq 2 ] || { echo "hil run exited $rc, want 2: $out"; exit 1; }
case "$out" in *"$expect"*) ;; *) echo "hil run said: $out"; exit 1 ;; esac
[ ! -e "$scratch" ] || { echo "hil run created $scratch for a broken scenario"; exit 1; }
echo "ok: $out"
