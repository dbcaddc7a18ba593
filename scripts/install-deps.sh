#!/usr/bin/env bash
# Installs every Debian package and npm package WetExplorer needs to build, run
# and test. Idempotent: when everything is present it only checks and returns
# in about a second. Safe to run as root (CI, Docker) or with sudo available.
set -euo pipefail

# Debian 12 packages, one line per reason (see README "Dependencies").
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git     # toolchain
  libeigen3-dev                                               # math, UKF
  libompl-dev                                                 # Reeds-Shepp, sampling planners
  libpcl-dev                                                  # point clouds, registration
  libnanoflann-dev                                            # k-d tree for ICP's queries
  libopencv-dev                                               # images, DNN, distance transform
  libboost-dev libboost-system-dev                            # Asio + Beast
  nlohmann-json3-dev                                          # JSON at the API boundary
  libsqlite3-dev sqlite3                                      # embedded store
  libgeographiclib-dev                                        # WGS84 <-> local ENU
  libyaml-cpp-dev                                             # config files
  libspdlog-dev                                               # logging
  libcli11-dev                                                # command line
  libssl-dev                                                  # SHA-256 (trajectory hashes), the server's TLS
  openssl                                                     # the CLI: the TLS tests make their certificate with it
  libhowardhinnant-date-dev tzdata                            # IANA time zones for schedules (system tzdata)
  libsodium-dev                                               # Argon2id password hashes, login tokens
  libpng-dev                                                  # the costmap as PNG
  python3-jsonschema                                          # the OpenAPI test's schema checks (/usr/bin/python3)
  libgtest-dev libgmock-dev libbenchmark-dev                  # tests, benchmarks
  clang-14 libclang-rt-14-dev                                 # libFuzzer and its sanitizers (scripts/fuzz.sh)
  nodejs npm                                                  # dashboard build
  chromium                                                    # browser tests
  mmdebstrap                                                  # the runtime-package chroot test (Docker's run stage)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# nodejs/npm may come from outside Debian (a newer Node on the machine); accept that.
if command -v node >/dev/null && command -v npm >/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do
    [[ "$p" == nodejs || "$p" == npm ]] || filtered+=("$p")
  done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi

if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all Debian packages present"
fi

# npm packages for the dashboard, exactly as the lockfile says.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -f "$ROOT/web/package-lock.json" ]]; then
  stamp="$ROOT/web/node_modules/.lock-sha256"
  want="$(sha256sum "$ROOT/web/package-lock.json" | cut -d' ' -f1)"
  if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$want" ]]; then
    echo "install-deps: npm ci in web/"
    (cd "$ROOT/web" && npm ci --no-audit --no-fund --loglevel=error)
    echo "$want" >"$stamp"
  else
    echo "install-deps: web/node_modules matches the lockfile"
  fi
fi
