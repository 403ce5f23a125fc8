#!/usr/bin/env bash
# Installs what semvtr needs from Debian's packages; skips what is already there (idempotent).
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build ccache pkg-config
  libboost-dev libboost-system-dev
  libopencv-dev
  libavcodec-dev libavutil-dev libswscale-dev
  libeigen3-dev
  nlohmann-json3-dev
  catch2
  libbenchmark-dev
  unzip python3-onnx python3-numpy python3-flatbuffers  # scripts/setup-models.sh
  darknet  # its photos in /usr/share/darknet/data/ are the detector tests' images (and darknet: pictures)
  tuxpaint-stamps-default  # cut-out photos with transparency: the pictures of photo-arena (tuxpaint:)
  opencv-doc  # OpenCV's sample photos in /usr/share/doc/opencv-doc/examples/data/ (opencv: pictures)
  chromium chromium-driver  # tests/web: the browser console's tests
  clang libclang-rt-14-dev llvm  # the fuzz preset: clang, libFuzzer's runtime, llvm-symbolizer
  clang-format clang-tidy  # scripts/format.sh and scripts/check_tidy.sh (CI runs both)
)
# Node.js may come from elsewhere than Debian (its npm then ships inside nodejs): ask for the
# Debian packages only when the commands are missing.
command -v node >/dev/null || PKGS+=(nodejs)
command -v npm >/dev/null || PKGS+=(npm)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: everything is installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
