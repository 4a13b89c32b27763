#!/bin/sh
# run_fuzzer.sh FUZZER SEED_CORPUS SCRATCH SECONDS [DICT]: runs a libFuzzer binary for SECONDS on a fresh
# copy of its seed corpus in SCRATCH (the checked-in corpus is never written); crash inputs go to
# SCRATCH/artifacts/. Exit code: the fuzzer's (0 = nothing found).
set -eu
fuzzer=$1
seeds=$2
scratch=$3
seconds=$4
dict=${5:-}
rm -rf "$scratch"
mkdir -p "$scratch/corpus" "$scratch/artifacts"
if [ -d "$seeds" ]; then
  cp -R "$seeds/." "$scratch/corpus/"
fi
exec "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  ${dict:+-dict="$dict"} -artifact_prefix="$scratch/artifacts/" "$scratch/corpus"
