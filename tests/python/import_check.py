"""Checks that the interpreter running it imports regrasp from PACKAGE_DIR (the build's python/
directory), with no PYTHONPATH: the venv's regrasp.pth points there.

Usage: import_check.py PACKAGE_DIR
"""
import os
import pathlib
import sys

assert "PYTHONPATH" not in os.environ, "run without PYTHONPATH"
import regrasp  # noqa: E402

found = pathlib.Path(regrasp.__file__).resolve().parent.parent
want = pathlib.Path(sys.argv[1]).resolve()
if found != want:
    sys.exit(f"import_check: regrasp comes from {found}, not {want}")
from regrasp import plan_status_t  # noqa: E402  (the LCM types come with the package)
assert plan_status_t.decode(plan_status_t().encode()).state == 0
print(f"import_check: regrasp {regrasp.__version__} from {found}, with its LCM types")
