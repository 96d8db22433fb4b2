"""The ``omffd`` command."""

import argparse
import sys
import time

__all__ = ["main"]


def _demo_airfoil(args):
    from omffd.cases.airfoil import section3_airfoil

    t0 = time.perf_counter()
    rows = section3_airfoil(n_surface=args.points)
    elapsed = time.perf_counter() - t0
    print("Section III case: NACA 0012 in a 10 x 10 cubic B-spline box, pilots at the leading")
    print("and trailing edges, leading edge moved 0.2 chord up, trailing edge fixed.")
    print()
    width = max(len(r.name) for r in rows)
    print(f"{'method':<{width}}  {'pilot RMSE':>10}  {'rigid-motion deviation':>22}")
    for r in rows:
        print(f"{r.name:<{width}}  {r.pilot_rmse:10.2e}  {r.rigid_deviation:22.5f}")
    print()
    print("rigid-motion deviation: largest distance (chords) of the deformed airfoil from its")
    print("best-fitting rigid motion; the infinitesimal rotation's value is the linearization")
    print(f"error of a linear elastic energy. ({elapsed:.2f} s)")
    return 0


def _deform(args):
    import json

    from omffd.cases.deform_case import DeformCase

    t0 = time.perf_counter()

    def progress(step, total, message):
        bar = "#" * step + "." * (total - step)
        print(f"[{bar}] {step}/{total} {message} ({time.perf_counter() - t0:.1f} s)",
              file=sys.stderr, flush=True)

    try:
        case = DeformCase.from_toml(args.case)
        report = case.run(in_place=args.in_place, overwrite=args.overwrite, strict=args.strict,
                          progress=None if args.quiet else progress)
    except ValueError as err:
        print(f"omffd deform: error: {err}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"deformed {report['points']} points ({report['outside_lattice']} outside the "
          f"lattice, fixed) -> {report['output']}")
    print(f"pilot RMSE {report['pilot_rmse']:.2e}; full mode {report['full_mode_s']:.3f} s, "
          f"skip mode {report['skip_mode_s']:.3f} s")
    for b, a in zip(report["quality_before"], report["quality_after"]):
        print(f"  {b['cell_type']:<10} {b['n_cells']:>9} cells: min scaled Jacobian "
              f"{b['min_scaled_jacobian']:.3f} -> {a['min_scaled_jacobian']:.3f}, "
              f"inverted {b['n_inverted']} -> {a['n_inverted']}")
    if report["new_inverted_cells"]:
        print(f"warning: the deformation inverts {report['new_inverted_cells']} cells",
              file=sys.stderr)
    return 0


def main(argv=None):
    """Run the ``omffd`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(
        prog="omffd",
        description="Physics-based direct-manipulation FFD and RBF deformation.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run a reference case of the seed paper")
    demo_sub = demo.add_subparsers(dest="case", required=True)
    airfoil = demo_sub.add_parser(
        "airfoil", help="Section III: NACA 0012, two pilots, every method (pilot RMSE, rigidity)"
    )
    airfoil.add_argument("--points", type=int, default=101,
                         help="points per airfoil surface (default 101)")
    airfoil.set_defaults(func=_demo_airfoil)

    from omffd.cases.deform_case import schema_help

    deform = sub.add_parser(
        "deform", help="deform a mesh file as a TOML case file says",
        description="Read a mesh, deform it by direct manipulation of a lattice, write the "
                    "deformed mesh to a new file (never the input unless --in-place), and "
                    "print the pilot RMSE, cell quality before and after and the timings.",
        epilog=schema_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    deform.add_argument("case", help="the TOML case file")
    deform.add_argument("--in-place", action="store_true",
                        help="overwrite the input mesh file (atomically)")
    deform.add_argument("--overwrite", action="store_true",
                        help="replace an existing output file")
    deform.add_argument("--strict", action="store_true",
                        help="fail, writing nothing, if the deformation inverts cells")
    deform.add_argument("--json", action="store_true", help="print the report as JSON")
    deform.add_argument("--quiet", action="store_true", help="no progress lines")
    deform.set_defaults(func=_deform)
    from omffd.cases.wing_run import add_parser as add_wing_parser

    add_wing_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
