#!/usr/bin/env bash
# Installs the Debian 12 packages the build, the tests and the plots need. Idempotent: installs only
# what is missing, and does nothing (no apt-get update) when everything is present.
set -euo pipefail

packages=(
  cmake g++ make ninja-build pkg-config clang-format clang libclang-rt-14-dev
  libeigen3-dev libcli11-dev nlohmann-json3-dev libhdf5-dev liburdfdom-dev liborocos-kdl-dev
  librapidcheck-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  python3-h5py python3-matplotlib python3-numpy
  parallel
)
# The one-node Slurm of the sweep test (tests/cli/test_manip_merge.cpp): only when MANIP_DEPS_SLURM=1 (CI
# sets it), since on a workstation the packages install system services; the test skips without them.
[ "${MANIP_DEPS_SLURM:-0}" != 1 ] || packages+=(munge slurmctld slurmd slurm-client)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
