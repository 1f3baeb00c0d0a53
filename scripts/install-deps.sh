#!/usr/bin/env bash
# Installs the Debian packages shearcell builds, tests and benchmarks with.
# Idempotent: only missing packages are installed, so a prepared machine pays nothing.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git curl
  libeigen3-dev libcpp-httplib-dev nlohmann-json3-dev libhdf5-dev hdf5-tools libgtest-dev
  python3-numpy python3-h5py python3-matplotlib python3-pytest python3-venv
  chromium chromium-driver python3-selenium
  slurm-wlm munge  # tests/slurm: a single-node Slurm for the Slurm executor's tests
  clang-tidy  # scripts/clang_tidy.sh, run by .ci/run after the tests
)
# npm builds the dashboard (web/); a Node.js that already brings its own npm is kept.
command -v npm >/dev/null 2>&1 || packages+=(npm)
[ "${WITH_LAMMPS:-0}" = 1 ] && packages+=(lammps)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
