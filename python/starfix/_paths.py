"""Where the module finds its default files (sensor, scenario, catalogue), like the `starfix` command.

Relative to the package: installed, <prefix>/lib/python3/dist-packages/starfix finds <prefix>/share/starfix; in
the build tree, build/python/starfix finds build/share/starfix (links to the source's assets) and build/data
(the catalogue `make catalog` builds). STARFIX_ASSETS and STARFIX_CATALOG override, as for the command.
"""
import os
from pathlib import Path

_HERE = Path(os.path.abspath(__file__)).parent


def _roots():
    """The folders above the package, nearest first."""
    return list(_HERE.parents)


def assets_dir() -> str:
    """The assets folder: $STARFIX_ASSETS, else the first share/starfix/assets above the package."""
    env = os.environ.get("STARFIX_ASSETS")
    if env:
        return env
    for root in _roots():
        candidate = root / "share" / "starfix" / "assets"
        if candidate.is_dir():
            return str(candidate)
    raise FileNotFoundError(f"starfix assets not found above {_HERE} (set STARFIX_ASSETS to the assets folder)")


def default_sensor_path() -> str:
    """assets/sensors/default.yaml."""
    return os.path.join(assets_dir(), "sensors", "default.yaml")


def default_scenario_path() -> str:
    """assets/scenarios/default.yaml."""
    return os.path.join(assets_dir(), "scenarios", "default.yaml")


def default_catalog_path() -> str:
    """$STARFIX_CATALOG, else share/starfix/data/catalog_v8.fits (installed) or data/catalog_v8.fits (build tree)."""
    env = os.environ.get("STARFIX_CATALOG")
    if env:
        return env
    looked = []
    for root in _roots():
        for candidate in (root / "share" / "starfix" / "data" / "catalog_v8.fits", root / "data" / "catalog_v8.fits"):
            looked.append(str(candidate))
            if candidate.is_file():
                return str(candidate)
    raise FileNotFoundError(
        "starfix catalogue catalog_v8.fits not found above "
        f"{_HERE}: build it with `make catalog`, or set STARFIX_CATALOG, or pass a path")
