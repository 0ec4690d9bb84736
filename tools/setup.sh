#!/usr/bin/env bash
# Set up a fresh clone: Debian's Mesa EGL and Vulkan (lavapipe, for the wgpu backend) libraries (when
# missing) and the two test environments:
#   .venv      Python 3.11, bpy 4.5 LTS (the oldest Blender the manifest claims) and the dev tools
#   .venv-5.3  Python 3.13, bpy 5.3 (the newest Blender release)
set -euo pipefail
cd "$(dirname "$0")/.."

apt_install() {
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "installing $*"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@"
}

if command -v dpkg >/dev/null 2>&1; then
  missing=()
  for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri mesa-vulkan-drivers; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  [ ${#missing[@]} -gt 0 ] && apt_install "${missing[@]}"
fi

# A Python of the given minor version: $PYTHON311 / $PYTHON313, the PATH, pyenv's versions, or Debian's.
find_python() {
  local version=$1 override=$2
  if [ -n "$override" ]; then echo "$override"; return; fi
  if "python$version" -c "" >/dev/null 2>&1; then command -v "python$version"; return; fi
  local root
  root=$( (pyenv root 2>/dev/null) || echo "$HOME/.pyenv")
  for candidate in "$root"/versions/"$version".*/bin/python"$version"; do
    [ -x "$candidate" ] && { echo "$candidate"; return; }
  done
  if command -v apt-get >/dev/null 2>&1 && apt_install "python$version" "python$version-venv" >&2; then
    command -v "python$version"; return
  fi
  echo "Python $version is required (set PYTHON${version/./}=/path/to/python$version)" >&2
  return 1
}

make_venv() {
  local dir=$1 python=$2 requirements=$3
  [ -x "$dir/bin/python" ] || "$python" -m venv "$dir"
  "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$requirements"
}

make_venv .venv "$(find_python 3.11 "${PYTHON311:-${PYTHON:-}}")" requirements-dev.txt
make_venv .venv-5.3 "$(find_python 3.13 "${PYTHON313:-}")" requirements-blender-5.3.txt
