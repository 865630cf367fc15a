"""``python -m gradelib.checks --regenerate``: rewrite :mod:`gradelib._sealed` from the reference implementations."""

import sys

from . import SEALED_PATH, sealed_source

if sys.argv[1:] == ["--regenerate"]:
    SEALED_PATH.write_text(sealed_source())
    print(f"wrote {SEALED_PATH}")
else:
    print("usage: python -m gradelib.checks --regenerate")
    sys.exit(2)
