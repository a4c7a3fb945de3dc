#!/usr/bin/env bash
# Installs the Debian packages dvf_rt builds against. Idempotent: does nothing when they
# are all present. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev liborocos-kdl-dev liblcm-dev liblcm-bin libglib2.0-dev liburdfdom-dev
  libgtest-dev libtomlplusplus-dev libcli11-dev libreaderwriterqueue-dev libsodium-dev
  python3-venv python3-dev iproute2 rt-tests
  chromium-headless-shell
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all Debian packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
