#!/usr/bin/env bash
# The test command: set up (idempotent), lint, build the zips once, then the suite on each Blender the
# project supports: everything on bpy 5.3 (.venv-5.3), and on bpy 4.5 LTS (.venv) the tests that put
# Blender in the test (the pure ones give the same result on every Blender: conftest.py marks them).
#   bash tools/test.sh            everything (what CI runs)
#   bash tools/test.sh --quick    the edit-test loop: bpy 5.3 only, without renders, subprocesses and
#                                 slow tests (pytest -m "not render and not subprocess and not slow")
# Extra arguments go to pytest, e.g. tools/test.sh -k lod
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
if [ "${1:-}" = "--quick" ]; then
  quick=1
  shift
fi
bash tools/setup.sh
.venv/bin/ruff check .
.venv/bin/python tools/build_extension.py >/dev/null  # fetches the bundled wheels; the tests stay offline
export VOXEL_PLANETS_ZIPS_BUILT=1  # conftest.py installs these zips instead of building its own
export VOXEL_PLANETS_REQUIRE_WGPU=1  # setup installed lavapipe: the wgpu tests must run, not skip
blender() { "$1/bin/python" -c 'import bpy; print("Blender", bpy.app.version_string)'; }
if [ "$quick" -eq 1 ]; then
  echo "== the quick tier on $(blender .venv-5.3)"
  exec .venv-5.3/bin/python -m pytest -m "not render and not subprocess and not slow" --durations=15 "$@"
fi
status=0
echo "== the whole suite on $(blender .venv-5.3)"
.venv-5.3/bin/python -m pytest --durations=25 "$@" || status=$?
echo "== the tests that use Blender, on $(blender .venv)"
# pytest's 5 (nothing selected) is no failure here: a -k that picks only pure tests selects none.
VOXEL_PLANETS_SKIP_PURE=1 .venv/bin/python -m pytest --durations=25 "$@" || { rc=$?; [ "$rc" -eq 5 ] || status=$rc; }
exit "$status"
