#!/usr/bin/env bash
# Configures (when needed) and builds one CMake preset: tools/build.sh [release|debug|asan|tsan|fuzz] [TARGET...]
# With TARGETs, only those targets (and what they link) are built; without, the preset's default set.
#
# It configures whenever the build folder has no generated build file, or the last configure did
# not finish (a failed or interrupted configure leaves no stamp), so it recovers by itself. On a
# failure it prints one line naming the step, then that step's output. Success prints nothing on
# stdout; one progress line goes to stderr.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
shift || true
targets=("$@")
cd "$root"
source tools/deps.sh
dir="build/$preset"
# Compiles go through ccache unless SANDREF_CCACHE=0. Paths are hashed relative to the checkout
# (CCACHE_BASEDIR, no working-folder hash), so a fresh clone in another folder, as CI makes, hits
# the objects of any earlier build of the same sources. The launcher is read when a build folder
# is configured.
if [ "${SANDREF_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
  export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-8G}"
fi
stamp="$dir/.sandref-configured"
mkdir -p "$dir"
if [ ! -f "$dir/build.ninja" ] || [ ! -f "$stamp" ]; then
  rm -f "$stamp"
  if ! cmake --preset "$preset" >"$dir/configure.log" 2>&1; then
    echo "sandref: error: configuring preset '$preset' failed (cmake --preset $preset); its output follows" >&2
    cat "$dir/configure.log" >&2
    exit 1
  fi
  touch "$stamp"
fi
echo "sandref: building preset '$preset' (log: $dir/build.log)" >&2
target_args=()
if [ "${#targets[@]}" -gt 0 ]; then
  target_args=(--target "${targets[@]}")
fi
if ! cmake --build --preset "$preset" "${target_args[@]}" >"$dir/build.log" 2>&1; then
  # A build can fail in CMake's automatic re-configure; make the next run configure again.
  if grep -q "CMake Error\|Configuring incomplete" "$dir/build.log"; then
    rm -f "$stamp"
  fi
  echo "sandref: error: building preset '$preset' failed (cmake --build --preset $preset); its output follows" >&2
  cat "$dir/build.log" >&2
  exit 1
fi
