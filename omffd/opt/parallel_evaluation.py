"""Batches of a surrogate driver evaluated across MPI ranks or sub-communicators (MPI).

The surrogate driver proposes its samples in batches (the initial design, then
``batch_size`` infill points per cycle); each sample is an independent run of the model, so a
batch spreads over *models*: groups of ``procs_per_model`` processes of the Problem's
communicator (OpenMDAO's ``DOEDriver`` convention, which needs petsc4py for a Problem on more
than one process), or -- with mpi4py alone -- one Problem per rank on ``COMM_SELF`` and the
batch spread over ``evaluation_comm``. Sample ``j`` of a batch runs on model ``j mod m``
(``m`` models); the results are gathered in batch order on every rank, so that every rank
adds the same samples and fits the same surrogates, and the cases are recorded once, in
order, by rank 0, with the data of the model that evaluated them. An evaluation that raises
:class:`~openmdao.core.analysis_error.AnalysisError` is a failed sample, as in a serial run;
any other exception on one rank is raised on every rank
(:class:`omffd.parallel.CollectiveError`), so no rank is left waiting.

:class:`ParallelEvaluation` is a mixin of :class:`~omffd.opt.surrogate_driver.SurrogateDriver`:
it declares the options ``procs_per_model`` and ``evaluation_comm``, splits the communicator
at setup and gives the driver :meth:`ParallelEvaluation._evaluate_batch`, which runs in
sequence when there is one model, the seed shared by every rank of an unseeded run
(``_run_seed``) and whether this rank reports (``_shows_progress``); the user's options are never
rewritten.
"""

import copy
import random

import numpy as np
from openmdao.utils.mpi import MPI

from omffd.opt.model_state import ModelState
from omffd.parallel.communicator import check_comm, collective

__all__ = ["ParallelEvaluation"]


class _Layout:
    """Which model this process belongs to, and the communicators of a parallel run."""

    def __init__(self, world, model_comm, self_mode, recording, msginfo):
        self.world, self.self_mode = world, self_mode
        root = model_comm.bcast(world.Get_rank(), root=0)
        roots = sorted(set(world.allgather(root)))
        self.color, self.n_models = roots.index(root), len(roots)
        self.model_root = model_comm.Get_rank() == 0
        # processes of the same rank in every model: their local vectors have one layout
        self.peers = world.Split(model_comm.Get_rank(), self.color)
        flags = world.allgather(bool(recording))
        if any(flags) and not all(flags):
            raise ValueError(f"{msginfo}: attach the same recorders to the driver on every "
                             f"rank (ranks {[r for r, f in enumerate(flags) if not f]} have "
                             "none): the ranks evaluate the cases and rank 0 records them all")
        self.recording = all(flags)


def _copied(values):
    """Return a copy of recorded values (arrays may be views of the model's vectors)."""
    if not isinstance(values, dict):
        return copy.deepcopy(values)
    return {k: np.array(v, copy=True) if isinstance(v, np.ndarray) else copy.deepcopy(v)
            for k, v in values.items()}


class _CaseCapture:
    """Stands in for the driver's recording manager: keeps the case data, records nothing.

    ``cases`` holds ``(data, metadata, derivatives)`` per recorded case, ``derivatives``
    the ``(totals, metadata)`` its ``record_derivatives`` gave (None without).
    """

    def __init__(self, manager):
        self._manager = manager
        self.cases = []

    def __getattr__(self, name):
        return getattr(self._manager, name)

    def record_iteration(self, requester, data, metadata):
        # the values may be views of the model's vectors: copy them before the next run
        data = {kind: _copied(values) for kind, values in data.items()}
        self.cases.append((data, dict(requester._case_meta), None))

    def record_derivatives(self, requester, data, metadata):
        # the total derivatives of the case just captured (the driver records them after it)
        if self.cases:
            case = self.cases[-1]
            self.cases[-1] = (case[0], case[1], (_copied(data), dict(metadata or {})))


