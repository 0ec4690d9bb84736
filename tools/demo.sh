#!/usr/bin/env bash
# The main job on defaults: set up, build and install the extension into a throwaway Blender user
# directory, add a default planet, generate its chunks around the scene camera, save out/planet.blend
# and render out/planet.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
.venv/bin/python tools/demo.py "$@"
