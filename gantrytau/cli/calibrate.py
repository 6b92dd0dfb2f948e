"""`gantrytau calibrate`: from laser-tracker measurements to a calibrated geometry file, or
(--design N) the poses to measure (docs/guides/calibration.md)."""
from __future__ import annotations

from gantrytau.cli.common import UsageError, dump, geometry_argument, positive_int
from gantrytau.core.files import write_atomically
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry


def _design(args, geometry) -> int:
    from gantrytau.calibration.design import design, design_text

    result = design(geometry, args.design, seed=args.seed)
    if args.out:
        write_atomically(args.out, design_text(result))
    summary = {"poses": len(result.q), "identifiable": result.identifiable,
               "observability_index": result.observability,
               "random_observability_index": result.random_observability, "out": args.out}
    if args.json:
        print(dump(summary))
    else:
        if not args.out:
            print(design_text(result), end="")
        print(f"{len(result.q)} poses for {result.identifiable} identifiable parameters: observability index "
              f"O1 {result.observability:.4g} (the first {len(result.q)} random reachable poses: "
              f"{result.random_observability:.4g})" + (f"; written to {args.out}" if args.out else ""))
    return 0


def cmd_calibrate(args) -> int:
    from gantrytau.calibration.estimate import calibrate
    from gantrytau.calibration.measurements import read_measurements
    from gantrytau.calibration.output import calibrated_geometry_text, report_text, residual_plot, summary

    geometry = load_geometry(args.geometry)
    if args.design is not None:
        if args.measurements is not None:
            raise UsageError("calibrate --design N proposes poses; it takes no measurements file")
        return _design(args, geometry)
    if args.measurements is None:
        raise UsageError("calibrate needs MEASUREMENTS.csv (or --design N to propose the poses to measure)")
    if not args.out:
        raise UsageError("calibrate needs --out calibrated.toml, where the calibrated geometry goes")
    data = read_measurements(args.measurements)
    result = calibrate(geometry, data.q, data.tcp, data.labels())
    # everything rendered (and the geometry checked) before anything is written
    outputs = {args.out: calibrated_geometry_text(result, data)}
    if args.report:
        outputs[args.report] = report_text(result, data, args.out)
    plot = residual_plot(result) if args.plot else None
    for path, text in outputs.items():
        write_atomically(path, text)
    if plot is not None:
        write_atomically(args.plot, plot, text=False)
    figures = summary(result, data, args.out)
    if args.json:
        print(dump(figures))
    else:
        print(f"{figures['measurements']} measurements, {len(result.identifiability.free)} parameters identified, "
              f"{len(figures['unidentifiable'])} fixed at nominal; RMS {figures['rms_before_m'] * 1e6:.2f} um before, "
              f"{figures['rms_after_m'] * 1e6:.2f} um after; outliers: "
              f"{', '.join(f'line {n}' for n in figures['outliers']) or 'none'}")
        print(f"calibrated geometry: {args.out}" + "".join(f"; {what}: {path}" for what, path in
                                                          (("report", args.report), ("plot", args.plot)) if path))
    return 0


def register_calibrate(subparsers) -> None:
    """Add `calibrate` to a parser's subparsers (run=cmd_calibrate)."""
    parser = subparsers.add_parser("calibrate", help="a calibrated geometry from laser-tracker measurements, "
                                                     "or (--design N) the poses to measure")
    parser.add_argument("measurements", nargs="?", default=None, metavar="MEASUREMENTS.csv",
                        help="header q1,q2,q3,q4,q5,x,y,z: the encoder readings (m) and the tracker's TCP (m)")
    parser.add_argument("--geometry", type=geometry_argument, default=str(DEFAULT_GEOMETRY_FILE),
                        help="the nominal geometry (default: the shipped one)")
    parser.add_argument("--out", default=None, help="the calibrated geometry file (with --design: the poses' CSV)")
    parser.add_argument("--report", default=None, metavar="REPORT.md", help="write a report of every estimate")
    parser.add_argument("--plot", default=None, metavar="RESIDUALS.png", help="plot the residuals in XZ and YZ")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--design", type=positive_int, default=None, metavar="N",
                        help="propose N measurement poses that maximise the observability index")
    parser.add_argument("--seed", type=int, default=0, help="--design's random candidates (default 0)")
    parser.set_defaults(run=cmd_calibrate)
