#!/usr/bin/env bash
# The firmware's tick code uses no exceptions and no RTTI, as scripts/build-cortex-m4.sh
# checks for control/. Every source of the firmware's library targets (usv_fw_core and
# usv_firmware, read from BUILD_DIR's compile_commands.json, so a new stage file is checked
# without editing this script) is compiled again with its own flags plus -fno-exceptions
# -fno-rtti: a try, throw, typeid or dynamic_cast fails the compile. Its object must then
# reference nothing that throws (the C++ runtime's throw and unwind entry points, the
# standard library's __throw_* helpers behind at(), std::string, std::vector growth...)
# and no type information.
# Not checked, because they never run inside the loop:
#   firmware/src/core/cli.cpp     command-line parsing at start-up
#   firmware/src/replay.cpp       offline replay of a candump log file (file I/O)
#   firmware/src/identify_log.cpp --identify: the offline model fit of a recorded log
# (the board and mission parsers are another target, usv_fw_config: start-up only). The
# --scan-bus listing (scan_*.cpp) is a by-hand tool but is checked all the same: it passes.
# Usage: scripts/check-fw-objects.sh [BUILD_DIR]   (default build/host-debug; configured
# with its preset when missing). Exit 0 when every object is clean.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${1:-$ROOT/build/host-debug}
JOBS=${JOBS:-$(nproc)}
NM=${NM:-nm}
if [[ ! -f $BUILD/compile_commands.json ]]; then
  [[ $BUILD == "$ROOT/build/host-debug" ]] || { echo "check-fw-objects: no $BUILD/compile_commands.json"; exit 1; }
  cmake --preset host-debug >/dev/null || exit 1
fi
OUT=$BUILD/fw-objects
rm -rf "$OUT"
mkdir -p "$OUT"

# One shell script per object: cd into the entry's directory, its command with the
# output redirected and the two flags added.
python3 - "$BUILD/compile_commands.json" "$ROOT" "$OUT" <<'PY' || exit 1
import json, os, re, shlex, sys
db, root, out = json.load(open(sys.argv[1])), os.path.realpath(sys.argv[2]), sys.argv[3]
targets = ("usv_fw_core", "usv_firmware")
skip = {"firmware/src/core/cli.cpp", "firmware/src/replay.cpp",
        "firmware/src/identify_log.cpp"}
n = 0
for e in db:
    args = e.get("arguments") or shlex.split(e["command"])
    obj = args[args.index("-o") + 1] if "-o" in args else ""
    if not any(f"CMakeFiles/{t}.dir/" in obj for t in targets):
        continue
    rel = os.path.relpath(os.path.realpath(os.path.join(e["directory"], e["file"])), root)
    if rel in skip:
        continue
    i = args.index("-o")
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", rel)
    args = args[:i + 1] + [os.path.join(out, name[:-4] + ".o")] + args[i + 2:]
    args += ["-fno-exceptions", "-fno-rtti", "-g0"]
    with open(os.path.join(out, name + ".sh"), "w") as f:
        f.write(f"cd {shlex.quote(e['directory'])} && {shlex.join(args)}\n")
    n += 1
if n == 0:
    sys.exit("check-fw-objects: no source of " + " or ".join(targets) + " in the compile database")
PY
ls "$OUT"/*.sh | xargs -P "$JOBS" -I{} sh -c 'sh "{}" >"{}.log" 2>&1 || echo "{}" >>"{}.failed"'
status=0
for f in "$OUT"/*.sh.failed; do
  [[ -e $f ]] || continue
  src=$(basename "$f" .cpp.sh.failed)
  echo "check-fw-objects: $src does not compile with -fno-exceptions -fno-rtti:"
  cat "${f%.failed}.log"
  status=1
done
objs=("$OUT"/*.o)
[[ -e ${objs[0]} ]] || { echo "check-fw-objects: no object built"; exit 1; }
# Undefined or defined, any of: the throw/catch/unwind runtime, libstdc++'s throw helpers
# (_ZSt<n>__throw_*), typeinfo objects and names (_ZTI, _ZTS), dynamic_cast's runtime.
pattern=' (__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_end_catch|__cxa_rethrow|__gxx_personality_v0|_Unwind_Resume|_ZSt[0-9]+__throw_[A-Za-z_]+|_ZTI[A-Za-z0-9_]+|_ZTS[A-Za-z0-9_]+|__dynamic_cast)$'
for o in "${objs[@]}"; do
  bad=$("$NM" "$o" | grep -E "$pattern")
  if [[ -n $bad ]]; then
    echo "check-fw-objects: $(basename "$o") references exception or RTTI symbols:"
    sed 's/^/    /' <<<"$bad" | "${CXXFILT:-c++filt}"
    status=1
  fi
done
if ((status == 0)); then
  echo "check-fw-objects: ok (${#objs[@]} firmware objects, no exception and no RTTI symbols)"
fi
exit "$status"
