#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a running robot server:
# installs what is missing, builds, and starts `wetexplorer serve` with the
# simulated robot on the demo site. Dashboard: http://localhost:8080
# Arguments are passed to `wetexplorer serve` (e.g. --sim-speed 5 --port 9000).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"
cd "$ROOT"
exec "${WE_BUILD_DIR:-$ROOT/build}/wetexplorer" serve "$@"
