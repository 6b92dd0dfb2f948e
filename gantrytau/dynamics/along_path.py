"""The inverse dynamics along a planned path (issue 28 item 5; `gantrytau dynamics PATH.toml`):
each actuator's force, motor torque, motor speed and power at every sample, with each motor's
peak and RMS torque against its rated and peak torque. The path is planned and checked as
`gantrytau plan` does (gantrytau/path/preflight.py, which refuses a sample past a motor's peak
torque, naming the time, the move and the actuator)."""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

from gantrytau.dynamics.inverse import InverseDynamics, Payload
from gantrytau.kinematics.api import Kinematics
from gantrytau.path.planner import make_trajectory
from gantrytau.path.preflight import ACTUATORS, PreflightReport, preflight
from gantrytau.path.program import load_path_program

CSV_COLUMNS = (["t", "move"] + [f"force_{a}" for a in ACTUATORS] + [f"torque_{a}" for a in ACTUATORS]
               + [f"motor_speed_{a}" for a in ACTUATORS] + [f"power_{a}" for a in ACTUATORS])


@dataclass
class PathDynamics:
    name: str
    report: PreflightReport
    rated_torque: tuple[float, ...]
    peak_torque: tuple[float, ...]
    rows: list[tuple] = field(default_factory=list)   # CSV_COLUMNS

    def summary(self) -> dict:
        """Per actuator: peak |force|, peak and RMS torque against rated and peak, peak power."""
        out = {}
        for i, name in enumerate(ACTUATORS):
            forces = [abs(r[2 + i]) for r in self.rows]
            torques = [r[7 + i] for r in self.rows]
            powers = [r[17 + i] for r in self.rows]
            rms = math.sqrt(sum(t * t for t in torques) / len(torques)) if torques else 0.0
            out[name] = {"peak_force_N": max(forces, default=0.0),
                         "peak_torque_Nm": max((abs(t) for t in torques), default=0.0), "rms_torque_Nm": rms,
                         "rated_torque_Nm": self.rated_torque[i], "peak_torque_limit_Nm": self.peak_torque[i],
                         "peak_power_W": max((abs(p) for p in powers), default=0.0)}
        return out

    def as_dict(self) -> dict:
        return {"path": self.name, "ok": self.report.ok, "failure": self.report.failure,
                "total_time_s": self.report.total_time, "samples": len(self.rows), "actuators": self.summary()}

    def csv_text(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for row in self.rows:
            writer.writerow([repr(float(v)) if i != 1 else str(int(v)) for i, v in enumerate(row)])
        return buffer.getvalue()


def path_dynamics(pathfile: str | Path, dt: float = 0.01, machine=None, backend: str = "c",
                  payload: Payload | None = None) -> PathDynamics:
    program = load_path_program(pathfile)
    trajectory = make_trajectory(program, None, tstep=dt)
    kinematics = Kinematics(backend, machine=machine)
    dynamics = InverseDynamics(kinematics.machine, backend, payload)
    rows = []

    def keep(t, move, force, torque, speed, power):
        rows.append((t, move, *map(float, force), *map(float, torque), *map(float, speed), *map(float, power)))
    report = preflight(trajectory, kinematics, kinematics.machine.drive_train, dt, dynamics=dynamics, on_torque=keep)
    drive = dynamics.drive
    return PathDynamics(program.name, report, tuple(drive.rated_torque), tuple(drive.peak_torque), rows)


def plot_torques(result: PathDynamics) -> bytes:
    """PNG: each motor's torque along the path, with its rated and peak torque."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10, 9))
    axes = figure.subplots(5, 1, sharex=True)
    t = [r[0] for r in result.rows]
    for i, (ax, name) in enumerate(zip(axes, ACTUATORS)):
        ax.plot(t, [r[7 + i] for r in result.rows], color="tab:blue", lw=1.0, label="torque")
        for level, style, label in ((result.rated_torque[i], ":", "rated"), (result.peak_torque[i], "--", "peak")):
            ax.axhline(level, color="tab:red", ls=style, lw=0.8, label=label)
            ax.axhline(-level, color="tab:red", ls=style, lw=0.8)
        ax.set_ylabel(f"{name} (N m)")
        if i == 0:
            ax.legend(loc="upper right", fontsize=8)
            ax.set_title(f"{result.name}: motor torques" + ("" if result.report.ok else " (refused)"))
    axes[-1].set_xlabel("t (s)")
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=80, metadata={"Software": None})
    return buffer.getvalue()
