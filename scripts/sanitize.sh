#!/usr/bin/env bash
# Builds the whole suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-fno-sanitize-recover: the first report fails its test) into build-asan/
# and runs it with ctest. Left out of this pass, by name, and why:
#   browser.*  needs the dashboard's npm build and Chromium, not a sanitizer;
#   deploy.*   proves the release binary's runtime packages in a chroot, and
#              a sanitized binary needs libasan there;
#   WebSocketV1.AChannelLeftSendsNothingAfterItsAckAndAJoinedOneStarts
#              runs a paced mission at 20x real time behind a 60 s client
#              timeout; under the sanitizers it timed out once in two passes
#              (is it only the loop falling behind 20x, or another hang of the
#              hub? open in issue 20). It runs in the normal pass.
# The benchmarks are not built (their smoke tests run in the normal pass).
# Line tables only (-g1): a report names the file and line, at a fraction
# of the build time of full debug information.
#
#   scripts/sanitize.sh [CTEST ARGS...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${WE_ASAN_BUILD_DIR:-$ROOT/build-asan}"
if [[ ! -f "$BUILD/build.ninja" ]]; then
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_FLAGS_RELEASE="-O2 -g1 -DNDEBUG" -DWE_SANITIZE=ON \
    -DWE_BUILD_BENCH=OFF -DWE_BUILD_WEB=OFF > /dev/null
fi
cmake --build "$BUILD" -j "${WE_JOBS:-2}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
(cd "$BUILD" && ctest --output-on-failure -j "${WE_JOBS:-2}" \
  -E '^(browser|deploy)\.|^WebSocketV1\.AChannelLeftSendsNothingAfterItsAckAndAJoinedOneStarts$' "$@")
