#!/usr/bin/env bash
# Installs wheelins' build and script dependencies from Debian packages
# (Debian 12). Idempotent: does nothing when everything is already there.
# Usage: scripts/install_deps.sh [extra Debian packages]
set -euo pipefail

PACKAGES=(
  build-essential cmake
  libceres-dev libeigen3-dev libgflags-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libyaml-cpp-dev libbenchmark-dev libgeographiclib-dev
  python3 python3-numpy python3-matplotlib python3-yaml snakemake
)
# Extra packages for one script (e.g. scripts/run_fuzz_tests.sh: clang).
PACKAGES+=("$@")

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
