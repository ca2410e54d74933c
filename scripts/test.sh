#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls exactly this).
# Installs missing Debian packages, then for each build it configures, builds and runs:
#   host-release  the tests only the host's release build can run: the real-vcan ones
#                 (label vcan, through scripts/vcan-run: native vcan or a QEMU guest) and
#                 the bench smoke runs, including the tick's no-allocation check (label
#                 bench); it builds their executables only (target usv_release_stage).
#                 Every unit and closed-loop test runs in host-asan (sanitizers, the
#                 golden trajectories), the unit tests and the golden runs again at -O2
#                 on the board's build in aarch64, so a third build of them here would
#                 repeat work; `ctest --preset
#                 host-release` after a full build still runs them all
#   host-debug    static checks on the Debug configuration (assertions on): clang-tidy
#                 (scripts/tidy.sh, the checks in .clang-tidy) over the project's sources
#                 changed since the tree was last found clean (below), and the firmware's
#                 tick objects compiled without exceptions and RTTI
#                 (scripts/check-fw-objects.sh), and clang-format over every source
#                 (scripts/format-check.sh); no build: host-asan runs the tests with
#                 assertions on
#   host-asan     unit and closed-loop tests under AddressSanitizer + UBSan with
#                 assertions on (no NDEBUG), built -O1 -g1 (the level the ASan manual
#                 suggests; reports keep function and line), without the binaries only
#                 vcan tests or nobody (by-hand tools) run
#   host-float    control/ tests with float as the scalar type
#   aarch64       the SL-20Y cross build; its unit tests and the golden closed-loop runs
#                 (usv-sim built for them, against the hashes recorded on x86-64) under
#                 qemu-aarch64-static; the .deb (cpack) and Debian's checker on it
#                 (lintian: no error, no warning)
#   cortex-m4     control/ compiled for a bare-metal Cortex-M4F (size reported)
#   fuzz          the libFuzzer targets (preset fuzz, clang 14: candump line, every NMEA
#                 2000 decoder, fast-packet assembly, board, mission and scenario files),
#                 30 s each from the corpus in tests/fuzz/corpus (scripts/fuzz.sh)
# Usage: scripts/test.sh [stage ...]   (default: all stages)
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=${JOBS:-$(nproc)}
stages=("$@")
# clang-tidy in CI reads the project's translation units changed since the commit named in
# .ci/tidy-clean, where `scripts/tidy.sh --record` found the whole tree clean, every
# translation unit that includes a changed header (directly or through other headers) and
# every one whose compile command changed (see tidy_files). The whole tree costs about
# 1,900 s of tidy CPU, Eigen's and GoogleTest's templates in each file: sixteen minutes of
# the two cores, more than CI's budget leaves. The whole tree is read when that commit is not
# in this clone's history (a shallow clone), or when .clang-tidy, the tidy scripts or
# clang-tidy's version changed since. `scripts/tidy.sh` alone reads the whole tree, as does
# USV_TIDY_FILES=. here (a regex on the path; both must report nothing).
((${#stages[@]})) || stages=(host-release host-debug host-asan host-float aarch64 cortex-m4 fuzz)

"$ROOT/scripts/install-deps.sh" || { echo "test.sh: package installation failed"; exit 1; }

total_pass=0
total_fail=0
failed_stages=()
declare -A stage_secs

run_ctest_preset() {  # preset [extra ctest args]
  local preset=$1; shift
  local log="$ROOT/build/$preset/ctest.log"
  ctest --preset "$preset" -j "$JOBS" --timeout 900 "$@" 2>&1 | tee "$log"
  local rc=${PIPESTATUS[0]}
  local line p f
  line=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -1)
  if [[ -n $line ]]; then
    f=$(sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\1/' <<<"$line")
    p=$(( $(sed -E 's/.*out of ([0-9]+).*/\1/' <<<"$line") - f ))
    total_pass=$((total_pass + p)); total_fail=$((total_fail + f))
  elif ((rc != 0)); then
    total_fail=$((total_fail + 1))
  fi
  if grep -q "No tests were found" "$log"; then
    echo "test.sh: stage $preset ran no test"; return 1
  fi
  return "$rc"
}

build_preset() {  # preset [cmake --build args, e.g. --target T]
  local preset=$1; shift
  cmake --preset "$preset" >"$ROOT/build/$preset.configure.log" 2>&1 \
    || { cat "$ROOT/build/$preset.configure.log"; return 1; }
  cmake --build --preset "$preset" -j "$JOBS" "$@" 2>&1 | grep -vE '^\[ *[0-9]+(%|/[0-9]+)\] (Building|Linking)' ; return "${PIPESTATUS[0]}"
}

# The arm64 .deb of a finished aarch64 build, then lintian on it: any error or warning
# fails (informational tags are printed, not counted).
package_aarch64() {
  local dir=$ROOT/build/aarch64 deb
  rm -f "$dir"/usv-autopilot_*_arm64.deb
  (cd "$dir" && cpack -G DEB >"$dir/cpack.log" 2>&1) || { cat "$dir/cpack.log"; return 1; }
  deb=$(ls "$dir"/usv-autopilot_*_arm64.deb 2>/dev/null | head -1)
  [[ -n $deb ]] || { echo "test.sh: cpack made no usv-autopilot_*_arm64.deb"; return 1; }
  echo "test.sh: $(basename "$deb"), $(du -k "$deb" | cut -f1) kB; lintian:"
  lintian --info --fail-on error,warning "$deb"
}

# The sources tidy must read, as a regex on the path for scripts/tidy.sh (empty when nothing
# it checks changed since the clean run); needs host-debug configured (its compile commands).
tidy_files() {
  local record=$ROOT/.ci/tidy-clean base changed=() f h version
  base=$(sed -n '1s/^\([0-9a-f]\{40\}\)$/\1/p' "$record" 2>/dev/null)
  if [[ -z $base ]] || ! git -C "$ROOT" cat-file -e "$base^{commit}" 2>/dev/null; then
    echo "test.sh: no clean-tidy commit in this history: the whole tree is read" >&2
    echo '.'
    return
  fi
  version=$("${CLANG_TIDY:-clang-tidy-14}" --version | sed -n 's/.*version \([0-9.]*\).*/\1/p' | head -1)
  if ! grep -qx "version $version" "$record"; then
    echo "test.sh: .ci/tidy-clean was not recorded with clang-tidy $version: the whole tree is read" >&2
    echo '.'
    return
  fi
  if git -C "$ROOT" diff --name-only "$base" HEAD -- .clang-tidy scripts/tidy.sh \
       scripts/tidy-flags.py | grep -q .; then
    echo "test.sh: .clang-tidy or the tidy scripts changed since ${base:0:12}: the whole tree is read" >&2
    echo '.'
    return
  fi
  mapfile -t changed < <(git -C "$ROOT" diff --name-only "$base" HEAD -- control firmware hal \
                         sim_host tests | grep -E '\.(cpp|cc|hpp|h)$')
  # Headers are not compiled alone: the sources that include a changed one (directly or
  # through other headers; by file name, so a name used twice reads both) are read instead.
  local files=() queue=() seen=" " inc rel
  for f in "${changed[@]}"; do
    [[ -f $ROOT/$f ]] || continue
    if [[ $f == *.cpp || $f == *.cc ]]; then files+=("$f"); else queue+=("$f"); fi
  done
  while ((${#queue[@]})); do
    f=${queue[0]}
    queue=("${queue[@]:1}")
    [[ $seen == *" $f "* ]] && continue
    seen+="$f "
    h=$(basename "$f")
    while IFS= read -r inc; do
      rel=${inc#"$ROOT"/}
      if [[ $rel == *.cpp || $rel == *.cc ]]; then files+=("$rel"); else queue+=("$rel"); fi
    done < <(grep -rlE "#include \"([^\"]*/)?${h//./\\.}\"" "$ROOT/control" "$ROOT/firmware" \
               "$ROOT/hal" "$ROOT/sim_host" "$ROOT/tests" \
               --include='*.cpp' --include='*.cc' --include='*.hpp' --include='*.h')
  done
  # A compile command that changed (a define, an include path, a flag; a new source) can
  # change what tidy finds in a source that did not change.
  local flagged
  flagged=$(comm -23 <("$ROOT/scripts/tidy-flags.py" "$ROOT/build/host-debug" "$ROOT" | sort) \
                     <(grep -E '^[0-9a-f]{16} ' "$record" | sort) | awk '{print $2}')
  [[ -z $flagged ]] || mapfile -t -O "${#files[@]}" files <<<"$flagged"
  if ((${#files[@]} == 0)); then
    echo "test.sh: no source tidy checks changed since ${base:0:12}, where the whole tree was clean" >&2
    return 0
  fi
  local unique
  unique=$(printf '%s\n' "${files[@]}" | sort -u)
  echo "test.sh: tidy reads the $(wc -l <<<"$unique") sources changed since ${base:0:12}, including a changed header or compiled with a changed command" >&2
  sed 's/[.]/\\./g; s/.*/^&$/' <<<"$unique" | paste -sd'|'
}

mkdir -p "$ROOT/build"
for stage in "${stages[@]}"; do
  start=$(date +%s)
  echo "=== test.sh: stage $stage ==="
  ok=1
  case $stage in
    host-release)
      build_preset "$stage" --target usv_release_stage \
        && run_ctest_preset "$stage" -L '^(vcan|bench)$' || ok=0 ;;
    host-asan|host-float)
      build_preset "$stage" && run_ctest_preset "$stage" || ok=0 ;;
    aarch64)
      build_preset "$stage" && run_ctest_preset "$stage" && package_aarch64 || ok=0 ;;
    host-debug)
      cmake --preset host-debug >"$ROOT/build/host-debug.configure.log" 2>&1 \
        || { cat "$ROOT/build/host-debug.configure.log"; ok=0; }
      if ((ok)); then
        tidy_re=${USV_TIDY_FILES:-$(tidy_files)}
        if [[ $tidy_re == . && -z ${USV_TIDY_FILES:-} ]]; then
          # The whole tree: when it is clean, the record is written (.ci/tidy-clean in this
          # clone; committing it lets the next run read only what changes after it).
          "$ROOT/scripts/tidy.sh" --record "$ROOT/build/host-debug" || ok=0
        elif [[ -n $tidy_re ]]; then
          TIDY_ALLOW_EMPTY=1 "$ROOT/scripts/tidy.sh" "$ROOT/build/host-debug" "$tidy_re" || ok=0
        fi
        "$ROOT/scripts/check-fw-objects.sh" "$ROOT/build/host-debug" || ok=0
        "$ROOT/scripts/format-check.sh" || ok=0
      fi ;;
    cortex-m4)
      if [[ -x "$ROOT/scripts/build-cortex-m4.sh" ]]; then
        "$ROOT/scripts/build-cortex-m4.sh" || ok=0
      else
        echo "test.sh: scripts/build-cortex-m4.sh missing"; ok=0
      fi ;;
    fuzz)
      "$ROOT/scripts/fuzz.sh" 30 || ok=0 ;;
    *) echo "test.sh: unknown stage $stage"; ok=0 ;;
  esac
  stage_secs[$stage]=$(( $(date +%s) - start ))
  if ((ok)); then echo "=== stage $stage passed (${stage_secs[$stage]} s) ==="
  else echo "=== stage $stage FAILED (${stage_secs[$stage]} s) ==="; failed_stages+=("$stage"); fi
done

echo
echo "=== test.sh summary ==="
for stage in "${stages[@]}"; do echo "  $stage: ${stage_secs[$stage]} s"; done
if ((${#failed_stages[@]})); then
  echo "failed stages: ${failed_stages[*]}"
  ((total_fail > 0)) || total_fail=${#failed_stages[@]}
fi
echo "tests: $total_pass passed, $total_fail failed"
((${#failed_stages[@]} == 0))
