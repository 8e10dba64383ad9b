"""Figure 5 as a PNG: three heatmaps over start x final configuration (matplotlib, Agg)."""

from __future__ import annotations

import io
import math
from collections.abc import Callable

from evaluation.planner_sweep.aggregate import Cell


def figure5_png(cells: list[Cell], title: str) -> bytes:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    starts = sorted({c.start_configuration for c in cells})
    finals = sorted({c.final_configuration for c in cells})
    panels: tuple[tuple[str, Callable[[Cell], float], str], ...] = (
              ("final configuration differs (% of pairs with both plans)", lambda c: c.differs_pct, "Reds"),
              ("utility, co-adaptation minus arch-only (mean)", lambda c: c.utility_difference_mean, "RdBu"),
              ("arch-only finds no plan (% of pairs)", lambda c: c.arch_only_no_solution_pct, "Purples"))
    width, height = 3.5 + 0.42 * len(finals), 2.2 + 0.3 * len(starts)
    figure, axes = plt.subplots(3, 1, figsize=(width, 3 * height), squeeze=False)
    for axis, (name, value, colours) in zip(axes[:, 0], panels, strict=True):
        grid = np.full((len(starts), len(finals)), np.nan)
        for c in cells:
            grid[starts.index(c.start_configuration), finals.index(c.final_configuration)] = value(c)
        finite = grid[np.isfinite(grid)]
        bound = float(np.max(np.abs(finite))) if finite.size else 1.0
        limits = (-bound or -1.0, bound or 1.0) if colours == "RdBu" else (0.0, max(bound, 1.0))
        image = axis.imshow(grid, cmap=colours, vmin=limits[0], vmax=limits[1], aspect="auto")
        axis.set_xticks(range(len(finals)), finals, rotation=90, fontsize=7)
        axis.set_yticks(range(len(starts)), starts, fontsize=7)
        axis.set_xlabel("final configuration (co-adaptation)")
        axis.set_ylabel("start configuration")
        axis.set_title(name, fontsize=9)
        for (i, j), v in np.ndenumerate(grid):
            if not math.isnan(v):
                axis.text(j, i, f"{v:.2g}", ha="center", va="center", fontsize=6)
        figure.colorbar(image, ax=axis, fraction=0.04)
    figure.suptitle(f"Figure 5: co-adaptation vs architecture-only ({title})")
    figure.tight_layout(rect=(0.0, 0.0, 1.0, 0.985))
    out = io.BytesIO()
    figure.savefig(out, format="png", dpi=110)
    plt.close(figure)
    return out.getvalue()
