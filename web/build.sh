#!/usr/bin/env bash
# Builds the page into web/dist/: crates/rrr3-wasm for wasm32-unknown-unknown, its JS glue by
# wasm-bindgen-cli (exactly the wasm-bindgen version of crates/rrr3-wasm/Cargo.lock, cached
# under target/wasm-bindgen-cli), wasm-opt from npm's binaryen when installed, and the page's
# static files. Any static host can serve web/dist/ (web/serve.sh does, on localhost).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
export CARGO_TERM_COLOR=never
# The workspace's target/ (crates/rrr3-wasm/.cargo/config.toml points there too); a
# CARGO_TARGET_DIR given from outside moves both (a cold build measured on its own).
target=${CARGO_TARGET_DIR:-$root/target}

if command -v rustup >/dev/null 2>&1 &&
    ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    echo "== rustup target add wasm32-unknown-unknown"
    rustup target add wasm32-unknown-unknown
fi

# wasm-bindgen-cli must match the wasm-bindgen crate the module was built with.
version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' \
    crates/rrr3-wasm/Cargo.lock)
[ -n "$version" ] || { echo "no wasm-bindgen in crates/rrr3-wasm/Cargo.lock" >&2; exit 1; }
bindgen_root=$target/wasm-bindgen-cli
bindgen=$bindgen_root/bin/wasm-bindgen
if ! [ -x "$bindgen" ] || [ "$("$bindgen" --version | awk '{print $2}')" != "$version" ]; then
    echo "== cargo install wasm-bindgen-cli $version into $bindgen_root"
    # --locked: the CLI's own lock file. Should a crate it pins have been yanked since the
    # release, cargo refuses it; then resolve afresh (same CLI version, compatible deps).
    # A one-off tool that runs for seconds: built at opt-level 1 without LTO, which takes a
    # fraction of the default release build's CPU time (the CI budget is tight).
    export CARGO_PROFILE_RELEASE_OPT_LEVEL=1 CARGO_PROFILE_RELEASE_LTO=false \
        CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 CARGO_PROFILE_RELEASE_DEBUG=false
    cargo install --locked --root "$bindgen_root" wasm-bindgen-cli --version "=$version" ||
        cargo install --root "$bindgen_root" wasm-bindgen-cli --version "=$version"
    unset CARGO_PROFILE_RELEASE_OPT_LEVEL CARGO_PROFILE_RELEASE_LTO \
        CARGO_PROFILE_RELEASE_CODEGEN_UNITS CARGO_PROFILE_RELEASE_DEBUG
fi

echo "== npm ci (web/)"
(cd web && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)

echo "== cargo build --profile wasm --target wasm32-unknown-unknown (crates/rrr3-wasm)"
(cd crates/rrr3-wasm && cargo build --locked --profile wasm --target wasm32-unknown-unknown)
wasm=$target/wasm32-unknown-unknown/wasm/rrr3_wasm.wasm

dist=web/dist
rm -rf "$dist"
mkdir -p "$dist/pkg"
echo "== wasm-bindgen --target web"
"$bindgen" --target web --no-typescript --out-dir "$dist/pkg" "$wasm"

opt=web/node_modules/.bin/wasm-opt
if [ -x "$opt" ]; then
    echo "== wasm-opt -O3 (npm binaryen)"
    # wasm-bindgen's output uses these post-MVP features, which Rust's target enables.
    "$opt" -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
        --enable-mutable-globals --enable-reference-types --enable-multivalue \
        "$dist/pkg/rrr3_wasm_bg.wasm" -o "$dist/pkg/rrr3_wasm_bg.opt.wasm"
    mv "$dist/pkg/rrr3_wasm_bg.opt.wasm" "$dist/pkg/rrr3_wasm_bg.wasm"
else
    echo "   (no wasm-opt: web/node_modules/.bin/wasm-opt is missing; the module is unoptimised by binaryen)"
fi

cp web/index.html web/style.css web/main.js web/worker.js web/plot.js "$dist/"
size=$(stat -c %s "$dist/pkg/rrr3_wasm_bg.wasm")
echo "== wrote $root/$dist (rrr3_wasm_bg.wasm: $size bytes)"
