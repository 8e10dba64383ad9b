"""The PNG of a run: the building (walls, edges, waypoints), the robot's true trajectory, start
and target, collisions, the perturbations that struck where the robot was, and each adaptation
numbered at the place it happened with its trigger and new configuration.

Drawn from the map (world_description) rather than a live simulation: robot_sim.rendering draws a
SimWorld and closes its figure itself, so it cannot take these marks. matplotlib is imported only
here, when the picture is drawn, and the file is written atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

from coadapt.mission_outcome import Outcome, RunRecord, position_at
from world_description import WorldMap
from world_description.output_files import write_atomically


def render_run(world: WorldMap, record: RunRecord, outcome: Outcome, start: str, path: Path, title: str) -> Path:
    """Draw and write the PNG (OutputPathError naming --out when it cannot be written)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trajectory, target = record.trajectory, record.target
    fig, ax = plt.subplots(figsize=(12, 8), dpi=100)
    try:
        for wall in world.walls:
            ax.plot([wall.start.x, wall.end.x], [wall.start.y, wall.end.y], color="black", linewidth=1.0)
        for edge in world.edges:
            one, other = world.waypoints[edge.a].position, world.waypoints[edge.b].position
            ax.plot([one.x, other.x], [one.y, other.y], color="0.8", linewidth=0.8, linestyle="--", zorder=1)
        for wp in world.waypoints.values():
            ax.plot(wp.position.x, wp.position.y, "o", color="tab:blue", markersize=2.5, zorder=2)
            ax.annotate(wp.id, (wp.position.x, wp.position.y), fontsize=6, xytext=(2, 2),
                        textcoords="offset points", color="tab:blue")
        for name, marker, colour in ((start, "s", "tab:green"), (target, "*", "tab:red")):
            place = world.waypoints[name].position
            role = "start" if name == start else "target"
            ax.plot(place.x, place.y, marker, color=colour, markersize=12, zorder=6, label=f"{role} {name}")
        if trajectory:
            ax.plot([s.x for s in trajectory], [s.y for s in trajectory], color="tab:orange", linewidth=1.6,
                    zorder=4, label="trajectory (ground truth)")
        for struck in outcome.perturbations:
            if not struck.accepted:
                continue
            where = position_at(trajectory, struck.t)
            if where is not None:
                ax.plot(where.x, where.y, "v", color="tab:purple", markersize=8, zorder=5)
                ax.annotate(f"{struck.perturbation.describe()} @{struck.t:.0f}s", (where.x, where.y), fontsize=7,
                            xytext=(4, -10), textcoords="offset points", color="tab:purple")
        for c in record.collisions:
            ax.plot(c.x, c.y, "x", color="red" if c.harmful else "orange", markersize=8, zorder=5)
        for i, a in enumerate(outcome.adaptations, 1):
            if a.x is None or a.y is None:
                continue
            ax.plot(a.x, a.y, "o", markersize=11, markerfacecolor="white", markeredgecolor="tab:red", zorder=7)
            ax.annotate(str(i), (a.x, a.y), ha="center", va="center", fontsize=7, color="tab:red", zorder=8)
            ax.annotate(f"{i}: {a.trigger} @{a.t:.0f}s -> {a.new_configuration or '-'}", (a.x, a.y), fontsize=7,
                        xytext=(8, 6), textcoords="offset points", color="tab:red",
                        bbox={"boxstyle": "round", "fc": "white", "ec": "tab:red", "alpha": 0.8}, zorder=8)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(title)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
        fig.tight_layout()
        picture = io.BytesIO()
        fig.savefig(picture, format="png")
        write_atomically(path, picture.getvalue(), "--out")
    finally:
        plt.close(fig)
    return path

