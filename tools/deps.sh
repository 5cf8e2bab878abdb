#!/usr/bin/env bash
# Installs the Debian 12 packages sandref needs, if any is missing. Sourced by tools/render,
# tools/test and tools/bench. Needs root (or sudo) only when something is missing.
set -euo pipefail
SANDREF_PACKAGES=(cmake ninja-build g++ pkg-config libglm-dev libopenimageio-dev libtinyobjloader-dev
  catch2 libtbb-dev nlohmann-json3-dev libcli11-dev libssl-dev)
missing=()
for p in "${SANDREF_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "sandref: installing missing packages: ${missing[*]}" >&2
  sudo=""
  if [ "$(id -u)" != 0 ]; then sudo=sudo; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
