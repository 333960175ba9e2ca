"""Regenerate the committed model folder ``assets/`` from the parameter presets.

python scripts/regen/build_model.py           # write assets/bicycle.xml and assets/scene.xml
python scripts/regen/build_model.py --check   # exit 1 if the committed files are stale
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from bikesim.mechanism.parameters import PROTOTYPE
from bikesim.model import write_assets
from bikesim.model.names import ASSETS_DIR
from bikesim.model.unmanned import write_unmanned_assets
from bikesim.parameters import BENCHMARK, CRESCENDO


def write_all(folder: str | Path) -> list[Path]:
    """The benchmark bicycle and the unmanned bicycle (Crescendo + the design study's prototype
    mechanism, ``UnmannedBicycle-v1``'s default)."""
    return write_assets(BENCHMARK, folder) + write_unmanned_assets(CRESCENDO, PROTOTYPE, folder)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    if not args.check:
        for path in write_all(ASSETS_DIR):
            print(f"wrote {path.relative_to(ASSETS_DIR.parent)}")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        stale = [
            fresh.name
            for fresh in write_all(tmp)
            if not (ASSETS_DIR / fresh.name).exists()
            or (ASSETS_DIR / fresh.name).read_text() != Path(fresh).read_text()
        ]
    if stale:
        print(f"stale: {', '.join(stale)}; run python scripts/regen/build_model.py", file=sys.stderr)
        return 1
    print("assets are current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
