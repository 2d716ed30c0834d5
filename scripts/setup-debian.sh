#!/usr/bin/env bash
# Installs the Debian packages lmm needs to build, test and render, and only those missing.
# Run as root on Debian 12 (`make demo` and `make test` call it). Says what it installs.
#   setup-debian.sh         build, test and demo packages
#   setup-debian.sh bench   the benchmark's extras: gnuplot (charts), Embree and POV-Ray (peers)
set -euo pipefail
needed=(g++ make cmake libxsimd-dev libglm-dev libpng-dev libgtest-dev pkg-config)
if [ "${1:-}" = "bench" ]; then
    needed=(gnuplot-nox libembree-dev povray)
fi
missing=()
for p in "${needed[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all packages present (${needed[*]})"
    exit 0
fi
echo "setup: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
    echo "setup: not root; install them with: sudo apt-get install ${missing[*]}" >&2
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}"
