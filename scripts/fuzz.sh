#!/usr/bin/env bash
# Builds the libFuzzer targets (configure preset `fuzz`: clang 14, ASan + UBSan, see
# docs/fuzzing.md) and runs each one for a bounded time on a copy of its seed corpus
# (tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/, copied into
# build/fuzz/run/<target>/: the repository is never written to).
#
# Usage: scripts/fuzz.sh [seconds-per-target] [target ...]
#   seconds-per-target  default 30; targets default to all: candump n2k_decode fast_packet
#                       board mission scenario
# Exit 0 when every target ran its time without a finding; 1 when the build failed or a
# target crashed, broke a check, leaked, hung (-timeout) or grew past -rss_limit_mb. The
# input that did it is in build/fuzz/run/<target>/findings/; the line to replay it is
# printed (commit it under tests/fuzz/regressions/<target>/ with the fix).
# Runs are reproducible: fixed -seed, one job, one process per target; JOBS (default: the
# number of cores) targets run at a time.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECS=${1:-30}
(($# > 0)) && shift
targets=("$@")
((${#targets[@]})) || targets=(candump n2k_decode fast_packet board mission scenario)
JOBS=${JOBS:-$(nproc)}
if ! [[ $SECS =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: seconds-per-target must be a positive integer, got '$SECS'" >&2
  exit 2
fi

# Longest input per target: a few frames' worth for the codecs, a large config file for
# the loaders (the shipped ones are under 4 kB).
declare -A MAX_LEN=([candump]=4096 [n2k_decode]=512 [fast_packet]=4096 [board]=16384
                    [mission]=16384 [scenario]=16384)

start=$(date +%s)
mkdir -p "$ROOT/build"
if ! cmake --preset fuzz >"$ROOT/build/fuzz.configure.log" 2>&1; then
  cat "$ROOT/build/fuzz.configure.log"
  echo "fuzz.sh: configure failed"
  exit 1
fi
# The progress lines of make and Ninja are left out; the status is the build's, not grep's.
cmake --build --preset fuzz -j "$JOBS" 2>&1 | grep -vE '^\[ *[0-9]+(%|/[0-9]+)\] (Building|Linking)'
if ((PIPESTATUS[0] != 0)); then
  echo "fuzz.sh: build failed"
  exit 1
fi
built=$(date +%s)
echo "fuzz.sh: built in $((built - start)) s; ${SECS} s per target"

# One target's run; its report goes to build/fuzz/run/<target>/report and the exit status
# to .../status, so that JOBS targets can run side by side (each is still one process with
# a fixed seed) and the reports are printed in the order of the targets.
run_target() {  # target
  local t=$1 bin=$ROOT/build/fuzz/tests/fuzz/usv_fuzz_$1 work=$ROOT/build/fuzz/run/$1
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/findings"
  {
    if ! cp -r "$ROOT/tests/fuzz/corpus/$t/." "$work/corpus/"; then
      echo "fuzz.sh: no seed corpus tests/fuzz/corpus/$t"; return 1
    fi
    [[ -d $ROOT/tests/fuzz/regressions/$t ]] && cp -r "$ROOT/tests/fuzz/regressions/$t/." "$work/corpus/"
    local seeds rc log execs cov finding
    seeds=$(ls "$work/corpus" | wc -l)
    (cd "$work" && "$bin" "$work/corpus" -max_total_time="$SECS" -seed=1 -jobs=1 -workers=1 \
       -rss_limit_mb=1024 -malloc_limit_mb=1024 -timeout=10 -max_len="${MAX_LEN[$t]}" \
       -artifact_prefix="$work/findings/" -print_final_stats=1 >"$work/fuzz.log" 2>&1)
    rc=$?
    # With -jobs the run's own output goes to fuzz-0.log.
    log=$work/fuzz-0.log
    [[ -f $log ]] || log=$work/fuzz.log
    execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)
    cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1)
    finding=$(ls "$work/findings" 2>/dev/null | head -1)
    if ((rc != 0)) || [[ -n $finding ]]; then
      echo "=== fuzz target $t: FINDING (exit $rc) ==="
      grep -E 'ERROR|SUMMARY|fuzz check failed|#[0-9]+ 0x' "$log" | head -40
      if [[ -n $finding ]]; then
        echo "input: $work/findings/$finding"
        echo "replay: $bin $work/findings/$finding"
      else
        tail -20 "$log"
      fi
      return 1
    fi
    echo "fuzz target $t: ok, ${execs:-?} runs, ${cov:-cov: ?}, $seeds seeds -> $(ls "$work/corpus" | wc -l) inputs"
  } >"$work.report" 2>&1
}

failed=()
valid=()
for t in "${targets[@]}"; do
  if [[ ! -x $ROOT/build/fuzz/tests/fuzz/usv_fuzz_$t || -z ${MAX_LEN[$t]:-} ]]; then
    echo "fuzz.sh: unknown target $t"; failed+=("$t")
  else
    valid+=("$t")
  fi
done
mkdir -p "$ROOT/build/fuzz/run"
running=0
for t in "${valid[@]}"; do
  if ((running >= JOBS)); then wait -n; running=$((running - 1)); fi
  (run_target "$t"; echo $? >"$ROOT/build/fuzz/run/$t.status") &
  running=$((running + 1))
done
wait
for t in "${valid[@]}"; do
  cat "$ROOT/build/fuzz/run/$t.report"
  [[ $(cat "$ROOT/build/fuzz/run/$t.status" 2>/dev/null) == 0 ]] || failed+=("$t")
done

end=$(date +%s)
echo "fuzz.sh: $((end - start)) s in all (build $((built - start)) s, runs $((end - built)) s)"
if ((${#failed[@]})); then
  echo "fuzz.sh: findings in: ${failed[*]}"
  exit 1
fi
echo "fuzz.sh: no finding"
