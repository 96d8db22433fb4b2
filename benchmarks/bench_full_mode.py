"""Full mode on a box, a rectilinear net and a warped net, in one run.

A 10x10x10 cubic B-spline lattice over ``[0, 4] x [0, 2] x [0, 1]``, three ways:

- ``box``: ``Lattice.box`` (control points at the Greville abscissae: the map is affine);
- ``rectilinear``: control points at ``linspace`` in each direction (``Lattice(grid)``):
  the map is separable, ``x`` from ``s`` alone and so on, but not affine;
- ``warped``: the box's control net smoothly warped (``y += 0.15 sin(x) (1 + 0.3 z)``,
  ``z += 0.1 cos(0.7 x + y)``), a curvilinear lattice.

``--n`` mesh nodes (default 1e6) drawn inside each lattice (the image of uniform random
parametric points) with per-node control volumes (``EnergyDomain.mesh_nodes``, ``p = 1``),
4 pilots, ``freeze="all"``. Timed: the embedding of the nodes (``Lattice.embed``), the
stiffness over all nodes and the factorization (``DirectManipulation`` with the nodes as the
energy's points: its locate of them reuses the embedding's inversion), and their sum, the
full mode. Each is the best of ``--repeat`` runs, each on a lattice built anew, after a first
untimed embedding (this VM is slow the first time a process touches fresh memory).
The ratios are against the box of the same run. Wall-clock and CPU times (``process_time``,
both threads summed) are both printed: on a shared machine the wall clock includes the time
other processes take, the CPU time does not. The warped net's stiffness is mostly one GEMM a
cell (the Gram of the physical gradients), so the OpenBLAS kernels in use (printed; set by
``OPENBLAS_CORETYPE``, e.g. ``SkylakeX`` for the AVX-512 ones) move its ratio to the box.

Run ``python benchmarks/bench_full_mode.py [--n 1000000] [--repeat 2]``; prints a table
and JSON.
"""

import argparse
import json
import os
import time

import numpy as np
from threadpoolctl import threadpool_info

import omffd

LO, HI = np.array([0.0, 0.0, 0.0]), np.array([4.0, 2.0, 1.0])
SHAPE = (10, 10, 10)


def lattices():
    """Builders of the three lattices of the table, by name."""
    box = omffd.Lattice.box(LO, HI, SHAPE, degree=3)
    axes = [np.linspace(LO[d], HI[d], SHAPE[d]) for d in range(3)]
    rect = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    cp = box.control_points.copy()
    x, y, z = cp[..., 0], cp[..., 1], cp[..., 2]
    cp[..., 1] = y + 0.15 * np.sin(x) * (1 + 0.3 * z)
    cp[..., 2] = z + 0.1 * np.cos(0.7 * x + y)
    return {"box": lambda: omffd.Lattice.box(LO, HI, SHAPE, degree=3),
            "rectilinear": lambda: omffd.Lattice(rect, degree=3),
            "warped": lambda: omffd.Lattice(cp, degree=3)}


def measure(build, n, repeat, rng):
    """Time embedding, stiffness + factorization and full mode; one row of the table.

    Each repeat builds the lattice anew (untimed), embeds the nodes and builds the
    manipulation with the nodes as the energy's integration points, as a full mode does:
    the manipulation's locate of the nodes then reuses the embedding's inversion.
    """
    params = rng.random((n, 3))
    pts = build().evaluate(params)
    volumes = rng.uniform(0.5, 1.5, n) / n
    pilot_params = np.array([[0.3, 0.4, 0.5], [0.6, 0.5, 0.4], [0.5, 0.3, 0.6],
                             [0.4, 0.6, 0.3]])
    build().embed(pts)  # first touch of the memory, untimed
    energy = omffd.EnergyDomain.mesh_nodes(pts, volumes, p=1.0)
    embed = stiff = embed_cpu = stiff_cpu = np.inf
    for _ in range(repeat):
        lat = build()
        pilots = lat.evaluate(pilot_params)
        t0, c0 = time.perf_counter(), time.process_time()
        emb = lat.embed(pts)
        t1, c1 = time.perf_counter(), time.process_time()
        dm = omffd.DirectManipulation(lat, pilots, energy=energy, freeze="all")
        t2, c2 = time.perf_counter(), time.process_time()
        embed, stiff = min(embed, t1 - t0), min(stiff, t2 - t1)
        embed_cpu, stiff_cpu = min(embed_cpu, c1 - c0), min(stiff_cpu, c2 - c1)
    dX = np.full((4, 3), 0.01)
    return {"embed_s": embed, "stiffness_factorization_s": stiff, "full_s": embed + stiff,
            "embed_cpu_s": embed_cpu, "stiffness_factorization_cpu_s": stiff_cpu,
            "full_cpu_s": embed_cpu + stiff_cpu,
            "is_affine": lat.is_affine, "separable": lat.separable_map is not None,
            "outside": emb.n_outside,
            "max_param_error": float(np.nanmax(np.abs(emb.params - params))),
            "pilot_rmse": dm.pilot_rmse(dX, dm.solve(dX))}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--only", nargs="*", default=None, help="lattice names to run")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    blas = [i for i in threadpool_info() if i.get("internal_api") == "openblas"]
    out = {"n_nodes": args.n, "load_before": os.getloadavg()[0],
           "openblas_core": blas[0].get("architecture") if blas else None, "rows": {}}
    for name, build in lattices().items():
        if args.only and name not in args.only and name != "box":
            continue
        out["rows"][name] = measure(build, args.n, args.repeat, rng)
    out["load_after"] = os.getloadavg()[0]
    box = out["rows"]["box"]
    print(f"{args.n:.1e} nodes, 10^3 cubic lattice, freeze='all', 4 pilots "
          f"(load {out['load_before']:.2f} -> {out['load_after']:.2f}; OpenBLAS kernels "
          f"{out['openblas_core']})")
    for clock, suffix in (("wall clock", "_s"), ("CPU time, both threads", "_cpu_s")):
        print(f"{clock:24s} {'embedding':>16s} {'stiffness+fact.':>16s} {'full mode':>16s}")
        for name, row in out["rows"].items():
            cells = [f"{row[k + suffix]:6.2f} s ({row[k + suffix] / box[k + suffix]:4.1f}x)"
                     for k in ("embed", "stiffness_factorization", "full")]
            print(f"{name:24s} " + " ".join(f"{c:>16s}" for c in cells))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
