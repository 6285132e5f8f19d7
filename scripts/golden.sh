#!/usr/bin/env bash
# Renders every example (and scripts/golden/*.toml) small and fast through
# both preprocesses and both renderers, and saves each .tpsol, image and
# export, so that a restructuring can be shown to change no output:
#
#   scripts/golden.sh record DIR   # before: writes DIR/*
#   scripts/golden.sh check DIR    # after: re-renders into DIR.new, compares
#
# Outputs are compared byte for byte (sha256). The binary is
# target/release/twopass (built here first).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?usage: scripts/golden.sh record|check DIR}
dir=${2:?usage: scripts/golden.sh record|check DIR}
cargo build --release -q
bin=target/release/twopass
out=$dir
if [ "$mode" = check ]; then out="$dir.new"; fi
rm -rf "$out"; mkdir -p "$out"

run() { # name, then twopass arguments
    local name=$1; shift
    if ! "$bin" -q "$@" >"$out/$name.log" 2>&1; then
        echo "golden: $name failed: $(tail -1 "$out/$name.log")" >&2
    fi
}

for scene in examples/*/*.toml scripts/golden/*.toml; do
    key=$(echo "$scene" | sed 's|^examples/||; s|^scripts/golden/|golden-|; s|/|-|g; s|\.toml$||')
    run "$key.solve" solve "$scene" -o "$out/$key.tpsol"
    run "$key.render" render "$out/$key.tpsol" --width 64 --height 48 --spp 16 --edge-spp 16 -o "$out/$key.exr"
    run "$key.diffuse" render "$out/$key.tpsol" --width 64 --height 48 --diffuse-only -o "$out/$key.diffuse.exr"
    run "$key.export" export "$out/$key.tpsol" -o "$out/$key.glb"
    run "$key.pt" render "$scene" --method pathtrace --width 32 --height 24 --spp 4 -o "$out/$key.pt.exr"
done
# The other preprocess on scenes small enough for both.
for scene in examples/cornell-box/scene.toml examples/daylight-room/scene.toml \
    examples/glass/scene.toml scripts/golden/lights.toml; do
    key=$(echo "$scene" | sed 's|^examples/||; s|^scripts/golden/|golden-|; s|/|-|g; s|\.toml$||').raycast
    run "$key.solve" solve "$scene" --preprocess raycast --light-samples 16 --gather-rays 32 -o "$out/$key.tpsol"
    run "$key.render" render "$out/$key.tpsol" --width 64 --height 48 --spp 16 --edge-spp 16 -o "$out/$key.exr"
done
run gltf-cornell.render render tests/data/gltf/cornell.glb --width 48 --height 48 --spp 4 -o "$out/gltf-cornell.exr"
run gltf-instancing.render render tests/data/gltf/instancing.glb --width 48 --height 48 --spp 4 -o "$out/gltf-instancing.exr"
run cornell-adaptive.solve solve examples/cornell-box/scene.toml --adaptive 2 -o "$out/cornell-adaptive.tpsol"

# A .tpsol records how long each stage took: those fields (and the header,
# whose checksum covers them) are left out of its hash.
{
    (cd "$out" && sha256sum ./*.exr ./*.glb)
    for f in "$out"/*.tpsol; do
        h=$(tail -n +2 "$f" | sed -E 's/"seconds_[a-z_]+":[0-9.e+-]+,?//g' | sha256sum | cut -d' ' -f1)
        echo "$h  ./$(basename "$f")"
    done
} | sort -k2 >"$out.sha256"
echo "golden: $(wc -l <"$out.sha256") outputs in $out" >&2
if [ "$mode" = check ]; then
    if diff "$dir.sha256" "$out.sha256"; then
        echo "golden: every output byte-identical" >&2
    else
        echo "golden: outputs differ (lines above: < before, > after)" >&2
        exit 1
    fi
fi
