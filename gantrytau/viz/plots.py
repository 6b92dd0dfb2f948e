"""Plots of a planned path (the seed's Figs 3.2-3.7, and the actuators)."""
from __future__ import annotations

from pathlib import Path

from gantrytau.core.files import write_atomically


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
    _save(figure, axes, output)


def plot_cosim(result, output: str | Path) -> None:
    """Reference against measured tool path (seed Fig. 4.3), TCP error, actuator following errors."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result.column("t")
    figure, axes = plt.subplots(2, 2, figsize=(13, 9))
    summary = result.summary()
    figure.suptitle(f"{result.path_name}: FMI {result.fmi}, feed-forward {result.feedforward}, step {result.step} s; "
                    f"max TCP error {1e6 * summary['max_tcp_error_m']:.2f} um")
    ax = axes[0][0]
    ax.plot(result.column("tcp_ref_X"), result.column("tcp_ref_Z"), label="reference")
    ax.plot(result.column("tcp_X"), result.column("tcp_Z"), "--", label="measured (plant FK)")
    ax.set(xlabel="X (m)", ylabel="Z (m)", title="tool path, XZ plane (seed Fig. 4.3)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax = axes[0][1]
    for c in ("X", "Y", "Z"):
        ax.plot(t, 1e6 * (result.column(f"tcp_{c}") - result.column(f"tcp_ref_{c}")), label=c)
    ax.set(xlabel="t (s)", ylabel="um", title="tool position error, measured - reference")
    ax.legend()
    ax = axes[1][0]
    ax.plot(t, 1e6 * result.column("tcp_error"))
    ax.set(xlabel="t (s)", ylabel="um", title="TCP position error |measured - reference|")
    ax = axes[1][1]
    for i in range(1, 6):
        ax.plot(t, 1e6 * result.column(f"q_error{i}"), label=f"q{i}")
    ax.set(xlabel="t (s)", ylabel="um", title="actuator following errors q_ref - q")
    ax.legend()
    _save(figure, axes, output)


def _save(figure, axes, output) -> None:
    """Grid on every panel, then written all or nothing."""
    import matplotlib.pyplot as plt

    for row in axes:
        for ax in row:
            ax.grid(True, alpha=0.3)
    figure.tight_layout()
    try:
        write_atomically(output, lambda handle: figure.savefig(handle, format="png", dpi=90), text=False)
    finally:
        plt.close(figure)
