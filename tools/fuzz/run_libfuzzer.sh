#!/usr/bin/env bash
# libFuzzer run of the controller step (docs/reliability.md §2), built separately with clang:
#   tools/fuzz/run_libfuzzer.sh [seconds]        (default 60 s, FUZZ_JOBS=1)
# 1. builds build/fuzz/fuzz_step (clang++ -fsanitize=fuzzer,address,undefined) from
#    tests/fuzz/libfuzzer_step.cpp + every firmware/src/*/*.cpp;
# 2. fuzzes for the given time starting from tests/fuzz/corpus (working corpus in
#    build/fuzz/corpus), printing libFuzzer's final stats (executions, exec/s, coverage);
# 3. builds a coverage binary (-fprofile-instr-generate -fcoverage-mapping), replays the
#    working corpus and prints llvm-cov's line/branch coverage of the controller.
# FUZZ_UPDATE_CORPUS=1 merges the new inputs into tests/fuzz/corpus (minimised, -merge=1).
# Exit code: non-zero if libFuzzer found a crash or a property failure (saved as
# build/fuzz/crash-*).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
SECONDS_TO_RUN=${1:-60}
OUT=$ROOT/build/fuzz
mkdir -p "$OUT/corpus"
CXX=${CXX_CLANG:-clang++}
LLVM_BIN=${LLVM_BIN:-/usr/lib/llvm-14/bin}
SRCS=(tests/fuzz/libfuzzer_step.cpp $(ls firmware/src/*/*.cpp 2>/dev/null))
INC=(-Itests/fuzz -Ihal/include -Ifirmware/include -isystem /usr/include/eigen3)
COMMON=(-std=c++17 -DEIGEN_MPL2_ONLY -g -fno-exceptions -fno-rtti "${INC[@]}")

echo "== build fuzz_step (clang, fuzzer+address+undefined)"
$CXX "${COMMON[@]}" -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  "${SRCS[@]}" -o "$OUT/fuzz_step"

cp -n tests/fuzz/corpus/* "$OUT/corpus/" 2>/dev/null || true
echo "== fuzz for ${SECONDS_TO_RUN} s"
status=0
(cd "$OUT" && ./fuzz_step corpus -max_total_time="$SECONDS_TO_RUN" -max_len=1024 \
   -print_final_stats=1 -jobs="${FUZZ_JOBS:-1}" -workers="${FUZZ_JOBS:-1}" 2>&1 |
   tee "$OUT/fuzz.log" | grep -E "^(stat::|#[0-9]+ *DONE|==|PROPERTY|SUMMARY|INFO: Running)" ) || status=$?
if ls "$OUT"/crash-* >/dev/null 2>&1; then
  echo "!! crash inputs saved: $(ls "$OUT"/crash-*)"
  status=1
fi

if [ "${FUZZ_UPDATE_CORPUS:-0}" = 1 ]; then
  echo "== merge into tests/fuzz/corpus"
  mkdir -p "$OUT/merged"
  (cd "$OUT" && ./fuzz_step -merge=1 merged corpus >/dev/null 2>&1)
  cp "$OUT"/merged/* "$ROOT/tests/fuzz/corpus/"
fi

echo "== coverage of the working corpus ($(ls "$OUT/corpus" | wc -l) inputs)"
$CXX "${COMMON[@]}" -O1 -fsanitize=fuzzer -fprofile-instr-generate -fcoverage-mapping \
  "${SRCS[@]}" -o "$OUT/fuzz_step_cov"
rm -f "$OUT"/cov-*.profraw
(cd "$OUT" && LLVM_PROFILE_FILE="$OUT/cov-%p.profraw" ./fuzz_step_cov corpus -runs=0 >/dev/null 2>&1) || true
"$LLVM_BIN/llvm-profdata" merge -sparse "$OUT"/cov-*.profraw -o "$OUT/cov.profdata"
"$LLVM_BIN/llvm-cov" report "$OUT/fuzz_step_cov" -instr-profile="$OUT/cov.profdata" \
  firmware/src firmware/include/lwr/control firmware/include/lwr/qp firmware/include/lwr/model \
  | tee "$OUT/coverage.txt"
exit $status
