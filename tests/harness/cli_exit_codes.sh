#!/bin/sh
# cli_exit_codes.sh HIL HIL_PLANT HIL_CONTROLLER SCRATCH: the command-line conventions on every verb
# that `hil --help` lists and on both other binaries (docs/development.md, "Command-line
# conventions"):
#  - --help exits 0 and prints a usage; --version exits 0 and prints "NAME VERSION (commit C)" with
#    the same commit in all three binaries;
#  - no arguments, an unknown option, a bad value: exit 2 with one message on stderr that starts
#    with the program's name (never a CLI11 code such as 105 or 109); a mistyped option gets a
#    "did you mean"; a mistyped verb too;
#  - -q keeps errors only, -v adds debug messages, both together are bad usage.
hil=$1 plant=$2 controller=$3 scratch=$4
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
rm -rf "$scratch" && mkdir -p "$scratch" || exit 2
# expect RC PREFIX DESCRIPTION CMD...: CMD exits RC; when RC is 2 its stderr's first line starts
# with PREFIX (the program's name and a colon).
expect() {
  want=$1 prefix=$2 what=$3
  shift 3
  "$@" > "$scratch/out" 2> "$scratch/err"
  rc=$?
  [ $rc -eq "$want" ] || { bad "$what exited $rc (want $want): $(head -c 300 "$scratch/err")"; return; }
  if [ "$want" -eq 2 ]; then
    head -n 1 "$scratch/err" | grep -q "^$prefix: " || bad "$what: stderr does not start with '$prefix: ': $(head -n 2 "$scratch/err")"
  fi
}

# The version line: "hil 0.1.0 (commit 1a2b3c4d)" (or "(commit unknown)" in a build without git).
version_re='[0-9][0-9]*\.[0-9][0-9]*\.[0-9][0-9]* (commit \([0-9a-f]\{8\}\|unknown\))$'
commit_of() { sed -n 's/.*(commit \(.*\))$/\1/p'; }
v_hil=$("$hil" --version); rc=$?
[ $rc -eq 0 ] || bad "hil --version exited $rc"
echo "$v_hil" | grep -q "^hil $version_re" || bad "hil --version: '$v_hil'"
commit=$(echo "$v_hil" | commit_of)

verbs=$("$hil" --help | awk '/^verbs:/ { on = 1; next } on && NF { print $1 } on && !NF { exit }')
[ -n "$verbs" ] || bad "hil --help lists no verbs"
# A bad value for each verb (a flag out of range or not a number, or an input that is not there):
# a verb without an entry here fails the test, so that a new verb gets one.
bad_value() {
  case $1 in
    run) echo "$scratch/none.yaml --spin-us many" ;;
    check) echo "$scratch/none.yaml" ;;
    sweep) echo "$scratch/none.yaml --jobs 0" ;;
    report) echo "$scratch/no-such-folder" ;;
    bench1d) echo "--scheme euler" ;;
    decode) echo "$scratch/none.log" ;;
    bus-load) echo "--bitrate 5" ;;
    bench) echo "--runs 0" ;;
    gcs) echo "--bus simbus:none --node-id 500 arm" ;;
    preflight) echo "--bus simbus:none --timeout 0" ;;
    params) echo "--bus simbus:none --node 500 list" ;;
    judge) echo "$scratch/none.yaml $scratch/none.log --t0 soon" ;;
    *) return 1 ;;
  esac
}
n=0
for v in $verbs; do
  n=$((n + 1))
  out=$("$hil" "$v" --help 2>&1); rc=$?
  [ $rc -eq 0 ] || bad "hil $v --help exited $rc"
  echo "$out" | grep -qi "usage" || bad "hil $v --help printed no usage"
  for f in --version -q,--quiet -v,--verbose; do
    echo "$out" | grep -q -- "$f" || bad "hil $v --help does not list $f"
  done
  out=$("$hil" "$v" --version); rc=$?
  [ $rc -eq 0 ] || bad "hil $v --version exited $rc"
  [ "$out" = "hil $v ${v_hil#hil }" ] || bad "hil $v --version: '$out' (hil --version: '$v_hil')"
  expect 2 "hil $v" "hil $v --no-such-option" "$hil" "$v" --no-such-option
  grep -q -- "--no-such-option" "$scratch/err" || bad "hil $v --no-such-option: stderr does not name it"
  expect 2 "hil $v" "hil $v --verbos" "$hil" "$v" --verbos
  grep -q "did you mean '--verbose'" "$scratch/err" || bad "hil $v --verbos: no 'did you mean': $(cat "$scratch/err")"
  expect 2 "hil $v" "hil $v -q -v" "$hil" "$v" -q -v
  # No arguments: bad usage, except where no argument is needed (bus-load prints the default
  # schedule's load; bench and bench1d would run their benchmark with its defaults).
  case $v in
    bus-load) expect 0 "hil $v" "hil $v" "$hil" "$v" ;;
    bench | bench1d) ;;
    *) expect 2 "hil $v" "hil $v (no arguments)" "$hil" "$v" ;;
  esac
  if args=$(bad_value "$v"); then
    # shellcheck disable=SC2086 # the arguments are words
    expect 2 "hil $v" "hil $v $args" "$hil" "$v" $args
  else
    bad "no bad-value case for the verb '$v' in this test"
  fi
