#!/usr/bin/env bash
# The test command: set up (idempotent), lint, then the whole suite on the bpy module.
# Extra arguments go to pytest, e.g. tools/test.sh -k lod
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
.venv/bin/ruff check .
.venv/bin/python -m pytest "$@"
