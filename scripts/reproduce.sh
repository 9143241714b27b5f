#!/usr/bin/env bash
# Sets up .venv and runs the main job: the reproduction report of both papers on the built-in
# robots, written to report/ (open report/index.html in a browser). Extra arguments go to
# `faultkin reproduce` (e.g. `--out DIR`, `english-maciejewski`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
. .venv/bin/activate
faultkin reproduce "$@"
