#!/usr/bin/env bash
# The lint step (run first by scripts/run_tests.sh, hence by .ci/run):
#   format  clang-format 14 --dry-run -Werror (the repository's .clang-format) on every C++
#           file of the repository, except tests/fuzz/corpus, the lint fixtures
#           (tests/lint/fixtures, deliberately bad) and generated files (first line says
#           "GENERATED ... DO NOT EDIT"; their generator owns the layout);
#   tidy    clang-tidy 14 (the repository's .clang-tidy: every function <= 80 lines and
#           cognitive complexity <= 40) on the firmware and HAL translation units, with the
#           compile commands of configure-only host and Cortex-M7 builds (build/lint/, the
#           units listed by scripts/lint_units.py); headers under firmware/ and hal/ are
#           checked through the translation units that include them.
#
#   scripts/lint.sh                    both steps on the repository
#   scripts/lint.sh --format FILE...   the format step on the given files
#   scripts/lint.sh --tidy FILE...     the tidy step on the given files (compiled as C++17 with
#                                      the interfaces' and the firmware's include roots)
#
# Exit status: 0 clean, 1 violations (each one listed, then a count), 2 usage or missing tool.
# LINT_JOBS (default 2) clang-tidy processes run in parallel.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CLANG_FORMAT=${CLANG_FORMAT:-clang-format-14}
CLANG_TIDY=${CLANG_TIDY:-clang-tidy-14}
JOBS=${LINT_JOBS:-2}
LINT_BUILD_DIR=${LINT_BUILD_DIR:-$ROOT/build/lint}  # configure-only builds

need() {
  command -v "$1" >/dev/null || { echo "lint: $1 not found (apt-get install ${1})" >&2; exit 2; }
}

# Every C++ file of the repository, one per line, relative to ROOT (tracked and new files;
# without git: a walk of the tree outside build directories).
repository_cpp_files() {
  if git -C "$ROOT" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git -C "$ROOT" ls-files --cached --others --exclude-standard -- \
      '*.cpp' '*.hpp' '*.h' '*.cc' '*.cxx'
  else
    (cd "$ROOT" && find . \( -path ./build -o -path './build-*' -o -path ./.git \) -prune -o \
      -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) -print |
      sed 's|^\./||')
  fi | grep -v -E '^(tests/fuzz/corpus/|tests/lint/fixtures/|build/)' | sort -u |
    while read -r f; do
      [ -f "$ROOT/$f" ] || continue  # deleted in the work tree
      head -n 1 "$ROOT/$f" | grep -q 'GENERATED.*DO NOT EDIT' && continue
      echo "$f"
    done
}

# format FILE...: prints one line per misformatted file; returns the number of such files.
format_check() {
  need "$CLANG_FORMAT"
  local bad=0 f out
  for f in "$@"; do
    if ! out=$("$CLANG_FORMAT" --style=file:"$ROOT/.clang-format" --dry-run -Werror "$f" 2>&1); then
      bad=$((bad + 1))
      echo "$out" | grep -m 3 -E ': (error|warning): ' | sed 's/^/  /'
      echo "format: $f is not clang-formatted (fix: $CLANG_FORMAT -i $f)"
    fi
  done
  echo "format: $bad of $# files need clang-format"
  [ "$bad" -eq 0 ]
}

# tidy_run FILE [extra clang-tidy args]: one clang-tidy run, diagnostics on stdout.
tidy_run() {
  local f=$1
  shift
  "$CLANG_TIDY" --quiet --config-file="$ROOT/.clang-tidy" "$f" "$@" 2>&1 |
    grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated|^Suppressed [0-9]+ warnings|^Use -header-filter|^Error while processing|warnings? treated as errors'
  return "${PIPESTATUS[0]}"
}
export -f tidy_run
export CLANG_TIDY ROOT

