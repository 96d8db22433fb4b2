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

Run ``python benchmarks/bench_om.py [--n 2600000] [--repeat 2]``; prints JSON.
"""

import argparse
import json
import os
import resource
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


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=2_600_000)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    out = {"n_points": args.n, "lattice": "10x10x10 cubic B-spline box", "design_vars": 30,
           "openblas_threads": os.environ["OPENBLAS_NUM_THREADS"],
           "numpy_madvise_hugepage": os.environ.get("NUMPY_MADVISE_HUGEPAGE", "unset (on)"),
           "load_avg_start": os.getloadavg()}
    lat = omffd.Lattice.box([0, 0, 0], [4.0, 2.0, 1.0], (10, 10, 10), degree=3)
    pts = rng.random((args.n, 3)) * [4.0, 2.0, 1.0]
    pilots = rng.random((10, 3)) * [3.0, 1.5, 0.8] + [0.5, 0.25, 0.1]
    weights = rng.random(args.n)
    out["peak_mb_inputs"] = _peak_mb()

    # full mode (Sec. IV.C), once: the manipulation and the embedding, passed prebuilt
    t0 = time.perf_counter()
    dm = omffd.DirectManipulation(lat, pilots, method="physics", energy="box")
    _ = dm.operator  # build the operator now, not in the first run_model
    out["manipulation_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    emb = lat.embed(pts)
    out["embed_s"] = time.perf_counter() - t0
    del pts  # the embedding holds its own copy of the coordinates
    out["peak_mb_after_full_mode"] = _peak_mb()

    prob = om.Problem(reports=False)  # no reports folder in the current directory
    prob.model.add_subsystem("ffd", FFDGroup(space=lat, manipulation=dm, points={"mesh": emb}),
                             promotes=["*"])
    prob.model.add_subsystem("obj", WeightedZSumComp(weights=weights), promotes=["*"])
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f")
    t0 = time.perf_counter()
    prob.setup(mode="rev")
    prob.final_setup()
    out["openmdao_setup_s"] = time.perf_counter() - t0
    out["matrix_free"] = bool(prob.model.ffd.lattice_to_mesh.matrix_free)
    out["peak_mb_after_setup"] = _peak_mb()

    prob.set_val("pilot_disp", rng.standard_normal((10, 3)) * 0.01)
    out["run_model_s"], out["run_model_cpu_s"] = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        prob.run_model()
        out["run_model_s"].append(time.perf_counter() - t0)
        out["run_model_cpu_s"].append(time.process_time() - c0)
    out["peak_mb_after_run_model"] = _peak_mb()

    out["compute_totals_rev_s"], out["compute_totals_rev_cpu_s"] = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        totals = prob.compute_totals(of=["f"], wrt=["pilot_disp"])
        out["compute_totals_rev_s"].append(time.perf_counter() - t0)
        out["compute_totals_rev_cpu_s"].append(time.process_time() - c0)
    out["peak_mb"] = _peak_mb()

    emb = prob.model.ffd.lattice_to_mesh.embeddings["mesh"]
    v = np.zeros((args.n, 3))
    v[:, 2] = weights
    ref = emb.rmatvec(v).ravel() @ prob.model.ffd.manipulation.operator
    got = totals["f", "pilot_disp"].ravel()
    out["totals_rel_error"] = float(np.abs(got - ref).max() / np.abs(ref).max())
    out["load_avg_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
