#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs, or says exactly how to.
# Called by every Makefile target before CMake configures.
set -euo pipefail

packages=(
  build-essential cmake
  libeigen3-dev libsundials-dev libceres-dev libboost-dev libboost-program-options-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  python3 python3-matplotlib python3-numpy python3-pytest python3-jsonschema
  python3-dev pybind11-dev python3-pybind11
  python3-dask python3-distributed
  jupyter-nbconvert python3-nbformat python3-nbclient python3-ipykernel
  clang-format black flake8
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

command="apt-get install -y --no-install-recommends ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  echo "Missing Debian packages: ${missing[*]}" >&2
  echo "Install them with:  sudo apt-get update && sudo $command" >&2
  exit 1
fi
echo "Installing missing Debian packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
# A fresh image may have empty package lists; update only when the install fails without them.
apt-get install -y --no-install-recommends "${missing[@]}" >/dev/null 2>&1 || {
  apt-get update -qq
  apt-get install -y --no-install-recommends "${missing[@]}"
}