# tidy_report LOG: prints the distinct violations (a header seen from several translation
# units counts once); returns non-zero if there is any.
tidy_report() {
  local log=$1 n
  # A violation line, with the size note that follows it ("N lines ... (threshold 80)").
  awk '
    / (warning|error): / { if (v != "") print v; v = $0; next }
    /note: .*\(threshold [0-9]+\)/ { if (v != "") { sub(/^.*note: /, ""); v = v " -- " $0 } }
    END { if (v != "") print v }' "$log" | sed "s|^$ROOT/||" | sort -u > "$log.violations"
  n=$(wc -l < "$log.violations")
  cat "$log.violations"
  echo "tidy: $n violations"
  [ "$n" -eq 0 ]
}

tidy_files() {
  need "$CLANG_TIDY"
  local log
  log=$(mktemp)
  local f
  for f in "$@"; do
    tidy_run "$f" -- -std=c++17 -x c++ -I"$ROOT/hal/include" -I"$ROOT/firmware/include" \
      -isystem /usr/include/eigen3 >> "$log"
  done
  tidy_report "$log"
  local rc=$?
  rm -f "$log" "$log.violations"
  return $rc
}

# configure_only NAME [cmake args]: configures $LINT_BUILD_DIR/NAME (no build).
configure_only() {
  local name=$1
  shift
  mkdir -p "$LINT_BUILD_DIR"
  if ! cmake -S "$ROOT" -B "$LINT_BUILD_DIR/$name" -DCMAKE_BUILD_TYPE=Release \
      -DLWR_BUILD_TESTS=OFF -DLWR_BUILD_TOOLS=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "$@" \
      > "$LINT_BUILD_DIR/$name.configure.log" 2>&1; then
    cat "$LINT_BUILD_DIR/$name.configure.log"
    echo "tidy: configuring $LINT_BUILD_DIR/$name failed"
    return 1
  fi
}

tidy_repository() {
  need "$CLANG_TIDY"
  # The host build gives the firmware and hal/linux units; the Cortex-M7 build (when its
  # cross compiler is installed) the board package, parsed by clang for arm-none-eabi with
  # the cross compiler's system headers.
  configure_only host -DLWR_PLATFORM=host || return 1
  local m7_db=""
  if command -v arm-none-eabi-g++ >/dev/null; then
    configure_only cortex-m7 -DCMAKE_TOOLCHAIN_FILE="$ROOT/toolchain/arm-none-eabi-cortex-m7.cmake" ||
      return 1
    m7_db=$LINT_BUILD_DIR/cortex-m7/compile_commands.json
  else
    echo "tidy: arm-none-eabi-g++ not found, hal/cortex_m7 not checked"
  fi
  local units
  units=$(/usr/bin/python3 "$ROOT/scripts/lint_units.py" "$ROOT" "$LINT_BUILD_DIR" \
    "$LINT_BUILD_DIR/host/compile_commands.json" "$m7_db") || return 1
  local log
  log=$(mktemp)
  echo "tidy: $(echo "$units" | grep -c .) translation units of firmware/ and hal/"
  # shellcheck disable=SC2016
  echo "$units" | xargs -r -P "$JOBS" -L 1 bash -c \
    'tidy_run "$3" -p "$2" > "$1.$(echo "$2$3" | md5sum | cut -c1-12).log"' _ "$log" ||
    true
  cat "$log".*.log > "$log" 2>/dev/null
  rm -f "$log".*.log
  tidy_report "$log"
  local rc=$?
  rm -f "$log" "$log.violations"
  return $rc
}

mode=all
case ${1:-} in
  --format) mode=format; shift ;;
  --tidy) mode=tidy; shift ;;
  "") ;;
  *) echo "usage: $0 [--format FILE... | --tidy FILE...]" >&2; exit 2 ;;
esac
if [ "$mode" != all ] && [ $# -eq 0 ]; then
  echo "usage: $0 [--format FILE... | --tidy FILE...]" >&2
  exit 2
fi

status=0
case $mode in
  format) format_check "$@" || status=1 ;;
  tidy) tidy_files "$@" || status=1 ;;
  all)
    start=$(date +%s)
    mapfile -t files < <(repository_cpp_files)
    (cd "$ROOT" && format_check "${files[@]}") || status=1
    tidy_repository || status=1
    echo "lint: $(( $(date +%s) - start )) s"
    ;;
esac
if [ $status -ne 0 ]; then
  echo "lint: FAILED"
else
  echo "lint: clean"
fi
exit $status
