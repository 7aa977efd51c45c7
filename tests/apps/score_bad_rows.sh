#!/usr/bin/env bash
# score_bad_rows.sh STARFIX OUT_DIR: score reports each row it cannot score (a zero quaternion, a zero covariance, a
# frame that is not there) with its line, scores the others, writes --out with a row for every frame, and exits 1.
set -euo pipefail
starfix=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
"$starfix" render --random 4 --seed 6 --out "$out/frames" 2>/dev/null
"$starfix" process "$out/frames" --mode lis --out "$out/results.csv" 2>/dev/null
# Column numbers from the header, then three rows spoiled (lines 2, 3 and 4 of the file; line 5 stays good).
/usr/bin/python3 - "$out/results.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
h = rows[0]
for c in ("qw", "qx", "qy", "qz"): rows[1][h.index(c)] = "0"
for c in h:
    if c.startswith("cov_"): rows[2][h.index(c)] = "0"
rows[3][h.index("frame")] = "frame_000099.fits"
csv.writer(open(sys.argv[1], "w", newline="")).writerows(rows)
PY
set +e
log=$("$starfix" score --results "$out/results.csv" --frames "$out/frames" --out "$out/score.csv" 2>&1); rc=$?
set -e
fail() { echo "$1"; echo "$log"; exit 1; }
[ "$rc" -eq 1 ] || fail "exit code $rc, expected 1"
grep -q "results.csv:2: quaternion qw..qz has norm 0.000000, not 1 (not scored)" <<<"$log" || fail "no line-2 report"
grep -q "results.csv:3: covariance cov_\*_arcsec2 is not positive definite (not scored)" <<<"$log" || fail "no line-3 report"
grep -q "frame_000099.fits: no such file (not scored)" <<<"$log" || fail "no missing-frame report"
grep -q "3 of 4 rows not scored" <<<"$log" || fail "no count"
grep -Eq "^correct: +1 " <<<"$log" || fail "the good row was not scored"
[ "$(grep -c ',error,' "$out/score.csv")" -eq 3 ] || fail "score.csv lacks the error rows"
echo "ok: bad rows reported by line, the good one scored"
