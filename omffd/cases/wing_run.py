"""The ``omffd wing`` command: the hierarchical wing drag minimization of Sec. V.

``add_parser(subparsers)`` registers the sub-command on the ``omffd`` parser; ``run(args)``
runs it and returns the exit status: 0 success, 1 bad input (a message
``omffd wing: error: ...``), 130 when interrupted (with the command that continues the run).
"""

import argparse
import logging
import os
import sys
import time

__all__ = ["add_parser", "pin_blas_threads", "run"]

#: Thread counts set for a wing run before NumPy loads its BLAS (see :func:`pin_blas_threads`).
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

_DESCRIPTION = """\
Minimize the drag of the DLR-F4 wing (the DLR-F6's) at Mach 0.80, Re 5e6, CL >= 0.5 with the
wing volume held, as in Sec. V of the seed paper, on an OpenAeroStruct stand-in for the
paper's RANS (vortex lattice, viscous drag, wave drag per spanwise strip): a coarse level
(pilots at 20 %, 40 % and the tip; 9 variables) from a Latin hypercube and the trimmed
baseline plus kriging/EI infill, then a fine level (60 % and 80 % pilots added; 17
variables) that starts from every coarse sample mapped, not re-run, plus its own infill; then
a gradient-based reference (SLSQP with analytic derivatives) on the fine level. By default the
spar thickness (15 % and 65 % chord) must stay at least the baseline's and the leading-edge
radius at least 90 % of it (--constraints design); --constraints paper holds the volume only.
--levels adaptive lets the coarse level's significance (Sobol indices of its kriging model)
choose the fine level's 8 new variables among the x and z displacements of leading- and
trailing-edge pilots at 30, 50, 60, 70, 80 and 90 % span, instead of the 60 % and 80 % pilots,
no two pilots of one edge and direction closer in span than the lattice's layers (on the
DLR-F4's lattice that leaves the 60 % and 80 % pilots; the choice, every candidate's score and
why each skipped one was skipped go to fine_pilots.md).

Budgets (coarse LHS + coarse infill + fine infill evaluations; SLSQP iterations) and times
measured on a shared two-core machine (load average in brackets), 24-25 December 2026:
  quick    12 +  4 +  4, SLSQP   4  what the test suite runs: 13-14 s with --no-reference
                                    (1.5-1.7)
  default  81 + 80 + 80, SLSQP 100  the paper's counts, lighter kriging and infill searches:
                                    403 s (the defaults, 25 December; 1-2);
                                    earlier versions: 386 s (the fine level of 24
                                    December; 2-3), 329 s (batches of four
                                    throughout; 1-2), 694 s, 701 s (--wave-drag
                                    oas; 1-2),
                                    with --no-reference 640-1005 s
                                    (seeds 0-2, human or adaptive fine level; 1.2-4.0),
                                    71-146 s with --constraints paper (1.0-4.0)
  paper    81 + 80 + 80, SLSQP 200  the paper's counts, full effort: its two levels
                                    102 s with --constraints paper (0.8-1.0; measured by
                                    benchmarks/bench_wing_budget.py); earlier versions:
                                    103 s (the fine level of 24 December), 95 s
                                    (batches of four throughout),
                                    1919 s (the defaults), 1738 s (--wave-drag oas) (1-3)
Earlier versions of the same day, two to six runs beside each other (load 6-21), took
563-1723 s with the default budget and 2341-2498 s with the paper budget.
"""

