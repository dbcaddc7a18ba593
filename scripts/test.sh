#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to every test: installs what is
# missing, configures, builds and runs the whole ctest suite (unit,
# integration over loopback, the headless-Chromium dashboard test), then
# each libFuzzer target for WE_FUZZ_SECONDS (10 s), then the suite again
# built with ASan + UBSan (scripts/sanitize.sh; WE_SANITIZE_PASS=0 skips it).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${WE_BUILD_DIR:-$ROOT/build}"
"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"
(cd "$BUILD" && ctest --output-on-failure -j "${WE_JOBS:-2}" "$@")
# Every fuzz target for a short time (README "Fuzzing"), replaying the
# inputs that broke it once: a parser that breaks fails the run.
"$ROOT/scripts/fuzz.sh" "${WE_FUZZ_SECONDS:-10}"
# The suite under the sanitizers: a memory error or undefined behaviour
# that passes the normal build fails here.
if [[ "${WE_SANITIZE_PASS:-1}" != 0 ]]; then
  "$ROOT/scripts/sanitize.sh"
fi
