#!/usr/bin/env bash
# Installs every Debian 12 package CreatureShop Kiosk needs to build, test and run.
# The single source of truth for dependencies: the README and .ci/run both call it.
# Idempotent: packages already installed are left alone.
set -euo pipefail

packages=(
  # toolchain and test tools
  build-essential cmake ninja-build pkg-config git clang libclang-rt-14-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # pipeline
  libcgal-dev libboost-dev libgmp-dev libmpfr-dev libeigen3-dev libsuitesparse-dev libglm-dev
  libopencv-dev libopencv-contrib-dev nlohmann-json3-dev libpng-dev
  libdraco-dev lib3mf-dev libzip-dev
  liblcms2-dev libgs-common  # soft proof: LittleCMS 2, Ghostscript's generic CMYK (SWOP) ICC profile
  # rendering: EGL + GLES 3 on Mesa (llvmpipe headless, KMS/GBM on the kiosk)
  libegl-dev libgles-dev libegl1-mesa-dev libgbm-dev libdrm-dev libegl-mesa0 libgl1-mesa-dri
  libfreetype-dev fonts-dejavu-core libinput-dev libudev-dev
  xvfb  # the touch UI's "window" display is tested in a private Xvfb
  # hardware and host
  libusb-1.0-0-dev libcamera-dev libsystemd-dev libsqlite3-dev libcups2-dev
  cups-ipp-utils umockdev libumockdev-dev libqrencode-dev systemd dbus-daemon
  udev  # udevadm: the kiosk's udev rule is checked in tests/systemd
  # round-trip consumers used by tests
  prusa-slicer
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

# node + npm for the glTF validator (scripts/validate-gltf). Only when npm is missing: a machine
# with NodeSource's node 20 (which bundles npm and conflicts with Debian's npm) is left alone;
# a fresh Debian 12 gets its own nodejs 18 and npm.
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)

if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# Debian's ipp-usb would claim an IPP-over-USB printer before the kiosk can.
if systemctl list-unit-files ipp-usb.service >/dev/null 2>&1; then
  ${SUDO:-} systemctl mask ipp-usb.service >/dev/null 2>&1 || true
fi
# The one npm step: the pinned Khronos glTF validator the exporter tests run (needs node 20).
"$(dirname "${BASH_SOURCE[0]}")/validate-gltf/install.sh"
echo "install-deps: all ${#packages[@]} packages present"
