#!/usr/bin/env bash
# Runs every test: builds the plugin, `cargo test` (unit, snapshot, wasm parity), then the Typst integration tests.
#
# Installs what is missing: the wasm32 target (rustup) and the PyPI packages
# `typst` and `pytest` (pip). Exits non-zero on the first failing stage.
set -euo pipefail
cd "$(dirname "$0")/.."

# The wasm tests and the Typst tests use the plugin built from this source.
bash scripts/build.sh wasm
if ! git diff --quiet -- typst/maquette.wasm 2>/dev/null; then
  echo "note: typst/maquette.wasm differs from the committed one; commit the rebuilt plugin with the change." >&2
fi

echo "== cargo test (the plugin's own unit tests, src/plugin.rs, among them)"
cargo test --all-targets

echo "== Typst integration tests"
# PyPI typst 0.14.2 embeds Typst 0.14.0, older than the package's minimum
# (compiler = "0.14.2"); 0.14.8 embeds 0.14.2.
python3 -c 'import sys, typst; sys.exit(tuple(map(int, typst.__version__.split(".")[:3])) < (0, 14, 8))' 2>/dev/null ||
  python3 -m pip install --quiet 'typst>=0.14.8'
python3 -c 'import pytest' 2>/dev/null || python3 -m pip install --quiet pytest
python3 -m pytest tests/typst -q -p no:cacheprovider
