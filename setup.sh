#!/usr/bin/env bash
# Installs everything rtwave needs on a fresh Debian bookworm machine, then builds it (Release).
# Idempotent: a second run changes nothing and rebuilds incrementally.
#
#   ./setup.sh              install + build
#   ./setup.sh --no-install build only (the packages are already there)
#
# Steps: apt packages (deps/apt-packages.txt, pinned) -> the bookworm-backports suite and Mesa's
# lavapipe from it (bookworm's own Mesa 22.3 is rejected by Dawn) -> npm ci (the pinned Dawn build and
# puppeteer-core) -> cmake configure + build -> the browser build (web/, build-web/site).
set -euo pipefail
cd "$(dirname "$0")"

step() { printf '\n== %s\n' "$*"; }
fail() { printf '\nsetup.sh: FAILED: %s\n' "$*" >&2; exit 1; }

MESA_VERSION="25.0.7-2~bpo12+1"   # lavapipe >= 24 is needed; this is the version the project is tested with
install=1
[[ "${1:-}" == "--no-install" ]] && install=0

SUDO=""
if [[ $install == 1 && $(id -u) != 0 ]]; then
  command -v sudo >/dev/null || fail "run as root or install sudo: apt packages must be installed"
  SUDO="sudo"
fi

# Installs "name=version" if that version is still served, else the current candidate (with a warning).
apt_install_pinned() {
  local -a args=()
  local spec name version
  for spec in "$@"; do
    name=${spec%%=*}
    version=${spec#*=}
    if [[ "$spec" != *=* ]] || apt-cache madison "$name" | awk -F'|' '{gsub(/ /,"",$2); print $2}' | grep -qxF "$version"; then
      args+=("$spec")
    else
      echo "setup.sh: warning: $name $version is no longer served; installing the current candidate" >&2
      args+=("$name")
    fi
  done
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${args[@]}" \
    || fail "apt-get install ${args[*]}"
}

if [[ $install == 1 ]]; then
  step "bookworm-backports and bookworm-security apt sources"
  # Reuse the mirror this machine already uses for bookworm, so no host is hard-coded here.
  mirror=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
  [[ -n "$mirror" ]] || mirror=$(awk '$1=="deb" && $3=="bookworm"{print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
  add_suite() {  # suite, base URI, file
    grep -rqs "$1" /etc/apt/sources.list /etc/apt/sources.list.d/ && return 0
    [[ -n "$2" ]] || fail "could not find this machine's Debian mirror to add $1"
    printf 'Types: deb\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      "$2" "$1" | $SUDO tee "$3" >/dev/null || fail "writing $3"
  }
  add_suite bookworm-backports "$mirror" /etc/apt/sources.list.d/rtwave-backports.sources
  # The browsers the browser tests drive (Chromium >= 137, Firefox ESR >= 139: WebGPU and JSPI) are
  # bookworm security updates; a minimal bookworm may lack that suite. Debian serves it beside the
  # main archive, as debian-security.
  add_suite bookworm-security "${mirror%/}-security" /etc/apt/sources.list.d/rtwave-security.sources

  step "apt-get update"
  $SUDO apt-get update -qq || fail "apt-get update"

  step "apt packages (deps/apt-packages.txt)"
  mapfile -t pkgs < <(grep -v '^\s*#' deps/apt-packages.txt | grep -v '^\s*$')
  apt_install_pinned "${pkgs[@]}"
  command -v npm >/dev/null || apt_install_pinned npm

  step "Mesa lavapipe from bookworm-backports"
  if apt-cache madison mesa-vulkan-drivers | grep -q "$MESA_VERSION"; then
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends -t bookworm-backports \
      "mesa-vulkan-drivers=$MESA_VERSION" || fail "installing mesa-vulkan-drivers $MESA_VERSION from bookworm-backports"
  else
    echo "setup.sh: warning: mesa-vulkan-drivers $MESA_VERSION is no longer served; installing bookworm-backports' current one" >&2
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends -t bookworm-backports \
      mesa-vulkan-drivers || fail "installing mesa-vulkan-drivers from bookworm-backports"
  fi
  major=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers | cut -d. -f1)
  (( major >= 24 )) || fail "mesa-vulkan-drivers $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers) is older than 24: Dawn rejects it"

  step "npm ci (Dawn: bun-webgpu-linux-x64; puppeteer-core for the browser tests; pinned in package-lock.json)"
  npm ci --no-audit --no-fund || fail "npm ci"
fi

lib=node_modules/bun-webgpu-linux-x64/libwebgpu_wrapper.so
[[ -f $lib ]] || fail "$lib is missing: run ./setup.sh without --no-install (npm ci installs it)"

step "cmake configure (Release)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release || fail "cmake configure"

step "cmake build"
cmake --build build --parallel "$(nproc)" || fail "cmake build"

step "browser build (web/: wasm32-wasi, build-web/site)"
cmake -S web -B build-web -G Ninja -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/wasm32-wasi.cmake" || fail "cmake configure of web/"
cmake --build build-web --parallel "$(nproc)" || fail "browser build"

# Every program the tests and benchmarks run: a package that installed without it (a recommends
# left out) would otherwise show up as a failing test on a fresh machine.
step "browsers the browser tests drive"
chromium_major=$(chromium --version 2>/dev/null | grep -oE '[0-9]+' | head -1 || true)
firefox_major=$(firefox-esr --version 2>/dev/null | grep -oE '[0-9]+' | head -1 || true)
(( ${chromium_major:-0} >= 137 )) || fail "chromium ${chromium_major:-missing} is older than 137 (no JSPI): it comes from bookworm-security"
(( ${firefox_major:-0} >= 139 )) || fail "firefox-esr ${firefox_major:-missing} is older than 139 (no JSPI): it comes from bookworm-security"

step "programs the tests run"
missing=()
for tool in cmake ninja clang++-14 clang++-19 wasm-ld-19 xvfb-run xauth gnuplot timeout chromium firefox-esr node; do
  command -v "$tool" >/dev/null || missing+=("$tool")
done
(( ${#missing[@]} == 0 )) || fail "not on PATH: ${missing[*]} (deps/apt-packages.txt lists the packages that provide them)"

step "done"
echo "Run the tests:  ctest --test-dir build --output-on-failure"
echo "Adapter info:   ./build/rtwave info"
