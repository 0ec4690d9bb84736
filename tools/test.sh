#!/usr/bin/env bash
# The test command: set up (idempotent), lint, then the whole suite on each Blender the project
# supports: bpy 4.5 LTS (.venv) and bpy 5.3 (.venv-5.3). Extra arguments go to pytest,
# e.g. tools/test.sh -k lod
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
.venv/bin/ruff check .
.venv/bin/python tools/build_extension.py >/dev/null  # fetches the bundled wheels; the tests stay offline
export VOXEL_PLANETS_REQUIRE_WGPU=1  # setup installed lavapipe: the wgpu tests must run, not skip
status=0
for venv in .venv .venv-5.3; do
  echo "== the suite on $("$venv/bin/python" -c 'import bpy; print("Blender", bpy.app.version_string)')"
  "$venv/bin/python" -m pytest "$@" || status=$?
done
exit "$status"
