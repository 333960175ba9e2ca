"""Regenerate the committed vehicle models ``assets/vehicles/`` from the presets.

python scripts/regen/build_vehicles.py           # write assets/vehicles/<kind>.xml and scene_<kind>.xml
python scripts/regen/build_vehicles.py --check   # exit 1 if the committed files are stale
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from bikesim.vehicles.model import write_vehicle_assets
from bikesim.vehicles.names import VEHICLE_ASSETS_DIR
from bikesim.vehicles.parameters import VEHICLE_PRESETS


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    if not args.check:
        VEHICLE_ASSETS_DIR.mkdir(parents=True, exist_ok=True)
        for path in write_vehicle_assets(VEHICLE_PRESETS, VEHICLE_ASSETS_DIR):
            print(f"wrote {path.relative_to(VEHICLE_ASSETS_DIR.parent.parent)}")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        stale = [
            fresh.name
            for fresh in write_vehicle_assets(VEHICLE_PRESETS, tmp)
            if not (VEHICLE_ASSETS_DIR / fresh.name).exists()
            or (VEHICLE_ASSETS_DIR / fresh.name).read_text(encoding="utf-8")
            != Path(fresh).read_text(encoding="utf-8")
        ]
    if stale:
        print(f"stale: {', '.join(stale)}; run python scripts/regen/build_vehicles.py", file=sys.stderr)
        return 1
    print("vehicle assets are current")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
