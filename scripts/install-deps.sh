#!/usr/bin/env bash
# Installs the Debian packages the project needs (idempotent: only missing packages are installed).
# Run as root on Debian 12. Nothing else is downloaded.
set -euo pipefail
packages=(
  g++ clang cmake make git pkg-config
  libhdf5-dev hdf5-tools libeigen3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  snakemake gnuplot-nox python3-yaml python3-jsonschema python3-numpy
  clang-tidy cppcheck procps
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages (${missing[*]}); run as root" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