done
# With its required arguments given, the unknown option itself is named.
expect 2 "hil decode" "hil decode some.log --no-such-option" "$hil" decode some.log --no-such-option
grep -q -- "--no-such-option" "$scratch/err" || bad "hil decode some.log --no-such-option: stderr does not name it: $(cat "$scratch/err")"
expect 2 "hil run" "hil run x.yaml --sed 1" "$hil" run x.yaml --sed 1
grep -q "did you mean '--seed'" "$scratch/err" || bad "hil run --sed: no 'did you mean --seed': $(cat "$scratch/err")"
# Defaults shown in --help.
"$hil" run --help | grep -q -- "--pin TEXT=auto" || bad "hil run --help does not show --pin's default"
"$hil" bus-load --help | grep -q -- "--bitrate .*=1000000" || bad "hil bus-load --help does not show --bitrate's default"

# -q and -v: bus-load writes its table on stdout whatever the verbosity; -v adds the debug line
# naming the version on stderr; without -v, stderr stays empty.
"$hil" bus-load > "$scratch/plain.txt" 2> "$scratch/plain.err"
"$hil" bus-load -q > "$scratch/quiet.txt" 2> "$scratch/quiet.err"
"$hil" bus-load -v > "$scratch/verbose.txt" 2> "$scratch/verbose.err"
cmp -s "$scratch/plain.txt" "$scratch/quiet.txt" || bad "hil bus-load -q changed the result on stdout"
cmp -s "$scratch/plain.txt" "$scratch/verbose.txt" || bad "hil bus-load -v changed the result on stdout"
[ ! -s "$scratch/plain.err" ] || bad "hil bus-load wrote on stderr: $(cat "$scratch/plain.err")"
[ ! -s "$scratch/quiet.err" ] || bad "hil bus-load -q wrote on stderr: $(cat "$scratch/quiet.err")"
grep -q "^hil bus-load: debug: hil bus-load $version_re" "$scratch/verbose.err" ||
  bad "hil bus-load -v: no debug line: $(cat "$scratch/verbose.err")"

# hil-plant and hil-controller.
for b in "$plant" "$controller"; do
  name=$(basename "$b")
  "$b" --help > "$scratch/out" 2>&1; rc=$?
  [ $rc -eq 0 ] || bad "$name --help exited $rc"
  out=$("$b" --version); rc=$?
  [ $rc -eq 0 ] || bad "$name --version exited $rc"
  echo "$out" | grep -q "^$name $version_re" || bad "$name --version: '$out'"
  [ "$(echo "$out" | commit_of)" = "$commit" ] || bad "$name --version names another commit than hil: '$out' vs '$v_hil'"
  expect 2 "$name" "$name (no arguments)" "$b"
  expect 2 "$name" "$name --no-such-option" "$b" --no-such-option
  grep -q -- "--no-such-option" "$scratch/err" || bad "$name --no-such-option: stderr does not name it"
  expect 2 "$name" "$name --verbos" "$b" --verbos
  grep -q "did you mean '--verbose'" "$scratch/err" || bad "$name --verbos: no 'did you mean': $(cat "$scratch/err")"
  expect 2 "$name" "$name -q -v" "$b" -q -v
done
expect 2 hil-plant "hil-plant --controller-node 500" "$plant" --world "$scratch/none.yaml" --controller-node 500
expect 2 hil-controller "hil-controller --node-id 500" "$controller" --bus simbus:none --params p.yaml --node-id 500
# -v adds the version as a debug line; -q keeps the error.
expect 2 hil-plant "hil-plant -v" "$plant" -v --world "$scratch/none.yaml"
grep -q "^hil-plant: debug: hil-plant $version_re" "$scratch/err" || bad "hil-plant -v: no debug line: $(cat "$scratch/err")"
expect 2 hil-plant "hil-plant -q" "$plant" -q --world "$scratch/none.yaml"
grep -q "none.yaml" "$scratch/err" || bad "hil-plant -q: the error is gone: $(cat "$scratch/err")"
expect 2 hil-controller "hil-controller -v" "$controller" -v --bus simbus:none --node-id 10 --params "$scratch/none.yaml"
grep -q "^hil-controller: debug: hil-controller $version_re" "$scratch/err" ||
  bad "hil-controller -v: no debug line: $(cat "$scratch/err")"

expect 2 hil "hil rnu" "$hil" rnu
grep -q "did you mean 'run'" "$scratch/err" || bad "hil rnu: no 'did you mean': $(cat "$scratch/err")"
"$hil" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || bad "hil with no verb exited $rc"
[ $fails -eq 0 ] || exit 1
echo "ok: $n verbs and 2 binaries follow the command-line conventions ($v_hil)"