class ParallelEvaluation:
    """Mixin of an OpenMDAO driver: evaluate batches of points over models in parallel.

    The driver calls :meth:`_evaluate_batch` with the scaled points of a batch instead of
    evaluating them one by one; it must provide ``_evaluate(xs) -> (f, c, ok, gradient)``
    (one recorded run of the model), ``_add_result(xs, f, c, ok, gradient) -> index`` (the
    bookkeeping of one sample) and ``_incumbent_index()``, and its ``_declare_options`` must call
    ``super()._declare_options()``.

    Options
    -------
    procs_per_model : int or None
        Processes per model when the Problem runs on several: the Problem's communicator is
        split into models of this many processes (which must divide their number) and each
        batch is spread over them. None (default): one model on every process, samples in
        sequence (a model distributed over all processes).
    evaluation_comm : mpi4py communicator or None
        With one Problem per rank (each on ``MPI.COMM_SELF``, mpi4py only), the ranks over
        which the batches are spread; every rank runs the same script and driver.

    Notes
    -----
    Every rank computes the surrogates and the infill search on the same gathered samples;
    the points of each batch are taken from rank 0 (the ranks agree bit for bit on one
    machine, and a driver without ``seed`` runs with a seed drawn on rank 0, see
    :meth:`_run_seed`). Only rank 0
    records (recorders attached on the other ranks stay closed) and shows the progress bar.
    ``final_state="restore"`` sends the kept state of the best sample from the model that
    evaluated it to the others, so every model ends at the best design.

    Examples
    --------
    >>> from omffd.opt.surrogate_driver import SurrogateDriver
    >>> driver = SurrogateDriver()  # serial unless procs_per_model or evaluation_comm is set
    >>> isinstance(driver, ParallelEvaluation), driver.options["procs_per_model"]
    (True, None)
    """

    def _declare_options(self):
        super()._declare_options()
        self.options.declare("procs_per_model", default=None, types=int, allow_none=True,
                             lower=1,
                             desc="Processes per model: split the Problem's communicator into "
                                  "models of this size and spread each batch over them "
                                  "(None: one model on all processes, samples in sequence)")
        self.options.declare("evaluation_comm", default=None, allow_none=True,
                             recordable=False,
                             desc="mpi4py communicator over which each batch is spread when "
                                  "every rank runs its own Problem on COMM_SELF")
        self._layout = None
        self._owner = {}

    # ------------------------------------------------------------------ set-up
    def _setup_comm(self, comm):
        self._layout = None
        ppm = self.options["procs_per_model"]
        if check_comm(self.options["evaluation_comm"], "evaluation_comm") is not None and (
                comm.size > 1):
            raise ValueError(f"{self.msginfo}: evaluation_comm is for one Problem per rank "
                             f"(on COMM_SELF); this Problem runs on {comm.size} processes: "
                             "use procs_per_model instead")
        if ppm is None or MPI is None or comm.size == 1:
            return super()._setup_comm(comm)
        if comm.size % ppm:
            raise ValueError(f"{self.msginfo}: procs_per_model={ppm} does not divide the "
                             f"{comm.size} processes of the Problem")
        self.comm = comm.Split(comm.rank // ppm, comm.rank)
        return self.comm

    def _parallel_layout(self):
        """Return the layout of a parallel run, or None for one model (once per setup).

        Collective over the ranks of the run: called from :meth:`_run` only, which every
        rank calls.
        """
        if self._layout is None:
            model_comm = self._problem().model.comm
            given = check_comm(self.options["evaluation_comm"], "evaluation_comm")
            self_mode = given is not None and given.Get_size() > 1
            world = given if self_mode else self._problem().comm
            layout = False
            if self_mode or (MPI is not None and world.size > 1
                             and model_comm.size < world.size):
                layout = _Layout(world, model_comm, self_mode, self._rec_mgr.has_recorders(),
                                 self.msginfo)
            self._layout = layout
        return self._layout or None

    def _setup_recording(self):
        given = check_comm(self.options["evaluation_comm"], "evaluation_comm")
        if given is not None and given.Get_size() > 1 and given.Get_rank() != 0:
            # one Problem per rank: the cases are recorded once, by rank 0 (decided from
            # this rank alone: final_setup may run on some ranks only, e.g. a run_model)
            if self._rec_mgr.has_recorders():
                self._filtered_vars_to_record = self._get_vars_to_record()
            return
        super()._setup_recording()

    # ------------------------------------------------------------------ run
    def _run(self):
        layout = self._parallel_layout()
        if layout is None:
            return super()._run()
        self._owner = {}
        result = super()._run()
        self._share_final_state(layout)
        return result

    def _run_seed(self, seed):
        """Return the seed of a run: `seed`, or for an unseeded parallel run rank 0's draw.

        Collective in a parallel run (called by the driver's ``run`` on every rank), so that
        every rank fits the same models and searches the same batches.
        """
        layout = self._parallel_layout()
        if seed is not None or layout is None:
            return seed
        world = layout.world
        return world.bcast(random.SystemRandom().randrange(2**31)
                           if world.Get_rank() == 0 else None, root=0)

    def _shows_progress(self):
        """Whether this rank shows the progress bar (rank 0 of a parallel run; bool)."""
        layout = self._parallel_layout()
        return layout is None or layout.world.Get_rank() == 0

    def _share_final_state(self, layout):
        """Send the best model state from the model that evaluated it to the other models."""
        i = self._incumbent_index()
        if self.options["final_state"] != "restore" or i not in self._owner:
            return
        owner = self._owner[i]
        model = self._problem().model
        state = layout.peers.bcast(ModelState(model) if layout.color == owner else None,
                                   root=owner)
        if layout.color != owner:
            state.restore(model)

    # ------------------------------------------------------------------ evaluation
    def _evaluate_batch(self, points):
        """Evaluate the scaled ``points`` (m, n_var) and add them, in order, as samples.

        Parameters
        ----------
        points : sequence of (n_var,) array_like
            Scaled design points (in a parallel run, rank 0's are evaluated).
        """
        points = [np.array(xs, dtype=float) for xs in points]
        layout = self._parallel_layout()
        if layout is None:
            for xs in points:
                self._add_result(xs, *self._evaluate(xs))
            return
        world = layout.world
        points = world.bcast(points if world.Get_rank() == 0 else None, root=0)
        base = self.iter_count
        mine = range(layout.color, len(points), layout.n_models)
        local, states, cases = {}, {}, []
        keep = self.options["final_state"] == "restore"
        capture = _CaseCapture(self._rec_mgr)
        with collective(world, f"{self.msginfo}: evaluating a batch of {len(points)}"):
            self._rec_mgr = capture
            try:
                for j in mine:
                    self.iter_count = base + j
                    local[j] = self._evaluate(points[j])
                    if keep:
                        states[j] = ModelState(self._problem().model)
            finally:
                self._rec_mgr = capture._manager
            cases = dict(zip(mine, capture.cases))
        results = {}
        for part in world.allgather(local if layout.model_root else {}):
            results.update(part)
        if layout.recording:
            self._record_in_order(layout, base, len(points),
                                  cases if layout.model_root else {})
        self.iter_count = base + len(points)
        for j, xs in enumerate(points):
            if j in states:  # the model holds sample j while the driver keeps its state
                states[j].restore(self._problem().model)
            self._owner[self._add_result(xs, *results[j])] = j % layout.n_models

    def _record_in_order(self, layout, base, count, cases):
        """Record the gathered cases ``base .. base + count - 1`` on rank 0, in order.

        A case's total derivatives (option ``gradients``), from whichever rank evaluated
        it, are recorded right after it, with its iteration coordinate.
        """
        every = layout.world.gather(cases, root=0)
        if layout.world.Get_rank() != 0:
            return
        merged = {}
        for part in every:
            merged.update(part)
        name = self._get_name()
        for j in range(count):
            data, meta, derivatives = merged[j]
            self._case_meta = meta
            self._recording_iter.push((name, base + j))
            try:
                self._rec_mgr.record_iteration(self, data, self._get_recorder_metadata(name))
                if derivatives is not None:  # with the case's iteration coordinate
                    self._rec_mgr.record_derivatives(self, *derivatives)
            finally:
                self._recording_iter.pop()
