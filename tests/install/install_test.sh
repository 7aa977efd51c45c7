#!/usr/bin/env bash
# The installed package: `cmake --install` into a fresh prefix, examples/consumer built against it with
# find_package(starfix), the consumer renders and solves a frame, and the installed command runs from another
# folder with nothing of the source or build tree on its search path (only the catalogue, which `make catalog`
# built, is taken from the install).
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/starfix lib/cmake/starfix/starfixConfig.cmake lib/cmake/starfix/starfixConfigVersion.cmake \
         include/starfix/pipeline/attitude_pipeline.hpp share/starfix/assets/sensors/default.yaml \
         share/starfix/scripts/plot_nav.py share/starfix/data/catalog_v8.fits; do
  [ -e "$prefix/$f" ] || { echo "install_test: $prefix/$f was not installed"; exit 1; }
done
cmake -S "$source/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
# The build's pattern database (beside its catalogue) spares the consumer a rebuild; the name follows the sensor.
db=$(ls "$build"/data/patterns_*.db 2>/dev/null | head -1 || true)
"$work/consumer/render_and_solve" "$prefix/share/starfix/assets/sensors/default.yaml" \
  "$prefix/share/starfix/data/catalog_v8.fits" 83.8 -5.4 30 $db
# The installed command, from another folder: assets, scripts and catalogue found beside itself.
cd "$work"
env -u STARFIX_CATALOG -u STARFIX_ASSETS -u STARFIX_SCRIPTS "$prefix/bin/starfix" info | grep -q "TT-UTC = 67.184 s"
env -u STARFIX_CATALOG -u STARFIX_ASSETS -u STARFIX_SCRIPTS "$prefix/bin/starfix" nav --case sins --constraint on \
  --trials 1 --out "$work/nav" | grep "constrained SINS | 1 |"
# The installed Python module, from the prefix alone (not the build tree's), renders and solves a frame.
if [ -d "$build/python/starfix" ]; then
  site=$prefix/lib/python3/dist-packages
  [ -e "$site/starfix/__init__.pyi" ] || { echo "install_test: $site/starfix/__init__.pyi was not installed"; exit 1; }
  env -u STARFIX_CATALOG -u STARFIX_ASSETS PYTHONPATH="$site" STARFIX_TEST_DB="$db" /usr/bin/python3 - "$prefix" <<'PY'
import os, sys
import starfix
prefix = sys.argv[1]
assert starfix.__file__.startswith(prefix), starfix.__file__
sensor, catalog = starfix.Sensor(), starfix.Catalog()
assert sensor.path.startswith(prefix) and catalog.path.startswith(prefix), (sensor.path, catalog.path)
q = starfix.random_poses(1, 2, "2015-01-01T00:00:00")["q_i_s"][0]
frame = starfix.render(sensor, catalog, q, None, None, "2015-01-01T00:00:00", seed=3)
solution = starfix.Pipeline(sensor, catalog, pattern_db=os.environ["STARFIX_TEST_DB"] or None).process(frame)
error = starfix.attitude_error_arcsec(solution.q_i_s, q)
assert solution.ok and abs(error).max() < 5, (solution.status, error)
print("install_test: python module from", os.path.dirname(starfix.__file__), "solved a frame")
PY
fi
echo "install_test: installed, consumer built and solved, installed command ran from $work"
