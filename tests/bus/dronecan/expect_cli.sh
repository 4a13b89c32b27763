#!/bin/sh
# expect_cli.sh CODE REGEX CMD ARGS...: runs CMD, fails unless its exit code is CODE and its standard
# output matches the extended regular expression REGEX (grep -E).
code=$1
regex=$2
shift 2
out=$("$@")
rc=$?
printf '%s\n' "$out"
if [ "$rc" -ne "$code" ]; then
  echo "expect_cli: exit code $rc, expected $code" >&2
  exit 1
fi
if ! printf '%s\n' "$out" | grep -Eq -- "$regex"; then
  echo "expect_cli: output does not match: $regex" >&2
  exit 1
fi
