#!/usr/bin/env python3
"""regrasp-plot's entry point (build/bin/regrasp-plot runs this file): plotting.cli.main.

The command, its figures and its options are documented in tools/plotting/cli.py (the text of
`regrasp-plot --help`); the code is the package tools/plotting/, whose __init__.py lists its
modules. The names imported below stay importable as regrasp_plot.<name> for the tests
(tests/tools/regrasp_plot_test.py) and scripts that `import regrasp_plot`.
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plotting.cli import main  # noqa: E402
from plotting.errors import PlotError  # noqa: E402
from plotting.figures import render  # noqa: E402
from plotting.logs import Channels, Collector, read_log  # noqa: E402
from plotting.scene import Scene  # noqa: E402
from plotting.series import trajectory_series, tree_layout  # noqa: E402

__all__ = ["Channels", "Collector", "PlotError", "Scene", "main", "read_log", "render", "trajectory_series",
           "tree_layout"]

if __name__ == "__main__":
    sys.exit(main())
