#!/usr/bin/env bash
# clang-tidy (the checks in .clang-tidy) over every project translation unit of a
# build's compile_commands.json, JOBS files at a time. Compiler warnings are the build's
# business (gcc, -Werror), so clang's own are silenced here (-w): only tidy checks count.
# Usage: scripts/tidy.sh [--record] [BUILD_DIR] [FILE-REGEX]
#   --record    after a clean run over the whole tree (no FILE-REGEX) of a commit whose
#               sources have no uncommitted change, write .ci/tidy-clean: the commit, the
#               clang-tidy version and each source's compile-command hash
#               (scripts/tidy-flags.py). CI's tidy then reads only what changed since
#               (scripts/test.sh, tidy_files); commit the file.
#   BUILD_DIR   default build/host-debug (configured with its preset when missing); a
#               tree with assertions on, so the assert expressions are checked too
#   FILE-REGEX  only the sources matching it (default: all of them)
# Prints each finding, then one summary line; exit 1 on any finding.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
RECORD=0
if [[ ${1:-} == --record ]]; then RECORD=1; shift; fi
BUILD=${1:-$ROOT/build/host-debug}
FILTER=${2:-}
if ((RECORD)); then
  [[ -z $FILTER ]] || { echo "tidy: --record reads the whole tree: no FILE-REGEX"; exit 2; }
  if [[ -n $(git status --porcelain -- control firmware hal sim_host tests .clang-tidy \
             scripts/tidy.sh scripts/tidy-flags.py CMakeLists.txt CMakePresets.json cmake) ]]; then
    echo "tidy: --record: uncommitted changes in the sources; commit them first"; exit 2
  fi
  # The commit read is the one checked out now: a commit made during the run (it takes
  # 15-40 minutes) must not be recorded as clean unread.
  HEAD_READ=$(git rev-parse HEAD)
fi
JOBS=${JOBS:-$(nproc)}
TIDY=${CLANG_TIDY:-clang-tidy-14}
command -v "$TIDY" >/dev/null || { echo "tidy: $TIDY not found (apt-get install clang-tidy)"; exit 1; }
if [[ ! -f $BUILD/compile_commands.json ]]; then
  [[ $BUILD == "$ROOT/build/host-debug" ]] || { echo "tidy: no $BUILD/compile_commands.json"; exit 1; }
  cmake --preset host-debug >/dev/null || exit 1
fi

# Project sources only (not googletest's, which a cross build compiles from /usr/src).
mapfile -t files < <(python3 - "$BUILD/compile_commands.json" "$ROOT" "$FILTER" <<'PY'
import json, os, re, sys
db, root, flt = json.load(open(sys.argv[1])), os.path.realpath(sys.argv[2]), sys.argv[3]
seen = set()
for e in db:
    f = os.path.realpath(os.path.join(e["directory"], e["file"]))
    rel = os.path.relpath(f, root)
    if rel.startswith("..") or rel.startswith("build/") or f in seen:
        continue
    if flt and not re.search(flt, rel):
        continue
    seen.add(f)
    print(f)
PY
)
if ((${#files[@]} == 0)); then
  # A caller that computed the list from a diff may find that none of its files is compiled
  # in this build (a fuzz-only source): nothing to read is then no error.
  [[ ${TIDY_ALLOW_EMPTY:-0} == 1 ]] && { echo "tidy: no source of this build matched: nothing to read"; exit 0; }
  echo "tidy: no source matched"; exit 1
fi

# One log per source under BUILD/tidy/ (kept: a CI log shows them), with the CPU time.
out=${TIDY_LOG_DIR:-$BUILD/tidy}
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
export TIDY BUILD out
printf '%s\n' "${files[@]}" | xargs -P "$JOBS" -I{} sh -c '
  log="$out/$(printf %s "{}" | sed "s|^$0/||" | tr / _).log"
  /usr/bin/time -f "%U" -o "$log.cpu" "$TIDY" -p "$BUILD" --quiet --extra-arg=-w "{}" >"$log" 2>&1 ||
    echo "{}" >>"$log.failed"' "$ROOT"
cat "$out"/*.log | grep -vE '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter=|^Error while processing ' || true
# A header included by several sources is reported once per source: count unique findings.
n=$(cat "$out"/*.log | grep -E '(warning|error): .*\[[a-z0-9.,-]+\]$' | sort -u | wc -l)
nfail=$(cat "$out"/*.failed 2>/dev/null | wc -l)
cpu=$(cat "$out"/*.cpu | awk '{s += $1} END {printf "%.0f", s}')
echo "tidy: ${#files[@]} files, $n distinct findings, $nfail files failing, $(( $(date +%s) - start )) s (${cpu} s CPU)"
((n == 0 && nfail == 0)) || exit 1
if ((RECORD)); then
  if [[ $(git rev-parse HEAD) != "$HEAD_READ" ]] || [[ -n $(git status --porcelain -- control \
       firmware hal sim_host tests .clang-tidy scripts/tidy.sh scripts/tidy-flags.py \
       CMakeLists.txt CMakePresets.json cmake) ]]; then
    echo "tidy: --record: the tree changed during the run (read ${HEAD_READ:0:12}): nothing recorded"
    exit 1
  fi
  {
    echo "$HEAD_READ"
    echo "# The commit, clang-tidy's version and each translation unit's compile-command hash"
    echo "# (scripts/tidy-flags.py) of the last clean whole-tree run of clang-tidy, written by"
    echo "# scripts/tidy.sh --record. CI's tidy (scripts/test.sh, tidy_files) reads the sources"
    echo "# changed since this commit, the sources including a changed header and those whose"
    echo "# compile command changed; the whole tree when .clang-tidy, the tidy scripts or"
    echo "# clang-tidy's version changed, or when this commit is not in the clone's history."
    echo "version $("$TIDY" --version | sed -n 's/.*version \([0-9.]*\).*/\1/p' | head -1)"
    "$ROOT/scripts/tidy-flags.py" "$BUILD" "$ROOT"
  } >"$ROOT/.ci/tidy-clean.new" && mv "$ROOT/.ci/tidy-clean.new" "$ROOT/.ci/tidy-clean" \
    || { echo "tidy: could not write .ci/tidy-clean"; exit 1; }
  echo "tidy: recorded ${HEAD_READ:0:12} in .ci/tidy-clean: commit it"
fi
