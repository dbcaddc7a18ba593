#!/usr/bin/env bash
# Proves the runtime package list without a Docker engine: builds a Debian 12
# chroot holding only the packages scripts/runtime-packages.sh derives from
# BINARY (what the Docker image's run stage installs), copies the binary and
# its config in, and starts it there: `--version`, then `serve` answering
# GET /healthz over loopback. Exit 0 when it does, 1 when it does not, 77
# (skipped) when this machine cannot build a chroot (not root, no
# mmdebstrap, or the package archive out of reach).
set -euo pipefail
binary="$(readlink -f "${1:?usage: check-runtime-chroot.sh BINARY [CONFIG_DIR]}")"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
config_dir="${2:-$ROOT/config}"

if [[ $(id -u) -ne 0 ]]; then echo "check-runtime-chroot: skipped (needs root for chroot)"; exit 77; fi
if ! command -v mmdebstrap >/dev/null; then
  echo "check-runtime-chroot: skipped (no mmdebstrap; scripts/install-deps.sh installs it)"; exit 77
fi

work="$(mktemp -d /tmp/we-chroot.XXXXXX)"
server_pid=""
cleanup() {
  [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

packages="$("$ROOT/scripts/runtime-packages.sh" "$binary" | paste -sd, -)"
echo "check-runtime-chroot: $(tr ',' '\n' <<<"$packages" | wc -l) runtime packages from $binary"
# The archive the machine's apt uses (deb.debian.org unless configured).
mirror="http://deb.debian.org/debian"
if ! mmdebstrap --variant=essential --mode=root --format=directory --quiet \
      --include="$packages,tzdata" bookworm "$work/root" \
      "deb $mirror bookworm main" "deb $mirror bookworm-updates main" \
      "deb http://deb.debian.org/debian-security bookworm-security main" >"$work/mmdebstrap.log" 2>&1; then
  if grep -qiE "could not resolve|failed to fetch|connection failed|temporary failure" "$work/mmdebstrap.log"; then
    echo "check-runtime-chroot: skipped (the package archive is out of reach)"; tail -3 "$work/mmdebstrap.log"; exit 77
  fi
  echo "check-runtime-chroot: mmdebstrap failed:"; tail -20 "$work/mmdebstrap.log"; exit 1
fi

install -D "$binary" "$work/root/opt/wetexplorer/wetexplorer"
cp -r "$config_dir" "$work/root/opt/wetexplorer/config"
if ! chroot "$work/root" /opt/wetexplorer/wetexplorer --version; then
  echo "check-runtime-chroot: the binary does not start in the chroot:"
  chroot "$work/root" /opt/wetexplorer/wetexplorer --version 2>&1 | tail -3 || true
  exit 1
fi

# Serve on a free port with a database inside the chroot; the chroot shares
# the host's network, so the host asks /healthz.
port=$(( 20000 + RANDOM % 20000 ))
chroot "$work/root" /opt/wetexplorer/wetexplorer serve --config /opt/wetexplorer/config/wetexplorer.yaml \
  --db /tmp/check.db --port "$port" --set server.address=127.0.0.1 --log-level warn \
  >"$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do
  if grep -q "listening on" "$work/serve.log"; then break; fi
  if ! kill -0 "$server_pid" 2>/dev/null; then
    echo "check-runtime-chroot: serve exited in the chroot:"; cat "$work/serve.log"; exit 1
  fi
  sleep 0.2
done
reply=$(exec 3<>"/dev/tcp/127.0.0.1/$port" && printf 'GET /healthz HTTP/1.0\r\nHost: localhost\r\n\r\n' >&3 && cat <&3)
if ! grep -q '"status":"ok"' <<<"$reply"; then
  echo "check-runtime-chroot: /healthz did not answer ok:"; echo "$reply"; cat "$work/serve.log"; exit 1
fi
kill -INT "$server_pid"
wait "$server_pid" && rc=0 || rc=$?
server_pid=""
if [[ $rc -ne 0 ]]; then echo "check-runtime-chroot: serve exited with $rc on SIGINT"; cat "$work/serve.log"; exit 1; fi
echo "check-runtime-chroot: the binary starts and serves /healthz on the derived package set"
