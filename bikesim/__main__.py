"""``python -m bikesim``: the ``bikesim`` command line (see :mod:`bikesim.cli`)."""

from bikesim.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
