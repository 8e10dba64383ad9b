"""Print what CMU's CP3 statistics say about the effects the simulator does not reproduce
(docs/simulator-fidelity.md): the boxed edges' hit rates per configuration, the camera's delay
and spread against a laser configuration, and, given one of our calibrations of CP3's map, the
median spread of our times against CMU's.

    .venv/bin/python scripts/cp3_evidence.py [--map CP3_MAP] [--ours CALIBRATED_MAP]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from evaluation.calibration.reference_evidence import report
from world_description import MapError, load_map
from world_description.resources import shared_cp3_dir


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", type=Path, default=shared_cp3_dir() / "cp3_base_cp3.json",
                        help="CP3's map with CMU's statistics (default: the shared reference data)")
    parser.add_argument("--ours", type=Path, help="a map written by `coadapt calibrate --out` on CP3's map")
    args = parser.parse_args(argv)
    if not args.map.is_file():
        why = "not a file" if args.map.exists() else \
            "no such file (CP3's reference data is not beside this checkout; pass --map)"
        print(f"cp3_evidence: {args.map}: {why}", file=sys.stderr)
        return 2
    try:
        world = load_map(args.map)
        ours = load_map(args.ours).statistics if args.ours is not None else None
    except MapError as error:
        print(f"cp3_evidence: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cp3_evidence: interrupted", file=sys.stderr)
        return 130
    if not world.statistics:
        print(f"cp3_evidence: {args.map}: the map holds no measured statistics", file=sys.stderr)
        return 2
    print(report(world, ours), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
