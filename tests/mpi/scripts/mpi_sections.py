"""Run sections of the MPI checks in one ``mpiexec`` job; rank 0 prints the JSON report.

Usage: ``mpi_sections.py [--without-petsc4py] OUTPUT_DIR SECTION ...`` with sections
``core``, ``om_self``, ``driver_self``, ``example_deform``, ``example_driver`` (mpi4py only),
``om_distributed`` and ``driver_split`` (petsc4py). ``--without-petsc4py`` blocks its
import, as on a machine where it is absent. One job for several sections saves the start-up
of Python, NumPy and OpenMDAO on every rank.
"""

import sys


def main():
    args = sys.argv[1:]
    if args and args[0] == "--without-petsc4py":
        sys.modules["petsc4py"] = None
        args = args[1:]
    out_dir, names = args[0], args[1:]
    from mpi4py import MPI
    from mpi_script import report

    comm = MPI.COMM_WORLD
    result = {"rank": comm.Get_rank()}
    for name in names:
        if name == "core":
            from mpi_core import section
        elif name == "om_self":
            from mpi_om_self import section
        elif name == "om_distributed":
            from mpi_om_distributed import section
        elif name == "example_deform":
            from mpi_example_deform import main as example

            def section(comm, out_dir, example=example):
                return example(comm)
        elif name == "example_driver":
            from mpi_example_driver import main as example

            def section(comm, out_dir, example=example):
                return example(comm, f"{out_dir}/example_cases.sql")
        elif name.startswith("driver_"):
            from mpi_driver import section as driver

            def section(comm, out_dir, mode=name[len("driver_"):]):
                return driver(comm, out_dir, mode)
        else:
            raise ValueError(f"unknown section {name!r}")
        result[name] = section(comm, out_dir)
    report(comm, result)


if __name__ == "__main__":
    main()
