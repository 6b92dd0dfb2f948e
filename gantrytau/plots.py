"""Plots of a planned path (the seed's Figs 3.2-3.7, and the actuators)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def plot_path(rows, columns, title: str, output: str | Path) -> None:
    """Tool path in the XZ plane, X Y Z, alpha gamma, q1..q5 and their speeds against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = {name: [row[i] for row in rows] for i, name in enumerate(columns)}
    t = data["t"]
    figure, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    figure.suptitle(title)
    ax = axes[0][0]
    ax.plot(data["X"], data["Z"])
    ax.set(xlabel="X (m)", ylabel="Z (m)", title="tool path, XZ plane (seed Fig. 3.2)")
    ax.set_aspect("equal", adjustable="datalim")
    panels = (
        (axes[0][1], ("X", "Y", "Z"), "m", "tool position (Figs 3.3-3.5)"),
        (axes[0][2], ("alpha", "gamma", "beta"), "rad", "orientation (Figs 3.6-3.7) and beta"),
        (axes[1][0], ("q1", "q2", "q3"), "m", "carts"),
        (axes[1][1], ("q4", "q5"), "m", "telescopic links"),
        (axes[1][2], ("dq1", "dq2", "dq3", "dq4", "dq5"), "m/s", "actuator speeds (J5x5 times tool velocity)"),
    )
    for ax, names, unit, panel_title in panels:
        for name in names:
            ax.plot(t, data[name], label=name)
        ax.set(xlabel="t (s)", ylabel=unit, title=panel_title)
        ax.legend()
    for row in axes:
        for ax in row:
            ax.grid(True, alpha=0.3)
    figure.tight_layout()
    output = Path(output)
    fd, temporary = tempfile.mkstemp(dir=output.parent or ".", suffix=".png")
    os.close(fd)
    try:
        figure.savefig(temporary, dpi=90)
        os.replace(temporary, output)
    finally:
        plt.close(figure)
        if os.path.exists(temporary):
            os.unlink(temporary)
