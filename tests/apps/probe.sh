#!/usr/bin/env bash
# probe.sh STARFIX OUT_DIR: the reliability probe's cases that run in seconds, as one test. Each case is a command
# line with the exit code and the message (an extended regex) it must give; some also check what is left on disk.
# Every case runs (the failures are listed together at the end), so a new probe starts from this list.
set -uo pipefail
starfix=$1; out=$2
data=$(cd "$(dirname "$0")/data" && pwd)
rm -rf "$out"; mkdir -p "$out"
failures=0; cases=0

# run NAME RC REGEX -- ARGS...: starfix ARGS must exit RC and print a line matching REGEX (stdout or stderr).
run() {
  local name=$1 rc=$2 regex=$3; shift 4
  cases=$((cases + 1))
  local log got
  log=$("$starfix" "$@" 2>&1); got=$?
  if [ "$got" -ne "$rc" ] || ! grep -Eq -- "$regex" <<<"$log"; then
    failures=$((failures + 1))
    printf 'FAIL %s: exit %s (expected %s), expected /%s/ in:\n%s\n' "$name" "$got" "$rc" "$regex" "$(tail -5 <<<"$log")"
  fi
}
# check NAME CONDITION...: a condition on what a case left behind.
check() {
  local name=$1; shift
  cases=$((cases + 1))
  if ! "$@"; then failures=$((failures + 1)); echo "FAIL $name: $*"; fi
}
no_tmp_left() { [ -z "$(find "$out" -name '*.tmp*')" ]; }

# Fixtures: two frames, their results, and spoiled copies.
"$starfix" render --random 2 --seed 3 --rasterizer cpu --out "$out/frames" >/dev/null 2>&1 || { echo "render failed"; exit 1; }
"$starfix" process "$out/frames" --mode lis --out "$out/results.csv" >/dev/null 2>&1 || { echo "process failed"; exit 1; }
frame=$out/frames/frame_000000.fits
mkdir -p "$out/bad"
head -c 100000 "$frame" > "$out/bad/truncated.fits"
printf 'time_utc,qw\n2015-01-01T00:00:00,1\n' > "$out/bad/not_fits.fits"
cp "$out/results.csv" "$out/results_copy.csv"
cp -r "$out/frames" "$out/bad_frames_dir" && head -c 100000 "$frame" > "$out/bad_frames_dir/frame_000001.fits"
/usr/bin/python3 - "$out" <<'PY'
import csv, sys
d = sys.argv[1]
rows = list(csv.reader(open(d + "/results.csv")))
h = rows[0]
text = [r[:] for r in rows]; text[1][h.index("qx")] = "north"
csv.writer(open(d + "/results_text.csv", "w", newline="")).writerows(text)
nanq = [r[:] for r in rows]; nanq[1][h.index("qw")] = "nan"
csv.writer(open(d + "/results_nan.csv", "w", newline="")).writerows(nanq)
crlf = open(d + "/results.csv").read().replace("\n", "\r\n")
open(d + "/results_crlf.csv", "w", newline="").write(crlf)
open(d + "/results_bom.csv", "w", newline="", encoding="utf-8-sig").write(open(d + "/results.csv").read())
pose = "2015-01-01T00:00:00,1,0,0,0,7000000,0,0,0,7500,0"
open(d + "/poses_crlf.csv", "w", newline="").write(
    "time_utc,qw,qx,qy,qz,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps\r\n" + pose + "\r\n")
open(d + "/poses_bom_quoted.csv", "w", newline="", encoding="utf-8-sig").write(
    '"time_utc","qw","qx","qy","qz","rx_m","ry_m","rz_m","vx_mps","vy_mps","vz_mps"\n"' +
    pose.replace(",", '","') + '"\n')
PY

# Exit codes: a batch command goes on past a bad item, says how many failed, exits 1.
run detect_bad_frame 1 "1 images, [0-9]+ stars, 1 failed" -- detect "$frame" "$out/bad/truncated.fits" --out "$out/d1.csv"
check detect_bad_frame_row grep -Eq "truncated.fits,.*,error,.*truncated: 100000 bytes of the" "$out/d1.csv"
run process_bad_frame 1 "1 of 2 frames solved, 1 unreadable" -- process "$frame" "$out/bad/not_fits.fits" --mode lis --out "$out/p1.csv"
check process_bad_frame_message grep -q "not a FITS file (it does not begin with SIMPLE  =)" "$out/p1.csv"
run process_missing_path 1 "1 of 2 frames solved, 1 unreadable" -- process "$frame" "$out/none.fits" --mode lis --out "$out/p2.csv"
run detect_missing_path 1 "1 failed" -- detect "$out/none.fits" "$frame" --out "$out/d2.csv"
run score_truncated_frame 1 "1 of 2 rows not scored" -- score --results "$out/results.csv" --frames "$out/bad_frames_dir"
run render_both_sources 2 "exactly one of --poses FILE or --random N" -- render --random 1 --poses "$out/poses_crlf.csv" --out "$out/r0"
run render_neither_source 2 "exactly one of --poses FILE or --random N" -- render --out "$out/r0"

