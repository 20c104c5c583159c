#!/bin/sh
# The sanitizer suite: the whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (float-cast-overflow included), built with clang in build-sanitize/ (or the folder given).
#   tests/sanitizer/run.sh [BUILD_DIR] [ctest arguments...]
set -eu
cd "$(dirname "$0")/../.."
dir=${1:-build-sanitize}
[ $# -gt 0 ] && shift
cmake -S . -B "$dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DRTWAVE_SANITIZE=address,undefined -DRTWAVE_FUZZ_SMOKE=OFF -DRTWAVE_BUILD_BENCHMARKS=OFF
cmake --build "$dir" --parallel "$(nproc)"
# The driver stack (Dawn, lavapipe, LLVM) keeps allocations until exit: lsan.supp names it.
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="abort_on_error=0:detect_stack_use_after_return=0"
ctest --test-dir "$dir" --output-on-failure "$@"
