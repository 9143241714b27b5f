#!/usr/bin/env bash
# Sets up .venv and runs every test: the Rust core's (cargo test) and the Python package's (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
. .venv/bin/activate
cargo test -p faultkin
python -m pytest -q
