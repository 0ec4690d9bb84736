#!/usr/bin/env bash
# The test command: set up (idempotent), lint, then the whole suite on the bpy module.
# Extra arguments go to pytest, e.g. tools/test.sh -k lod
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
.venv/bin/ruff check .
.venv/bin/python tools/build_extension.py >/dev/null  # fetches the bundled wheels; the tests stay offline
.venv/bin/python -m pytest "$@"