# No output replaces an input; nothing half-written is left.
run process_out_is_frame 2 "is one of the inputs" -- process "$out/frames" --out "$frame"
run score_out_is_results 2 "is one of the inputs" -- score --results "$out/results_copy.csv" --frames "$out/frames" --out "$out/results_copy.csv"
check score_out_kept cmp -s "$out/results.csv" "$out/results_copy.csv"
printf 'my notes, not a database\n' > "$out/notes.txt"; cp "$out/notes.txt" "$out/notes.orig"
run pattern_db_foreign 1 "notes.txt: is text beginning 'my notes, not a database', not a starfix pattern database: not overwritten" -- process "$out/frames" --pattern-db "$out/notes.txt" --out "$out/p3.csv"
check pattern_db_foreign_kept cmp -s "$out/notes.txt" "$out/notes.orig"
cp "$frame" "$out/image.fits"
run pattern_db_is_a_frame 1 "image.fits: is a FITS file, not a starfix pattern database" -- process "$out/frames" --pattern-db "$out/image.fits" --out "$out/p4.csv"
check pattern_db_frame_kept cmp -s "$out/image.fits" "$frame"
# A full disk, made by a file-size limit of 0 (writes fail with EFBIG; SIGXFSZ ignored so that they return).
full_disk() { (trap '' XFSZ; ulimit -f 0; "$starfix" "$@"); }
cases=$((cases + 1)); log=$(full_disk score --results "$out/results.csv" --frames "$out/frames" --out "$out/full/score.csv" 2>&1)
if [ $? -ne 1 ] || ! grep -q "score.csv: cannot write" <<<"$log" || [ -e "$out/full/score.csv" ]; then
  failures=$((failures + 1)); echo "FAIL score_full_disk: $log"; fi
cases=$((cases + 1)); log=$(full_disk detect "$frame" --out "$out/full/d.csv" 2>&1)
if [ $? -ne 1 ] || ! grep -q "d.csv: cannot write" <<<"$log" || [ -e "$out/full/d.csv" ]; then
  failures=$((failures + 1)); echo "FAIL detect_full_disk: $log"; fi
cases=$((cases + 1)); log=$(full_disk render --random 1 --rasterizer cpu --out "$out/full/r" 2>&1)
if [ $? -ne 1 ] || ! grep -q "index.csv: cannot write" <<<"$log" || [ -e "$out/full/r/frame_000000.fits" ]; then
  failures=$((failures + 1)); echo "FAIL render_full_disk: $log"; fi
check full_disk_no_tmp no_tmp_left

# Nonsense refused with its name; ordinary files read.
run seed_negative 2 "--seed" -- render --random 1 --seed -1 --out "$out/r1"
run mag_max_nan 2 "'nan' is not a number" -- render --random 1 --mag-max nan --out "$out/r1"
run results_text_number 1 "results_text.csv:2: .*qx.*'north'" -- score --results "$out/results_text.csv" --frames "$out/frames"
run results_nan_quaternion 1 "results_nan.csv:2: .*(not scored)" -- score --results "$out/results_nan.csv" --frames "$out/frames"
run results_crlf 0 "correct: +2 " -- score --results "$out/results_crlf.csv" --frames "$out/frames"
run results_bom 0 "correct: +2 " -- score --results "$out/results_bom.csv" --frames "$out/frames"
run poses_crlf 0 "1 rendered, 0 already complete, 0 failed" -- render --poses "$out/poses_crlf.csv" --rasterizer cpu --out "$out/r2"
run poses_bom_quoted 0 "1 rendered, 0 already complete, 0 failed" -- render --poses "$out/poses_bom_quoted.csv" --rasterizer cpu --out "$out/r3"
run unknown_command 2 "unknown command 'rendr'" -- rendr
run sensor_key_typo 1 "unknown key 'optics.sigma'" -- render --random 1 --set optics.sigma=1 --out "$out/r4"

# --random N streams its poses: the first frames come at once whatever N (each pose from the seed and its index).
cases=$((cases + 1))
"$starfix" render --random 10000000 --rasterizer cpu --out "$out/many" >/dev/null 2>&1 &
renderer=$!
for _ in $(seq 200); do [ -e "$out/many/frame_000001.fits" ] && break; sleep 0.1; done
kill "$renderer" 2>/dev/null; wait "$renderer" 2>/dev/null
if [ ! -e "$out/many/frame_000001.fits" ]; then failures=$((failures + 1)); echo "FAIL random_streams: no frame in 20 s"; fi

echo "probe: $cases cases, $failures failed"
[ "$failures" -eq 0 ]
