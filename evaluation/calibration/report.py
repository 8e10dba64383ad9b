"""The comparison written out: a markdown page (per configuration, overall, the targets) and a
scatter PNG of ours against the reference for success, hit and time."""

from __future__ import annotations

import io
from collections.abc import Sequence

from evaluation.calibration.comparison import Agreement, Comparison


def _number(value: float | None, form: str = ".3f") -> str:
    return "–" if value is None else format(value, form)


def _row(name: str, a: Agreement) -> str:
    return (f"| {name} | {a.cells} | {_number(a.mean_abs_success)} | {_number(a.mean_abs_hit)} | "
            f"{a.timed_cells} | {_number(a.time_correlation, '.2f')} | {_number(a.time_ratio, '.2f')} |")


HEADER = ("| configuration | cells | mean \\|Δ success\\| | mean \\|Δ hit\\| | timed cells | "
          "time correlation | time ratio ours/ref |\n|---|---:|---:|---:|---:|---:|---:|")


def markdown(comparison: Comparison, title: str, preamble: Sequence[str]) -> str:
    """The page: `preamble` lines (how it was measured) then the tables and the targets."""
    counted = sum(p.reference_counts_failures for p in comparison.pairs)
    lines = [f"# {title}", "", *preamble, "",
             f"{len(comparison.pairs)} cells (edge × configuration) compared; "
             f"{comparison.overall_effect.cells} of them are cells "
             "where the reference saw an effect (success < 0.95 or hit > 0.05)."
             + (f" {comparison.unmatched} of our cells have no reference statistics and are left out." if
                comparison.unmatched else ""),
             "",
             f"On {counted} cells the reference's hit rate equals 1 − its success rate (CMU counted failed "
             "runs as hits there); on those our hit rate is the share of runs that failed or had a harmful "
             "collision. Elsewhere it is the share of runs with a harmful collision.",
             "", "## Targets", ""]
    lines += [f"- {t.verdict}: {t.text}" for t in comparison.targets()]
    lines += ["", "## All cells", "", HEADER]
    lines += [_row(c.configuration, c.all_cells) for c in comparison.configurations]
    lines += [_row("**all**", comparison.overall)]
    lines += ["", "## Cells where the reference saw an effect", "", HEADER]
    lines += [_row(c.configuration, c.effect_cells) for c in comparison.configurations if c.effect_cells.cells]
    lines += [_row("**all**", comparison.overall_effect)]
    lines += ["", "## The effect cells one by one", "",
              "| edge | configuration | success ours / ref | hit ours / ref | time ours / ref (s) |",
              "|---|---|---:|---:|---:|"]
    for p in comparison.pairs:
        if p.effect:
            ours_time = _number(p.ours.time_mean_s, ".1f")
            ref_time = _number(p.reference.time_mean_s if p.reference.success_rate > 0 else None, ".1f")
            lines.append(f"| {'–'.join(sorted(p.key[0]))} | {p.configuration} | {p.ours.success_rate:.2f} / "
                         f"{p.reference.success_rate:.2f} | {p.our_hit:.2f} / {p.reference.hit_rate:.2f} | "
                         f"{ours_time} / {ref_time} |")
    return "\n".join(lines) + "\n"


def scatter_png(comparison: Comparison, title: str) -> bytes:
    """Three panels, ours (y) against the reference (x), effect cells in red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 5), dpi=100)
    try:
        panels = [
            ("success rate", [(p.reference.success_rate, p.ours.success_rate, p.effect) for p in comparison.pairs]),
            ("hit rate", [(p.reference.hit_rate, p.our_hit, p.effect) for p in comparison.pairs]),
            ("mean time (s)", [(t[1], t[0], p.effect) for p in comparison.pairs if (t := p.times) is not None]),
        ]
        for ax, (name, points) in zip(axes, panels, strict=True):
            for effect, colour, label in ((False, "tab:blue", "no effect in the reference"),
                                          (True, "tab:red", "effect in the reference")):
                chosen = [(x, y) for x, y, e in points if e is effect]
                ax.scatter([x for x, _ in chosen], [y for _, y in chosen], s=12, alpha=0.6, color=colour, label=label)
            top = max([1.0] + [max(x, y) for x, y, _ in points]) if name.startswith("mean") else 1.0
            ax.plot([0, top], [0, top], color="0.5", linewidth=0.8, linestyle="--")
            ax.set_xlabel(f"reference {name}")
            ax.set_ylabel(f"ours {name}")
            ax.set_title(name)
        axes[0].legend(fontsize=8, loc="lower right")
        fig.suptitle(title)
        fig.tight_layout()
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png")
        return buffer.getvalue()
    finally:
        plt.close(fig)
