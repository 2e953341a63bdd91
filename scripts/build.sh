#!/usr/bin/env bash
# Builds Maquette: the Typst plugin (typst/maquette.wasm), the CLI, and examples/quickstart.pdf.
#
#   bash scripts/build.sh         everything
#   bash scripts/build.sh wasm    only the plugin, copied to typst/maquette.wasm
#
# Installs what is missing: the wasm32-unknown-unknown target (rustup) and the
# PyPI `typst` package (pip) that renders the example, and Binaryen's wasm-opt
# (Debian package `binaryen`, apt-get) that optimises the plugin: wasm-opt -O4
# cuts the bunny's render of a cached model from 50.3 to 40.8 M wasmi fuel
# (parse+render 160.5 → 133.5 M) and the module from 973 to 838 KB (Binaryen
# 108). Without it the plugin still works, only slower: the script says so.
# WASM_OPT=path picks another wasm-opt.
set -euo pipefail
cd "$(dirname "$0")/.."

what=${1:-all}
case "$what" in all|wasm) ;; *) echo "usage: $0 [all|wasm]" >&2; exit 2 ;; esac

target_dir=$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "== installing the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

echo "== building the Typst plugin"
cargo build --profile wasm --target wasm32-unknown-unknown --no-default-features --features typst-plugin
wasm="$target_dir/wasm32-unknown-unknown/wasm/maquette.wasm"
wasm_opt=${WASM_OPT:-wasm-opt}
if ! command -v "$wasm_opt" >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
  echo "== installing wasm-opt (Debian package binaryen)"
  sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo -n"
  $sudo apt-get install -y -qq binaryen >/dev/null 2>&1 ||
    { $sudo apt-get update -qq >/dev/null 2>&1 && $sudo apt-get install -y -qq binaryen >/dev/null 2>&1; } || true
fi
if command -v "$wasm_opt" >/dev/null 2>&1; then
  # The features the plugin is built with (Rust's wasm32 defaults and +simd128,
  # see .cargo/config.toml), all supported by wasmi. No fast-math: output stays
  # byte-identical to the native renderer (tests/wasm.rs).
  # --one-caller-inline-max-function-size: Binaryen inlines every function
  # that has one caller, however large, and wasmi then runs (and translates,
  # 7 fuel a byte, on the first call) a few giant functions. Keeping those of
  # over 5000 instructions apart: bunny 500² render of a cached model 24.4 →
  # 23.2 M fuel, first call 38.8 → 37.3 M, 2000² 195.4 → 181.9 M, aa 4
  # 153.9 → 140.1 M (300: 24.5 M render; 2000–10000 all 23.2 M).
  # --flatten --rereloop first: Binaryen rebuilds each function's control
  # flow from its basic blocks before -O4, and what comes out has fewer
  # wasm `block`s whose skipped code wasmi charges on entry: bunny 500²
  # render of a cached model 12.92 → 12.57 M fuel, first call 22.57 →
  # 21.40 M, 2000² 105.27 → 104.98 M (-O4 before them too: 13.40 M;
  # --converge: 12.91 M at twice the build time).
  # A second -O4 after them: 500² 12.240 → 12.216 M, first call 21.07 →
  # 21.03 M, 2000² 95.85 → 95.43 M, aa 4 76.97 → 76.44 M (a third: 12.250 M;
  # --flatten --rereloop again before it: 12.93 M).
  "$wasm_opt" --flatten --rereloop -O4 --one-caller-inline-max-function-size=5000 -O4 \
    --enable-bulk-memory --enable-sign-ext --enable-mutable-globals \
    --enable-nontrapping-float-to-int --enable-multivalue --enable-reference-types \
    --enable-simd "$wasm" -o typst/maquette.wasm
else
  echo "warning: wasm-opt not found and could not be installed: typst/maquette.wasm is unoptimised (about 20% slower in Typst)" >&2
  cp "$wasm" typst/maquette.wasm
fi
echo "typst/maquette.wasm: $(wc -c < typst/maquette.wasm) bytes"

[ "$what" = wasm ] && exit 0

echo "== building the CLI"
cargo build --release --bin maquette
echo "CLI: $target_dir/release/maquette"

echo "== rendering examples/quickstart.typ"
# PyPI typst 0.14.2 embeds Typst 0.14.0, older than the package's minimum
# (compiler = "0.14.2"); 0.14.8 embeds 0.14.2.
python3 -c 'import sys, typst; sys.exit(tuple(map(int, typst.__version__.split(".")[:3])) < (0, 14, 8))' 2>/dev/null ||
  python3 -m pip install --quiet 'typst>=0.14.8'
python3 scripts/typst_compile.py examples/quickstart.typ -o examples/quickstart.pdf
echo "examples/quickstart.pdf written"
