#!/usr/bin/env bash
# Configures (once) and builds WetExplorer into build/ with Ninja, two jobs.
# Extra arguments go to CMake's configure step, e.g. -DWE_SANITIZE=ON.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${WE_BUILD_DIR:-$ROOT/build}"
JOBS="${WE_JOBS:-2}"
if [[ ! -f "$BUILD/build.ninja" || $# -gt 0 ]]; then
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE="${WE_BUILD_TYPE:-RelWithDebInfo}" "$@"
fi
cmake --build "$BUILD" -j "$JOBS"
