#!/usr/bin/env bash
# resume_cut_frame.sh STARFIX OUT_DIR: a frame cut short under its final name (a full disk, a copy) or changed since
# is rendered again by --resume, not kept; whole frames are kept; the result equals a fresh render byte for byte.
set -euo pipefail
starfix=$1; out=$2
rm -rf "$out" "$out.fresh"
"$starfix" render --random 3 --seed 4 --out "$out" 2>/dev/null
"$starfix" render --random 3 --seed 4 --out "$out.fresh" 2>/dev/null
head -c 1000000 "$out/frame_000001.fits" > "$out/cut" && mv "$out/cut" "$out/frame_000001.fits"
printf '\x55' | dd of="$out/frame_000002.fits" bs=1 seek=20000 conv=notrunc status=none  # one pixel byte changed
log=$("$starfix" render --random 3 --seed 4 --out "$out" --resume 2>&1)
grep -q "2 rendered (2 of them again: not whole), 1 already complete, 0 failed" <<<"$log" || { echo "$log"; exit 1; }
grep -q "frame_000001.fits was not whole, rendered again: primary HDU: truncated: 1000000 bytes of the" <<<"$log" ||
  { echo "$log"; exit 1; }
grep -q "frame_000002.fits was not whole, rendered again: image: the data differ from its DATASUM" <<<"$log" ||
  { echo "$log"; exit 1; }
for k in 0 1 2; do cmp "$out/frame_00000$k.fits" "$out.fresh/frame_00000$k.fits"; done
[ -z "$(find "$out" -name '*.tmp')" ] || { echo "temporary files left"; exit 1; }
# Frames kept from the earlier run do not count in the progress line's rate: none of their lines has one.
rm "$out/frame_000002.fits"
log=$("$starfix" render --random 3 --seed 4 --out "$out" --resume 2>&1)
grep -q "1 rendered, 2 already complete, 0 failed" <<<"$log" || { echo "$log"; exit 1; }
if grep -E "render: [12]/3 .*(/s|each)" <<<"$log"; then echo "a kept frame counted in the rate"; exit 1; fi
echo "ok: cut and changed frames rendered again, identical to a fresh run"
