#!/usr/bin/env bash
# tools/lint/check.sh: the code habits CI checks after `./phm test` (docs/architecture.md, "Code habits").
#
#   tools/lint/check.sh [format|tidy|all]   (default all)
#   tools/lint/check.sh unformatted         print the C++ files clang-format would change
#
#   format  clang-format --dry-run --Werror (.clang-format) on every tracked C++ file under common/,
#           services/, plant_sim/, tools/, bench/ and tests/.
#   tidy    clang-tidy (.clang-tidy, every finding an error) over the same files' translation units in the
#           compile database of $PHM_BUILD_DIR (default build/; `./phm build` makes it and the IDL
#           headers it needs), their headers included.
#
# PHM_JOBS: parallel clang-tidy processes (default nproc). Exit 0 clean, 1 findings, 2 usage or setup.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${PHM_BUILD_DIR:-$ROOT/build}"
JOBS="${PHM_JOBS:-$(nproc)}"
DIRS="common|services|plant_sim|tools|bench|tests"

log() { printf '\033[1m[lint]\033[0m %s\n' "$*" >&2; }

need() {
  command -v "$1" >/dev/null || { log "$1 is missing: ./phm deps installs it (Debian package ${2:-$1})"; exit 2; }
}

# Tracked C++ sources and headers, relative to ROOT (a tarball without .git: every such file).
cxx_files() {
  if git -C "$ROOT" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git -C "$ROOT" ls-files -- common services plant_sim tools bench tests | grep -E '\.(cpp|hpp)$'
  else
    (cd "$ROOT" && find common services plant_sim tools bench tests -type f \( -name '*.cpp' -o -name '*.hpp' \) | sort)
  fi
}

check_format() {
  need clang-format
  local f bad=0 checked=0 out
  while IFS= read -r f; do
    [ -f "$ROOT/$f" ] || continue  # deleted in the work tree, not yet in the index
    checked=$((checked + 1))
    if ! out="$(clang-format --dry-run --Werror "$ROOT/$f" 2>&1)"; then
      printf '%s\n' "$out" | head -n 12 >&2
      log "$f: not formatted (clang-format -i $f)"
      bad=1
    fi
  done < <(cxx_files)
  log "format: $checked files checked"
  return "$bad"
}

check_tidy() {
  need clang-tidy
  need run-clang-tidy clang-tidy
  local db="$BUILD/compile_commands.json"
  if [ ! -f "$db" ]; then
    log "no $db: run ./phm build first, or only configure it and generate the IDL headers clang-tidy needs:"
    log "  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target phm_idl phm_inject_wide"
    exit 2
  fi
  # run-clang-tidy takes a regex over the database's file names: the project's own sources, not the
  # generated ones in the build tree (idlc's phm.c, the dashboard's embedded assets).
  local re="^$ROOT/($DIRS)/"
  log "tidy: $(grep -cE "\"file\": \"$ROOT/($DIRS)/" "$db" || true) translation units, $JOBS jobs"
  nice -n 10 run-clang-tidy -quiet -j "$JOBS" -p "$BUILD" -header-filter="$re" "$re" \
    > "$BUILD/clang-tidy.log" 2>&1 && rc=0 || rc=$?
  # Keep the findings and the failures; drop the per-file command lines and "N warnings generated".
  sed 's/\x1b\[[0-9;]*m//g' "$BUILD/clang-tidy.log" |
    grep -vE '^(clang-tidy(-[0-9]+)? |[0-9]+ warnings? (and [0-9]+ errors? )?generated\.|Suppressed [0-9]+ warnings|Use -header-filter)' >&2 || true
  if [ "$rc" -ne 0 ]; then
    log "tidy: findings (full log: $BUILD/clang-tidy.log); fix them, or for a false positive only: // NOLINT(check): reason"
    return 1
  fi
  log "tidy: clean"
}

list_unformatted() {
  need clang-format
  local f
  while IFS= read -r f; do
    [ -f "$ROOT/$f" ] || continue
    clang-format --dry-run --Werror "$ROOT/$f" >/dev/null 2>&1 || printf '%s\n' "$f"
  done < <(cxx_files)
}

what="${1:-all}"
case "$what" in
  format) check_format ;;
  unformatted) list_unformatted ;;
  tidy) check_tidy ;;
  all)
    rc=0
    check_format || rc=1
    check_tidy || rc=1
    exit "$rc"
    ;;
  -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//' ;;
  *) log "unknown check '$what' (format, tidy or all)"; exit 2 ;;
esac
