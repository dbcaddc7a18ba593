#!/usr/bin/env bash
# Prints, one per line and sorted, the Debian packages that hold the shared
# libraries BINARY loads (ldd, then dpkg -S on each library's real path):
# the runtime package list of the Docker image and of the chroot check,
# derived from the binary so it cannot drift from what the build links.
# Fails, naming the library, when one belongs to no package (a library
# built by hand would be missing from the image).
set -euo pipefail
binary="${1:?usage: runtime-packages.sh BINARY}"
[[ -x "$binary" ]] || { echo "runtime-packages: $binary is not an executable" >&2; exit 2; }

owner() {
  # Debian 12 merges /lib into /usr/lib; dpkg records whichever path the
  # package shipped, so ask for both spellings.
  local path="$1" p
  for candidate in "$path" "${path#/usr}" "/usr${path}"; do
    if p=$(dpkg-query -S "$candidate" 2>/dev/null); then
      echo "${p%%:*}"
      return 0
    fi
  done
  return 1
}

missing=0
{
  ldd "$binary" | awk '/=> \// {print $3} /^\s*\/lib/ {print $1}' | while read -r lib; do
    real=$(readlink -f "$lib")
    if ! owner "$real" && ! owner "$lib"; then
      echo "runtime-packages: no Debian package holds $lib ($real)" >&2
      exit 3
    fi
  done
} | sort -u || missing=$?
exit "$missing"
