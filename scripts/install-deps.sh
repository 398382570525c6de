#!/usr/bin/env bash
# Installs the Debian packages that ibdem builds, tests (universal-ctags: the function-length
# check, tests/style) and draws its figures with, if missing;
# and the Slurm daemons and client with munge, which the cluster test (tests/cluster) starts as
# a one-node cluster on this machine; and Open MPI, with which one run spans several processes
# (mpirun -n N ibdem run CASE; tests/mpi).
set -euo pipefail
packages=(build-essential cmake git libgtest-dev libgmock-dev libeigen3-dev libgsl-dev
          nlohmann-json3-dev libbenchmark-dev python3-matplotlib universal-ctags
          slurmctld slurmd slurm-client munge libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
