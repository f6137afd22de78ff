#!/usr/bin/env bash
# Installs the Debian 12 packages motortune needs, only those that are missing.
# Non-interactive; runs `apt-get update` once, and only when something must be installed.
# Usage: scripts/install_deps.sh [--with-browser] [--with-fuzz]
#   --with-browser  also installs chromium (for the report screenshot test)
#   --with-fuzz     also installs clang and its runtimes (libFuzzer, sanitizers) for scripts/fuzz.sh
set -euo pipefail

packages=(cmake g++ make zlib1g-dev libceres-dev libnlopt-cxx-dev libeigen3-dev libgtest-dev
          libcli11-dev nlohmann-json3-dev libbenchmark-dev)
for arg in "$@"; do
  case "$arg" in
    --with-browser) packages+=(chromium) ;;
    --with-fuzz) packages+=(clang libclang-rt-14-dev) ;;
    *) echo "install_deps.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
