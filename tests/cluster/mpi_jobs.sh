#!/usr/bin/env bash
# MPI jobs write what one process writes, and a killed job is completed by --resume on another number of ranks.
#  1. `mpirun -n 3 starfix nav` (6 trials, constrained SINS) and `starfix nav`: every output byte for byte, summary.csv's seconds aside.
#  2. `mpirun -n 3 starfix e2e` (4 trials) and `starfix e2e`: the same, frames.csv's render_ms/process_ms aside.
#  3. `mpirun -n 3 starfix render` (8 frames) and `process --mode lis`: the same frame files and CSV rows, in order.
#  4. A trial that fails (its file cannot be written: a folder stands in its place) is reported with the rank and
#     host that ran it, the others are saved, and the job exits non-zero saying to resume.
#  5. A 2-rank e2e job, one rank killed (SIGKILL) once the first trial is saved; `mpirun -n 3 ... --resume` runs only
#     the missing trials, and its outputs are those of step 2's single process.
# Usage: mpi_jobs.sh STARFIX WORK_DIR
set -euo pipefail
starfix=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
# Open MPI refuses root unless told (CI runs as root); nothing else is set.
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
fail() { echo "mpi_jobs: $*"; exit 1; }
export STARFIX_SCRIPTS=$work/no-plots  # plots are not what is compared: skip matplotlib (2 s a run)

same() {  # same DIR_A DIR_B FILE [columns]: the file alike in both (only the given CSV columns when named)
  local a=$1/$3 b=$2/$3
  [ -f "$a" ] && [ -f "$b" ] || fail "$3 missing in $1 or $2"
  if [ -n "${4:-}" ]; then
    cmp -s <(cut -d, -f"$4" "$a") <(cut -d, -f"$4" "$b") || fail "$3 differs between $1 and $2"
  else
    cmp -s "$a" "$b" || fail "$3 differs between $1 and $2"
  fi
}
same_e2e() {
  same "$1" "$2" summary.csv 1-28
  same "$1" "$2" frames.csv 1-14
  for f in timeseries final consistency trial0; do same "$1" "$2" "${f}_images_rcns_on.csv"; done
  same "$1" "$2" refraction_errors.csv
  same "$1" "$2" truth.csv
}

nav=(nav --case sins --constraint on --trials 6 --seed 4)
"$starfix" "${nav[@]}" --out "$work/nav1" > /dev/null 2>&1
mpirun -n 3 --oversubscribe "$starfix" "${nav[@]}" --out "$work/nav3" > "$work/nav3.log" 2>&1 ||
  { cat "$work/nav3.log"; fail "nav on 3 ranks failed"; }
same "$work/nav1" "$work/nav3" summary.csv 1-28
for f in timeseries_sins_on.csv final_sins_on.csv consistency_sins_on.csv trial0_sins_on.csv truth.csv; do
  same "$work/nav1" "$work/nav3" "$f"
done

"$starfix" render --random 8 --seed 3 --out "$work/frames1" > /dev/null 2>&1
mpirun -n 3 --oversubscribe "$starfix" render --random 8 --seed 3 --out "$work/frames3" > "$work/render3.log" 2>&1 ||
  { cat "$work/render3.log"; fail "render on 3 ranks failed"; }
for f in $(cd "$work/frames1" && ls); do same "$work/frames1" "$work/frames3" "$f"; done
"$starfix" process "$work/frames1" --mode lis --out "$work/p1.csv" --stars-out "$work/s1.csv" > /dev/null 2>&1
mpirun -n 3 --oversubscribe "$starfix" process "$work/frames1" --mode lis --out "$work/p3.csv" --stars-out "$work/s3.csv" \
  > "$work/process3.log" 2>&1 || { cat "$work/process3.log"; fail "process on 3 ranks failed"; }
cmp -s <(cut -d, -f1-19,22- "$work/p1.csv") <(cut -d, -f1-19,22- "$work/p3.csv") || fail "process rows differ (timing aside)"
cmp -s "$work/s1.csv" "$work/s3.csv" || fail "process --stars-out differs"

window='windows=[{start_s: 1000.0, end_s: 1002.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}]'
# Few calibration frames: every rank takes them (256 darks and 64 flats cost 5 s a process).
e2e=(e2e --case rcns --constraint on --trials 4 --seed 9 --no-simulated --set "$window"
     --set star_sensor.images.calibration_darks=8 --set star_sensor.images.calibration_flats=4)
"$starfix" "${e2e[@]}" --out "$work/e2e1" > /dev/null 2>&1
mpirun -n 3 --oversubscribe "$starfix" "${e2e[@]}" --out "$work/e2e3" > "$work/e2e3.log" 2>&1 ||
  { cat "$work/e2e3.log"; fail "e2e on 3 ranks failed"; }
same_e2e "$work/e2e1" "$work/e2e3"

mkdir -p "$work/faulty/trials/trial_0001.csv"
if mpirun -n 2 --oversubscribe "$starfix" "${e2e[@]}" --out "$work/faulty" > "$work/faulty.log" 2>&1; then
  fail "a job with a failed trial exited 0"
fi
grep -q "e2e: trial 1 failed on rank [01] (.*):" "$work/faulty.log" || { cat "$work/faulty.log"; fail "no report of trial 1"; }
grep -q "run the same command with --resume" "$work/faulty.log" || { cat "$work/faulty.log"; fail "no advice to resume"; }
[ "$(ls "$work/faulty/trials" | grep -c '^trial_000[023]\.csv$')" -eq 3 ] || fail "the other trials were not saved"

mpirun -n 2 --oversubscribe "$starfix" "${e2e[@]}" --out "$work/killed" > "$work/killed.log" 2>&1 &
launcher=$!
for _ in $(seq 600); do  # the first saved trial (at most 60 s)
  ls "$work/killed/trials/"trial_*.csv > /dev/null 2>&1 && break
  sleep 0.1
done
victim=""  # the job's rank-1 process: its environment names the rank, its command line the output folder
for pid in $(pgrep -f -- "--out $work/killed" || true); do
  if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1"; then victim=$pid; fi
done
[ -n "$victim" ] || { cat "$work/killed.log"; fail "no rank-1 process found"; }
kill -9 "$victim"
if wait "$launcher"; then fail "the job with a killed rank exited 0"; fi
saved=$(ls "$work/killed/trials/" | grep -c '^trial_.*\.csv$' || true)
[ "$saved" -lt 4 ] || fail "all 4 trials were saved before the kill"
mpirun -n 3 --oversubscribe "$starfix" "${e2e[@]}" --resume --out "$work/killed" > "$work/resumed.log" 2>&1 ||
  { cat "$work/resumed.log"; fail "the resumed job failed"; }
grep -q "$saved resumed" "$work/resumed.log" || { cat "$work/resumed.log"; fail "expected $saved resumed trials"; }
same_e2e "$work/e2e1" "$work/killed"
echo "mpi_jobs: nav, e2e, render and process on 3 ranks wrote what one process writes; a failed trial reported; killed after $saved of 4 trials, resumed on 3 ranks alike"
