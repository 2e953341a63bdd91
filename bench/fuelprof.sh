#!/usr/bin/env bash
# Fuel profile of the plugin in wasmi, region by region (see bench/fuelprof/src/main.rs).
#
#   bash bench/fuelprof.sh [OPTIONS_JSON] [TOP] [MODEL]
#
# Builds the plugin with function names (the same wasm-opt flags as
# scripts/build.sh, plus -g), a copy of wasmi 0.51.5 patched to count each
# fuel charge and each instruction run (bench/fuelprof/wasmi-profile.patch,
# under target/fuelprof),
# and the profiler; then profiles the bunny's render of a cached model.
# FUELPROF_FIRST=1: the first call. FUELPROF_DUMP=FILE: the top regions'
# wasmi instructions. FUELPROF_PAID=FILE: what the regions charged for code
# that did not run pay for. Needs wasm-opt (scripts/build.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
options=${1:-'{"up":[0,1,0]}'}
top=${2:-40}
model=${3:-../shared/models/bunny.obj}

wasmi_src=$(ls -d "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/wasmi-0.51.5 2>/dev/null | head -1 || true)
if [ -z "$wasmi_src" ]; then
  cargo fetch -q
  wasmi_src=$(ls -d "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/wasmi-0.51.5 | head -1)
fi
# (Again when the copy predates the patch's instruction counts.)
if ! grep -qs FUEL_MAPS target/fuelprof/wasmi/src/profile.rs; then
  rm -rf target/fuelprof/wasmi
  mkdir -p target/fuelprof
  cp -r "$wasmi_src" target/fuelprof/wasmi
  patch -s -d target/fuelprof/wasmi -p1 < bench/fuelprof/wasmi-profile.patch
fi
CARGO_TARGET_DIR=target/fuelprof/build cargo build -q --release --manifest-path bench/fuelprof/Cargo.toml 2>&1 | grep -E "^error" -A8 || true

cargo build -q --profile wasm --target wasm32-unknown-unknown --no-default-features --features typst-plugin
wasm-opt -g --flatten --rereloop -O4 --one-caller-inline-max-function-size=5000 -O4 \
  --enable-bulk-memory --enable-sign-ext --enable-mutable-globals \
  --enable-nontrapping-float-to-int --enable-multivalue --enable-reference-types \
  --enable-simd target/wasm32-unknown-unknown/wasm/maquette.wasm -o target/fuelprof/maquette-named.wasm
target/fuelprof/build/release/fuelprof target/fuelprof/maquette-named.wasm "$model" "$options" "$top"
