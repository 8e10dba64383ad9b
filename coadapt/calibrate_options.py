"""The options of `coadapt calibrate`, apart from the command: the parser of every command is
built on each start, `coadapt plan`'s cold one too, so this module imports nothing heavy (the
command itself, `coadapt/calibrate_command.py`, brings the campaign, the comparison and their
imports only when it runs)."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser, integer: Callable[[str], int]) -> None:
    """The options; `integer` is the CLI's integer type (the command checks the ranges, one line each)."""
    parser.add_argument("--map", type=Path, help="map file (project or CP3 format); default: the shipped building")
    parser.add_argument("--trials", type=integer, default=10, help="trials per edge and configuration (default 10)")
    parser.add_argument("--configs", nargs="+", default=[], metavar="ID",
                        help="configurations to measure, e.g. amcl-kinect-35 (default: every legal one)")
    parser.add_argument("--edges", nargs="+", default=[], metavar="A-B", help="edges to measure (default: all)")
    parser.add_argument("--jobs", type=integer, default=os.cpu_count() or 1, metavar="J",
                        help="worker processes (default: the number of cores)")
    parser.add_argument("--seed", type=integer, default=0)
    parser.add_argument("--resume", action="store_true",
                        help="continue the calibration recorded in the progress file beside --out")
    parser.add_argument("--report", type=Path, metavar="DIR",
                        help="where the comparison with the map's own statistics goes (default for the CP3 map "
                             "with the shared CP3 data present: the checkout's docs/)")
    parser.add_argument("--no-report", action="store_true", help="write no comparison")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE", help="the calibrated map (JSON)")
