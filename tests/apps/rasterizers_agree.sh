#!/usr/bin/env bash
# rasterizers_agree.sh STARFIX OUT_DIR: the same frames (render --random 20 --seed 1) drawn by EGL on Mesa's
# surfaceless platform and by OSMesa are the same files byte for byte (both run llvmpipe here: the same uint16
# pixels, header and truth table); the command says which backend drew.
set -euo pipefail
starfix=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
for backend in egl osmesa; do
  "$starfix" render --random 20 --seed 1 --rasterizer "$backend" --out "$out/$backend" 2>"$out/$backend.log"
  grep -q "^rasterizer: $backend (" "$out/$backend.log" || { echo "no 'rasterizer: $backend' line:"; cat "$out/$backend.log"; exit 1; }
done
n=0
for f in "$out"/osmesa/frame_*.fits; do
  cmp "$f" "$out/egl/$(basename "$f")" || { echo "egl and osmesa differ: $(basename "$f")"; exit 1; }
  n=$((n + 1))
done
[ "$n" -eq 20 ] || { echo "expected 20 frames, found $n"; exit 1; }
echo "ok: $n frames identical from egl and osmesa"