_EPILOG = """\
The results folder (--out) receives: table3.md and table3.csv (the Table 3 analog),
fine_pilots.md (with --levels adaptive: the candidates' scores, the chosen and the skipped),
fig21_history.png, fig22_planform.png, fig24_loading.png, distributions.png and planform.md
(t/c, sweep and edge smoothness of every design), surfaces/*.vtu (the deformed wing
of every design in the table, for ParaView), the OpenMDAO recorder files (coarse.<k>.sql,
fine.<k>.sql, reference.sql), run.json and summary.json (every number of the table and the
optimum design vectors).

The same --seed gives the same table to the last digit on the same CPU type with the same
package versions: the run sets OPENBLAS_NUM_THREADS (and OMP_ and MKL_NUM_THREADS) to 1,
since OpenBLAS's thread count changes the round-off of the model and the surrogate search
amplifies it. Another CPU type (OpenBLAS picks its kernels for the CPU; OPENBLAS_VERBOSE=2
names them) changes the round-off too, and the optimized drags by a few tenths of a count.

Needs OpenAeroStruct, meshio and matplotlib: pip install "omffd[aero]".
"""


def add_parser(subparsers):
    """Add the ``wing`` sub-command to an argparse sub-parser collection.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The ``wing`` parser (its ``func`` default is :func:`run`).

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="omffd")
    >>> _ = add_parser(parser.add_subparsers())
    >>> args = parser.parse_args(["wing", "--budget", "quick", "--no-reference"])
    >>> args.budget, args.seed, args.no_reference, args.func is run
    ('quick', 0, True, True)
    """
    wing = subparsers.add_parser(
        "wing", help="Sec. V: hierarchical drag minimization of the DLR-F4 wing (OpenAeroStruct)",
        description=_DESCRIPTION, epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    wing.add_argument("--budget", choices=("quick", "default", "paper"), default="default",
                      help="evaluation budget (default: default)")
    wing.add_argument("--out", default="wing_results",
                      help="results folder, new or empty unless --restart (default: "
                           "./wing_results)")
    wing.add_argument("--seed", type=int, default=0,
                      help="seed of the sampling, the kriging fits and the infill (default 0)")
    wing.add_argument("--restart", action="store_true",
                      help="continue the interrupted run in --out from its recorder files")
    wing.add_argument("--no-reference", action="store_true",
                      help="skip the gradient-based (SLSQP) reference")
    wing.add_argument("--no-progress", action="store_true",
                      help="no progress bars (log lines instead)")
    wing.add_argument("--constraints", choices=("design", "paper"), default="design",
                      help="design: spar thickness at 15 %% and 65 %% chord >= baseline and "
                           "leading-edge radius >= 90 %% of baseline at 7 spanwise stations, "
                           "besides CL and the volume; paper: the volume only, as Sec. V "
                           "(default: design)")
    wing.add_argument("--wave-drag", choices=("strip", "oas"), default="strip",
                      help="strip: Korn equation and Lock's law per spanwise strip (own sweep, "
                           "t/c, section lift); oas: OpenAeroStruct's single estimate from "
                           "area-weighted means (default: strip)")
    wing.add_argument("--levels", choices=("human", "adaptive"), default="human",
                      help="human: the fine level adds the pilots at 60 %% and 80 %% span, "
                           "the paper's choice; adaptive: 8 variables chosen by the coarse "
                           "level's significance from LE/TE x/z pilots at 30-90 %% span "
                           "(default: human)")
    wing.add_argument("--gradients", action="store_true",
                      help="the surrogate levels also use the model's total derivatives "
                           "(gradient-enhanced kriging; the mapped coarse samples get their "
                           "fine-space gradients; each level ends with SLSQP on the model from "
                           "its best sample, counted in its budget)")
    wing.set_defaults(func=run)
    return wing


def pin_blas_threads():
    """Run BLAS on one thread, if NumPy has not loaded it yet: the same seed, the same table.

    OpenBLAS reads ``OPENBLAS_NUM_THREADS`` when it loads, and its thread count at load and
    at run time both change the last bits of the model's dense solves (threadpoolctl's
    run-time limit alone does not give the one-thread result); the surrogate search then
    picks other samples. ``omffd wing`` calls this before anything imports NumPy.

    Returns
    -------
    bool
        True if the variables of :data:`BLAS_THREADS` are set, False if NumPy was already
        imported (then nothing changes).

    Examples
    --------
    >>> import numpy
    >>> pin_blas_threads()                   # too late once NumPy is loaded
    False
    """
    if "numpy" in sys.modules:
        return False
    os.environ.update(BLAS_THREADS)
    return True


def _fail(message):
    print(f"omffd wing: error: {message}", file=sys.stderr)
    return 1


def _configure_logging(progress_bar):
    """Show the drivers' cycle lines unless their progress bars do the job."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    # one line per cycle and level; the significance tables are in summary.json
    handler.addFilter(lambda record: "significance" not in record.getMessage())
    log = logging.getLogger("omffd")
    log.addHandler(handler)
    log.setLevel(logging.WARNING if progress_bar else logging.INFO)
    for name in ("omffd.opt.surrogate_driver", "omffd.opt.hierarchical"):
        logging.getLogger(name).setLevel(logging.WARNING if progress_bar else logging.INFO)
    return handler


def run(args):
    """Run ``omffd wing`` with parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        ``budget``, ``out``, ``seed``, ``restart``, ``no_reference``, ``no_progress``,
        ``constraints``, ``wave_drag``, ``levels``.

    Returns
    -------
    int
        Exit status: 0, 1 (bad input or a missing extra) or 130 (interrupted).

    Examples
    --------
    A bad argument ends the command with status 1 and a message on the standard error stream
    (``omffd wing: error: --seed must be a non-negative integer, got -1``), before anything
    is written:

    >>> parser = argparse.ArgumentParser(prog="omffd")
    >>> _ = add_parser(parser.add_subparsers())
    >>> run(parser.parse_args(["wing", "--seed", "-1"]))
    1
    """
    missing = [m for m in ("openaerostruct", "meshio", "matplotlib")
               if not _importable(m)]
    if missing:
        return _fail(f"{', '.join(missing)} not installed; the wing run needs the aero extra: "
                     "pip install \"omffd[aero]\"")
    import matplotlib

    matplotlib.use("Agg")
    from omffd.cases.wing_report import write_report
    from omffd.cases.wing_study import WingStudy

    if args.seed < 0:
        return _fail(f"--seed must be a non-negative integer, got {args.seed}")
    # bars in a terminal; one log line per cycle otherwise (pipes, files, --no-progress)
    bar = not args.no_progress and sys.stderr.isatty()
    handler = _configure_logging(bar)
    out = os.path.abspath(args.out)
    restart_hint = (f"omffd wing --budget {args.budget} --seed {args.seed} --constraints "
                    f"{args.constraints} --wave-drag {args.wave_drag} --out {args.out} "
                    f"--restart" + (" --no-reference" if args.no_reference else "")
                    + (f" --levels {args.levels}" if args.levels != "human" else "")
                    + (" --gradients" if args.gradients else ""))
    t0 = time.perf_counter()
    try:
        try:
            study = WingStudy(out, args.budget, seed=args.seed, restart=args.restart,
                              reference=not args.no_reference, progress=bar,
                              constraints=args.constraints, wave_drag=args.wave_drag,
                              levels=args.levels, gradients=args.gradients)
        except ValueError as err:
            return _fail(str(err))
        print(f"omffd wing: budget {args.budget}, seed {args.seed}, constraints "
              f"{args.constraints}, wave drag {args.wave_drag}, levels {args.levels}, "
              f"results in {out}", flush=True)
        result = study.run()
        table = write_report(study, result)
    except KeyboardInterrupt:
        print(f"\nomffd wing: interrupted; the evaluations so far are saved in {out}. "
              f"Continue with: {restart_hint}", file=sys.stderr)
        return 130
    finally:
        logging.getLogger("omffd").removeHandler(handler)
    print()
    print(table)
    if study.adaptive is not None:
        print("\nAdaptive fine level: " + ", ".join(study.adaptive.chosen)
              + " (scores in fine_pilots.md)")
    print(f"\n{time.perf_counter() - t0:.0f} s; tables, figures, VTK surfaces and recorder "
          f"files in {out}")
    return 0


def _importable(name):
    import importlib.util

    return importlib.util.find_spec(name) is not None
