#!/usr/bin/env bash
# Sets gallop up on a Debian machine: installs the build dependencies with apt-get
# (when they are missing; as root also Slurm and munge, see below), then configures and
# builds Release into build/.
# Usage: tools/setup.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake libeigen3-dev libboost-dev libtbb-dev libcli11-dev catch2
          libtomlplusplus-dev nlohmann-json3-dev python3-matplotlib python3-scipy python3-pandas parallel)
# Slurm and munge serve only the real-cluster test (tests/slurm_cluster.sh, skipped without
# them): installed as root (CI) or when GALLOP_SLURM=1 asks, never with GALLOP_SLURM=0,
# and a failed install of them only warns.
if [ "$(id -u)" -eq 0 ]; then slurm_default=1; else slurm_default=0; fi
optional=()
[ "${GALLOP_SLURM:-$slurm_default}" != 1 ] || optional=(slurm-wlm munge)

missing_of() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
mapfile -t missing < <(missing_of "${packages[@]}")
mapfile -t missing_optional < <(missing_of "${optional[@]}")
if [ "$(id -u)" -eq 0 ]; then sudo=""
elif command -v sudo >/dev/null 2>&1; then sudo="sudo"
else sudo="none"
fi

# apt-get install with no service started meanwhile (a container has no init to run
# slurmctld or munged, and the test starts its own): a policy-rc.d of ours if none is there.
apt_install() {
  local own_policy="" rc=0
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' | $sudo tee /usr/sbin/policy-rc.d >/dev/null && $sudo chmod 755 /usr/sbin/policy-rc.d &&
      own_policy=1
  fi
  $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$@" || rc=$?
  [ -z "$own_policy" ] || $sudo rm -f /usr/sbin/policy-rc.d
  return "$rc"
}

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  if [ "$sudo" = none ]; then
    echo "setup: missing Debian packages (${missing[*]}) and not root, with no sudo: install them as root" >&2
    exit 2
  fi
  apt_install "${missing[@]}"
fi
if ((${#missing_optional[@]})); then
  echo "setup: installing ${missing_optional[*]} (for the real-cluster test)"
  if [ "$sudo" = none ] || ! apt_install "${missing_optional[@]}"; then
    echo "setup: warning: could not install ${missing_optional[*]}: the real-cluster test will be skipped" >&2
  fi
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
echo "setup: built build/gallop"
