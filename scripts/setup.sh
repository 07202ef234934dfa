#!/usr/bin/env bash
# Install the Debian packages the build, the tests and the analysis scripts need.
# Idempotent: packages already present are left alone (apt-get update runs only when some are missing).
set -euo pipefail
packages=(
  build-essential cmake
  libeigen3-dev libxsimd-dev catch2 libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  python3 python3-numpy python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
