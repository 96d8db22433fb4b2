"""Launch scripts under ``mpiexec -n 2`` and read the JSON they print (tests/mpi).

The MPI tests are ordinary tests of the default suite: each starts ``mpiexec -n 2 python
tests/mpi/scripts/<script>.py`` as a subprocess and checks what rank 0 prints (a JSON
object on the last line of its output). They are skipped, with the reason, when ``mpiexec``
or mpi4py is missing, and the ones that need OpenMDAO on more than one process are skipped
when petsc4py is missing. As root, Open MPI needs ``--allow-run-as-root``: the environment
variables ``OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM)`` are set instead (ignored by other MPI
libraries), and ``OMPI_MCA_rmaps_base_oversubscribe`` lets 2 ranks run on 1 core.
"""

import importlib.util
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPTS = pathlib.Path(__file__).resolve().parent / "scripts"


def _skip_reason(petsc):
    if shutil.which("mpiexec") is None:
        return "mpiexec not found (install an MPI library, e.g. Debian's openmpi-bin)"
    if importlib.util.find_spec("mpi4py") is None:
        return "mpi4py is not installed (pip install \"omffd[mpi]\")"
    if petsc and importlib.util.find_spec("petsc4py") is None:
        return ("petsc4py is not installed: OpenMDAO refuses a Problem on more than one "
                "process without it (see the README's MPI section)")
    return None


def run_mpi(script, *args, n=2, petsc=False, timeout=300):
    """Run ``tests/mpi/scripts/<script>`` on ``n`` ranks; return rank 0's JSON result.

    Parameters
    ----------
    script : str
        File name in ``tests/mpi/scripts``.
    *args : str
        Command-line arguments of the script.
    n : int
        Number of ranks.
    petsc : bool
        Whether the script needs petsc4py (skip if it is missing).
    timeout : float
        Seconds before the run is killed (a deadlock fails the test instead of hanging).

    Returns
    -------
    dict
    """
    reason = _skip_reason(petsc)
    if reason:
        pytest.skip(reason)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OPENBLAS_NUM_THREADS="1",
               OMFFD_NUM_THREADS="1", MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    cmd = [shutil.which("mpiexec"), "-n", str(n), sys.executable, str(SCRIPTS / script),
           *args]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                             cwd=ROOT)
    except subprocess.TimeoutExpired as err:
        pytest.fail(f"{script} on {n} ranks did not finish in {timeout} s (a deadlock?):\n"
                    f"{err.stdout}\n{err.stderr}")
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    assert out.returncode == 0 and lines, (
        f"{script} on {n} ranks failed (exit {out.returncode}):\n{out.stdout}\n{out.stderr}")
    return json.loads(lines[-1])


@pytest.fixture(scope="session")
def mpi_run():
    """The :func:`run_mpi` launcher."""
    return run_mpi
