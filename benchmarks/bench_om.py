"""Benchmark of the OpenMDAO components at the paper's DLR-F6 mesh size.

An ``FFDGroup`` with a 10x10x10 cubic B-spline box lattice, 10 pilots (30 design variables,
physics-based method, box energy) and N = 2.6e6 random mesh points (matrix-free
``LatticeToMeshComp``), followed by a scalar of the mesh, ``f = sum_i w_i z_i``. Measures
the full mode (``DirectManipulation``: stiffness and factorization; ``Lattice.embed``), then
``setup`` + ``final_setup`` of the problem (vector allocation),
``run_model`` and one reverse-mode ``compute_totals`` of ``f`` with respect to the 30 pilot
coordinates (first call and second call: this VM is slow at touching fresh memory pages) and
the peak resident memory, and checks the totals against ``w^T b T`` formed with the engine.
Wall-clock and CPU (``process_time``) times are both reported: on a shared VM the wall clock
includes time stolen by other processes.

NumPy advises the kernel to back large arrays with transparent huge pages (Linux); where the
kernel's ``defrag`` setting is ``madvise`` (this VM's), the first touch of fresh memory can
then stall in direct compaction, and the first ``compute_totals`` touches some 380 MB of new
linear vectors and copies in OpenMDAO. ``NUMPY_MADVISE_HUGEPAGE=0`` in the environment turns
the advice off (NumPy's own switch, read when it is imported); the JSON records the setting.

``--model bare`` runs the same measurements on a bare OpenMDAO problem of the same shape and
no omffd: a group of two components (the 30 design variables to a (1000, 3) output with a
dense Jacobian, then a matrix-free (N, 3) "mesh" output, ``mesh[i] = x0[i] + y[i % 1000]``,
whose products are a reshape and a sum) and the same scalar of the mesh; ``--model
bare-flat`` the same two components at the root, without a group of their own.
``--compare`` runs the three models, each with NumPy's huge-page advice on and off, in six
fresh processes (the first touch of memory is per process) and prints a table of the first
and repeated ``compute_totals``.

Run ``python benchmarks/bench_om.py [--n 2600000] [--repeat 2] [--model omffd|bare|bare-flat]
[--compare]``; prints JSON (a table and JSON with ``--compare``).
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time

# threaded BLAS is several times slower for these skinny products on a shared 2-core VM (an
# earlier session measured a 9-dimensional SMT kriging fit 15x slower with threads on this
# kind of machine); set OPENBLAS_NUM_THREADS yourself to override
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import openmdao.api as om  # noqa: E402

import omffd  # noqa: E402
from omffd.om import FFDGroup  # noqa: E402


def _peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


class WeightedZSumComp(om.ExplicitComponent):
    """``f = sum_i w_i z_i``, matrix-free (a scalar of a mesh this size stores no partials)."""

    def initialize(self):
        self.options.declare("weights", types=np.ndarray, recordable=False)

    def setup(self):
        self.add_input("mesh", shape=(self.options["weights"].size, 3))
        self.add_output("f")

    def compute(self, inputs, outputs):
        outputs["f"] = self.options["weights"] @ inputs["mesh"][:, 2]

    def compute_jacvec_product(self, inputs, d_inputs, d_outputs, mode):
        if "mesh" not in d_inputs or "f" not in d_outputs:
            return
        w = self.options["weights"]
        if mode == "fwd":
            d_outputs["f"] += w @ d_inputs["mesh"][:, 2]
        else:
            d_inputs["mesh"][:, 2] += w * d_outputs["f"]


class BareSpreadComp(om.ExplicitComponent):
    """``y = A u``: the 30 design variables to a (1000, 3) output, a dense Jacobian."""

    def setup(self):
        self.add_input("pilot_disp", shape=(10, 3))
        self.add_output("lattice_disp", shape=(1000, 3))
        self._a = np.random.default_rng(1).random((3000, 30))
        self.declare_partials("lattice_disp", "pilot_disp", val=self._a)

    def compute(self, inputs, outputs):
        outputs["lattice_disp"] = (self._a @ inputs["pilot_disp"].ravel()).reshape(1000, 3)


class BareMeshComp(om.ExplicitComponent):
    """``mesh[i] = x0[i] + y[i % 1000]``, matrix-free: products by a reshape and a sum."""

    def initialize(self):
        self.options.declare("points", types=np.ndarray, recordable=False)

    def setup(self):
        self.add_input("lattice_disp", shape=(1000, 3))
        self.add_output("mesh", shape=self.options["points"].shape)

    def _blocks(self, a):
        full = a.shape[0] - a.shape[0] % 1000
        return a[:full].reshape(-1, 1000, 3), a[full:]

    def compute(self, inputs, outputs):
        y = inputs["lattice_disp"]
        (x0, x0_rest), (x, rest) = self._blocks(self.options["points"]), self._blocks(
            outputs["mesh"])
        np.add(x0, y[None], out=x)
        np.add(x0_rest, y[: rest.shape[0]], out=rest)

    def compute_jacvec_product(self, inputs, d_inputs, d_outputs, mode):
        if "lattice_disp" not in d_inputs or "mesh" not in d_outputs:
            return
        dy = d_inputs["lattice_disp"]
        if mode == "fwd":
            x, rest = self._blocks(d_outputs["mesh"])
            x += dy[None]
            rest += dy[: rest.shape[0]]
        else:
            v, rest = self._blocks(d_outputs["mesh"])
            dy += v.sum(axis=0)
            dy[: rest.shape[0]] += rest


def _bare_problem(pts, weights, flat=False):
    """The bare OpenMDAO problem of the same shape (no omffd): see the module docstring.

    ``flat``: the two components at the root instead of in a group of their own.
    """
    prob = om.Problem(reports=False)
    group = prob.model if flat else prob.model.add_subsystem("ffd", om.Group(), promotes=["*"])
    group.add_subsystem("spread", BareSpreadComp(), promotes=["*"])
    group.add_subsystem("to_mesh", BareMeshComp(points=pts), promotes=["*"])
    prob.model.add_subsystem("obj", WeightedZSumComp(weights=weights), promotes=["*"])
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f")
    return prob


def _vm_hwm_mb():
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024.0
    return None


def compare(args):
    """Both models, huge-page advice on and off, each in a fresh process; print a table."""
    rows = []
    for model in ("omffd", "bare", "bare-flat"):
        for advice in (None, "0"):
            env = dict(os.environ)
            env.pop("NUMPY_MADVISE_HUGEPAGE", None)
            if advice is not None:
                env["NUMPY_MADVISE_HUGEPAGE"] = advice
            cmd = [sys.executable, __file__, "--n", str(args.n), "--repeat", str(args.repeat),
                   "--model", model]
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
            rows.append(json.loads(res.stdout))
    print(f"{'model':10s} {'huge pages':12s} {'first (CPU)':>16s} {'repeated (CPU)':>16s} "
          f"{'VmHWM growth':>13s} {'load':>10s}")
    for r in rows:
        t, c = r["compute_totals_rev_s"], r["compute_totals_rev_cpu_s"]
        advice = "advised" if r["numpy_madvise_hugepage"].startswith("unset") else "not advised"
        print(f"{r['model']:10s} {advice:12s} {t[0]:7.2f} s ({c[0]:4.2f}) "
              f"{min(t[1:]):7.2f} s ({min(c[1:]):4.2f}) "
              f"{r['vm_hwm_mb'] - r['vm_hwm_mb_after_run_model']:10.0f} MB "
              f"{r['load_avg_start'][0]:4.1f}-{r['load_avg_end'][0]:4.1f}")
    print(json.dumps(rows, indent=2))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=2_600_000)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--model", choices=("omffd", "bare", "bare-flat"), default="omffd")
    parser.add_argument("--compare", action="store_true",
                        help="both models, huge-page advice on and off, in fresh processes")
    args = parser.parse_args()
    if args.compare:
        compare(args)
        return
    rng = np.random.default_rng(0)
    out = {"n_points": args.n, "model": args.model, "design_vars": 30,
           "openblas_threads": os.environ["OPENBLAS_NUM_THREADS"],
           "numpy_madvise_hugepage": os.environ.get("NUMPY_MADVISE_HUGEPAGE", "unset (on)"),
           "load_avg_start": os.getloadavg()}
    pts = rng.random((args.n, 3)) * [4.0, 2.0, 1.0]
    pilots = rng.random((10, 3)) * [3.0, 1.5, 0.8] + [0.5, 0.25, 0.1]
    weights = rng.random(args.n)
    out["peak_mb_inputs"] = _peak_mb()
    if args.model == "omffd":
        prob = _omffd_problem(pts, pilots, weights, out)
    else:
        prob = _bare_problem(pts, weights, flat=args.model == "bare-flat")
    del pts  # the embedding (or the bare component) holds its own reference
    t0 = time.perf_counter()
    prob.setup(mode="rev")
    prob.final_setup()
    out["openmdao_setup_s"] = time.perf_counter() - t0
    out["peak_mb_after_setup"] = _peak_mb()

    prob.set_val("pilot_disp", rng.standard_normal((10, 3)) * 0.01)
    out["run_model_s"], out["run_model_cpu_s"] = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        prob.run_model()
        out["run_model_s"].append(time.perf_counter() - t0)
        out["run_model_cpu_s"].append(time.process_time() - c0)
    out["peak_mb_after_run_model"] = _peak_mb()
    out["vm_hwm_mb_after_run_model"] = _vm_hwm_mb()

    out["compute_totals_rev_s"], out["compute_totals_rev_cpu_s"] = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        totals = prob.compute_totals(of=["f"], wrt=["pilot_disp"])
        out["compute_totals_rev_s"].append(time.perf_counter() - t0)
        out["compute_totals_rev_cpu_s"].append(time.process_time() - c0)
    out["peak_mb"] = _peak_mb()
    out["vm_hwm_mb"] = _vm_hwm_mb()

    v = np.zeros((args.n, 3))
    v[:, 2] = weights
    if args.model == "omffd":
        out["matrix_free"] = bool(prob.model.ffd.lattice_to_mesh.matrix_free)
        emb = prob.model.ffd.lattice_to_mesh.embeddings["mesh"]
        ref = emb.rmatvec(v).ravel() @ prob.model.ffd.manipulation.operator
    else:
        dy = np.zeros((1000, 3))
        np.add.at(dy, np.arange(args.n) % 1000, v)  # the transpose of mesh[i] += y[i % 1000]
        spread = prob.model.spread if args.model == "bare-flat" else prob.model.ffd.spread
        ref = dy.ravel() @ spread._a
    got = totals["f", "pilot_disp"].ravel()
    out["totals_rel_error"] = float(np.abs(got - ref).max() / np.abs(ref).max())
    out["load_avg_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


def _omffd_problem(pts, pilots, weights, out):
    """``FFDGroup`` on the box lattice with the full mode built first (timed into ``out``)."""
    lat = omffd.Lattice.box([0, 0, 0], [4.0, 2.0, 1.0], (10, 10, 10), degree=3)
    out["lattice"] = "10x10x10 cubic B-spline box"
    # full mode (Sec. IV.C), once: the manipulation and the embedding, passed prebuilt
    t0 = time.perf_counter()
    dm = omffd.DirectManipulation(lat, pilots, method="physics", energy="box")
    _ = dm.operator  # build the operator now, not in the first run_model
    out["manipulation_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    emb = lat.embed(pts)
    out["embed_s"] = time.perf_counter() - t0
    out["peak_mb_after_full_mode"] = _peak_mb()
    prob = om.Problem(reports=False)  # no reports folder in the current directory
    prob.model.add_subsystem("ffd", FFDGroup(space=lat, manipulation=dm, points={"mesh": emb}),
                             promotes=["*"])
    prob.model.add_subsystem("obj", WeightedZSumComp(weights=weights), promotes=["*"])
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f")
    return prob


if __name__ == "__main__":
    main()
