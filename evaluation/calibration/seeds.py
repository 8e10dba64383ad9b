"""Seeds of a calibration's trials, derived from the campaign's seed, the edge and the
configuration alone, so that a cell's result does not depend on which worker ran it, in which
order, or whether it was resumed."""

from __future__ import annotations

import hashlib

MAX_TRIAL_SEED = 2**31 - 1  # within every seed the simulator takes (numpy, ROS integer parameters)


def trial_seed(seed: int, a: str, b: str, configuration: str, trial: int) -> int:
    """The simulator seed of trial `trial` of the cell (edge a-b, configuration); the same for
    either spelling of the edge (a-b or b-a)."""
    first, second = sorted((a, b))
    text = "\0".join((str(seed), first, second, configuration, str(trial)))
    digest = hashlib.blake2b(text.encode(), digest_size=8).digest()
    return int.from_bytes(digest, "big") % (MAX_TRIAL_SEED + 1)
