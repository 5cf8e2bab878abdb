#!/usr/bin/env bash
# Installs the Debian 12 packages sandref needs, if any is missing. Sourced by tools/build.sh (and
# so by tools/render, tools/test, tools/bench). Works on a machine that has only Debian's base
# system: every package a find_package() config checks, and every tool a script or test calls,
# is listed here. Needs root, or sudo, only when something is missing.
set -euo pipefail
SANDREF_PACKAGES=(
  # toolchain and build
  cmake ninja-build g++ pkg-config
  # compiler cache: a clean clone rebuilds only what changed since any earlier build on the
  # machine (tools/build.sh; SANDREF_CCACHE=0 turns it off)
  ccache
  # libraries, found with find_package()
  libglm-dev libopenimageio-dev libtinyobjloader-dev catch2 libtbb-dev nlohmann-json3-dev
  libcli11-dev libssl-dev
  # XXH3, the suite's pixel hash (cmake/FindxxHash.cmake: Debian ships no CMake package for it)
  libxxhash-dev
  # glTF 2.0 meshes: the scene's gltf meshes and `sandref export-mesh` (header-only use)
  libtinygltf-dev
  # Google Highway, the SIMD kernels with run-time dispatch (core/simd.h)
  libhwy-dev
  # the EXR and PNG writers (module image)
  libopenexr-dev libpng-dev
  # the plots of docs/performance.md (tools/perf-plot)
  python3-matplotlib
  # Debian's OpenImageIOTargets.cmake checks that the imported tools (iconvert, idiff, oiiotool,
  # ...) exist, so configuring fails without them
  openimageio-tools
  # libFuzzer targets and their runtime (the fuzz preset, tools/fuzz, .ci/run)
  clang-14 libclang-rt-14-dev
  # the C++ layout check (tools/format, .ci/run)
  clang-format-14
  # sandref-gl, the OpenGL 4.5 port: EGL (surfaceless platform), libepoxy for the GL entry
  # points, and Mesa's EGL driver and llvmpipe so that it runs without a GPU
  libegl-dev libepoxy-dev libegl-mesa0 libgl1-mesa-dri
  # the browser test of diff's HTML report (tests/browser/test_report.py): headless Chromium
  # driven by Selenium through its WebDriver
  chromium chromium-driver python3-selenium
  # suites that scale out (docs/suites.md): the Dask driver (tools/suite-dask) and its
  # LocalCluster test, single-node Slurm (munge, slurmctld, slurmd, sbatch; tools/check-slurm) and
  # GNU parallel over the same manifest
  python3-distributed munge slurmctld slurmd slurm-client parallel
)
sandref_missing_packages() {
  local p
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      echo "$p"
    fi
  done
}
sandref_install_packages() {
  local missing
  mapfile -t missing < <(sandref_missing_packages "$@")
  ((${#missing[@]})) || return 0
  echo "sandref: installing missing Debian packages: ${missing[*]}" >&2
  local sudo=()
  if [ "$(id -u)" != 0 ]; then
    if ! command -v sudo >/dev/null 2>&1; then
      echo "sandref: error: packages are missing and this is not root and sudo is not installed;" \
        "run as root: apt-get install ${missing[*]}" >&2
      return 1
    fi
    sudo=(sudo)
  fi
  local log
  log="$(mktemp "${TMPDIR:-/tmp}/sandref-apt.XXXXXX")"
  if ! "${sudo[@]}" apt-get update >"$log" 2>&1; then
    echo "sandref: error: 'apt-get update' failed; its output follows" >&2
    cat "$log" >&2
    rm -f "$log"
    return 1
  fi
  if ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${missing[@]}" >"$log" 2>&1; then
    echo "sandref: error: 'apt-get install ${missing[*]}' failed; its output follows" >&2
    cat "$log" >&2
    rm -f "$log"
    return 1
  fi
  rm -f "$log"
  mapfile -t missing < <(sandref_missing_packages "$@")
  if ((${#missing[@]})); then
    echo "sandref: error: still missing after apt-get install: ${missing[*]}" >&2
    return 1
  fi
}
sandref_install_packages "${SANDREF_PACKAGES[@]}"
