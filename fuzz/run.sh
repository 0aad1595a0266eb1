#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build for a bounded time, one after the other, and
# prints how many inputs each executed.
#
#   fuzz/run.sh [BUILD_DIR]        BUILD_DIR defaults to build/fuzz (the "fuzz" preset)
#   FUZZ_SECONDS=N                 seconds per fuzzer (default 60)
#   FUZZ_MAX_LEN=BYTES             largest input (default: libFuzzer's guess from the corpus)
#
# Fuzzer fuzz_NAME starts from the seed corpus fuzz/corpus/NAME/ (only read) and from what its
# earlier runs kept in BUILD_DIR/fuzz-corpus/NAME/, with the dictionary fuzz/NAME.dict if there
# is one; a crash, sanitizer report or broken contract is written to BUILD_DIR/fuzz-findings/NAME/
# and makes the script fail.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/fuzz}
seconds=${FUZZ_SECONDS:-60}
max_len=${FUZZ_MAX_LEN:-}

fuzzers=()
for candidate in "$build"/fuzz/fuzz_*; do
  [[ -f $candidate && -x $candidate ]] && fuzzers+=("$candidate")
done
if [[ ${#fuzzers[@]} -eq 0 ]]; then
  echo "fuzz/run.sh: no fuzzers in $build/fuzz (cmake --preset fuzz && cmake --build --preset fuzz)" >&2
  exit 1
fi

failed=0
for fuzzer in "${fuzzers[@]}"; do
  name=${fuzzer##*/fuzz_}
  seeds=fuzz/corpus/$name
  kept=$build/fuzz-corpus/$name
  findings=$build/fuzz-findings/$name
  log=$build/fuzz-logs/$name.log
  mkdir -p "$kept" "$findings" "$(dirname "$log")"
  [[ -d $seeds ]] || seeds=
  dictionary=fuzz/$name.dict
  [[ -f $dictionary ]] || dictionary=
  # -timeout: an input that takes 10 s is a finding (a hang), as is one over 2 GB of memory.
  started=$SECONDS
  if "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 ${max_len:+-max_len="$max_len"} \
      -print_final_stats=1 -artifact_prefix="$findings/" ${dictionary:+-dict="$dictionary"} \
      "$kept" ${seeds:+"$seeds"} >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    failed=1
  fi
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  echo "fuzz_$name: ${executions:-?} executions in $((SECONDS - started)) s, $result (log: $log)"
  if [[ $result == FAILED ]]; then
    grep -E 'finding|ERROR|SUMMARY|Test unit written' "$log" >&2 || tail -n 20 "$log" >&2
  fi
done
exit "$failed"
