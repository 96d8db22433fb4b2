"""The results folder of an ``omffd wing`` run: its ``run.json`` manifest and recorder files.

A :class:`WingRunFolder` creates the folder of a new run, or checks that the run recorded in
it is the one being continued (same seed, budget, constraint set, wave-drag model and form
of the surrogate levels' design constraints); it keeps the manifest, the list of recorder
files of each level and attempt, written atomically after every change.
"""

import contextlib
import json
import os
import sqlite3
import tempfile

from omffd._messages import plain
from omffd._openmdao import om
from omffd.io.atomic_file import AtomicFile

__all__ = ["WingRunFolder"]

#: File name of the manifest in the results folder.
MANIFEST = "run.json"
#: How the surrogate levels see the design constraints: the outputs of the wing model they
#: constrain (every station's ratio, one kriging model each; the smooth aggregates; the
#: smallest ratios).
SURROGATE_CONSTRAINTS = {"station": ("thickness_ratio", "le_radius_ratio"),
                         "ks": ("thickness_ks", "le_radius_ks"),
                         "min": ("thickness_min", "le_radius_min")}


def _make_folder(path):
    """Create the results folder, or raise a ValueError saying why not in words."""
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass  # can files be written there?
    except OSError as err:
        parent = path
        while not os.path.exists(parent) and os.path.dirname(parent) != parent:
            parent = os.path.dirname(parent)
        if not os.path.isdir(parent):
            where = f"{parent!r} is a file, not a folder"
        elif parent != path:
            where = (f"{parent!r} does not let omffd create folders in it (no write "
                     "permission, or a read-only or virtual file system)")
        else:
            where = f"omffd cannot write files in it ({(err.strerror or str(err)).lower()})"
        raise ValueError(f"cannot use {path!r} as the results folder: {where}; choose "
                         "another --out") from None


def _budget_difference(old, new):
    """Say in words how a recorded budget (a dict) differs from ``new`` (a WingBudget)."""
    want = new.as_dict()
    if not isinstance(old, dict):
        return f"no budget recorded, not budget {new.name}"
    if old.get("name") != new.name:
        hint = (f"; continue it with --budget {old['name']}"
                if old.get("name") in ("quick", "default", "paper") else "")
        return f"budget {old.get('name')}, not {new.name}{hint}"
    fields = [k for k in want if k != "name" and old.get(k) != want[k]]
    return (f"budget {new.name} with " + ", ".join(f"{k} {plain(old.get(k))}" for k in fields)
            + " where this version's has " + ", ".join(f"{want[k]}" for k in fields)
            + "; continue it with the omffd version that started it, or start a new run in "
            "another --out")


class WingRunFolder:
    """The results folder of one wing run and its manifest.

    Parameters
    ----------
    out : str
        Absolute path of the folder. Without ``restart`` it must be new or empty (it is
        created); with ``restart`` it must hold the manifest of a run with the same settings.
    budget : WingBudget
        The run's budget.
    seed : int
        The run's seed.
    constraints : str
        The constraint set (``"design"`` or ``"paper"``).
    wave_drag : str
        The wave-drag model (``"strip"`` or ``"oas"``).
    restart : bool
        Continue the run recorded in ``out``.
    surrogate_constraints : str
        What the surrogate levels constrain with the design constraint set (a key of
        :data:`SURROGATE_CONSTRAINTS`). A restart with another form is refused (the recorded
        samples carry the constraints of one form); with the paper's set the form changes
        nothing and is not checked. A run recorded before the manifest kept the form has it
        read from its recorder files (the design-constraint outputs they hold), since two
        forms were written without it: ``"min"``, the only one before the form could be
        chosen, then ``"station"``, the default since.

    Attributes
    ----------
    manifest : dict
        ``budget``, ``seed``, ``constraints``, ``wave_drag``, ``surrogate_constraints``,
        ``recorders`` (file names of each level's attempts), ``complete`` and, once run,
        ``reference``.

    Raises
    ------
    ValueError
        If ``out`` cannot be written, holds another run (without ``restart``), holds no run
        or one with other settings (with ``restart``); the message names the option to use.

    Examples
    --------
    >>> import os, tempfile
    >>> from omffd.cases.wing_budget import WingBudget
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = os.path.join(tmp, "run")
    ...     folder = WingRunFolder(out, WingBudget.named("quick"), 0, "design", "strip")
    ...     folder.save()
    ...     recorder, previous = folder.new_recorder("coarse")
    ...     again = WingRunFolder(out, WingBudget.named("quick"), 0, "design", "strip",
    ...                           restart=True)
    ...     os.path.basename(recorder), previous, again.manifest["recorders"]["coarse"]
    ('coarse.0.sql', [], ['coarse.0.sql'])
    """

    def __init__(self, out, budget, seed, constraints, wave_drag, restart=False,
                 surrogate_constraints="station"):
        if surrogate_constraints not in SURROGATE_CONSTRAINTS:
            raise ValueError(f"surrogate_constraints must be one of "
                             f"{list(SURROGATE_CONSTRAINTS)}, got {plain(surrogate_constraints)}")
        self.out, self.budget, self.seed = out, budget, seed
        self.constraints, self.wave_drag, self.restart = constraints, wave_drag, restart
        self.surrogate_constraints = surrogate_constraints
        self.manifest = self._open()

    def path(self, name):
        """Return the path of ``name`` in the folder.

        Parameters
        ----------
        name : str
            A file or folder name.

        Returns
        -------
        str
        """
        return os.path.join(self.out, name)

    def _open(self):
        path = self.path(MANIFEST)
        if os.path.exists(path):
            with open(path) as f:
                manifest = json.load(f)
            if not self.restart:
                raise ValueError(f"{self.out!r} already holds a wing run; continue it with "
                                 "--restart or choose another --out")
            if manifest.get("seed") != self.seed:
                raise ValueError(f"cannot restart: the run in {self.out!r} has seed "
                                 f"{plain(manifest.get('seed'))}, not {self.seed}; continue it "
                                 f"with --seed {plain(manifest.get('seed'))}")
            if manifest.get("budget") != self.budget.as_dict():
                raise ValueError(f"cannot restart: the run in {self.out!r} has "
                                 f"{_budget_difference(manifest.get('budget'), self.budget)}")
            for key, want in (("constraints", self.constraints),
                              ("wave_drag", self.wave_drag)):
                if manifest.get(key) != want:
                    option = "--" + key.replace("_", "-")
                    raise ValueError(f"cannot restart: the run in {self.out!r} has {key} "
                                     f"{manifest.get(key)!r}, not {want!r}; continue it with "
                                     f"{option} {manifest.get(key)}")
            self._check_form(manifest)
            return manifest
        if self.restart:
            raise ValueError(f"cannot restart: {self.out!r} holds no wing run ({MANIFEST} is "
                             "missing)")
        if os.path.isdir(self.out) and os.listdir(self.out):
            raise ValueError(f"{self.out!r} exists and is not empty; choose a new --out folder")
        _make_folder(self.out)
        return {"budget": self.budget.as_dict(), "seed": self.seed,
                "constraints": self.constraints, "wave_drag": self.wave_drag,
                "surrogate_constraints": self.surrogate_constraints,
                "recorders": {"coarse": [], "fine": []}, "complete": False}

    def _recorded_form(self, manifest):
        """Return the form the recorder files show and the file, or (None, None)."""
        for level in ("coarse", "fine"):
            for name in manifest.get("recorders", {}).get(level, []):
                path = self.path(name)
                if not os.path.exists(path):
                    continue
                try:
                    names = om.CaseReader(path).problem_metadata["variables"]
                except (OSError, KeyError, ValueError, sqlite3.Error):
                    continue          # an attempt killed before it wrote its metadata
                for form, outputs in SURROGATE_CONSTRAINTS.items():
                    if outputs[0] in names:
                        return form, name
        return None, None

    def _check_form(self, manifest):
        """Refuse a restart whose surrogate constraint form is not the recorded one."""
        want, source = self.surrogate_constraints, ""
        if "surrogate_constraints" not in manifest:      # written before the manifest kept it
            form, name = self._recorded_form(manifest)
            if form is not None:
                source = (f" (read from its recorder file {name}: the run predates "
                          f"{MANIFEST} keeping the form)")
            manifest["surrogate_constraints"] = want if form is None else form
        have = manifest["surrogate_constraints"]
        if have != want and manifest.get("constraints") == "design":
            raise ValueError(f"cannot restart: the run in {self.out!r} has "
                             f"surrogate_constraints {have!r}{source}, not {want!r}; continue "
                             f"it with WingStudy(surrogate_constraints={have!r})")

    def save(self):
        """Write the manifest (atomically: a temporary file, then a rename)."""
        with AtomicFile(self.path(MANIFEST)) as tmp, open(tmp, "w") as f:
            json.dump(self.manifest, f, indent=2)

    def new_recorder(self, level):
        """Name the recorder file of a new attempt of ``level`` and save the manifest.

        Parameters
        ----------
        level : {"coarse", "fine"}
            The surrogate level.

        Returns
        -------
        path : str
            The new recorder file, ``<level>.<k>.sql`` (``k`` the attempt).
        previous : list of str
            The recorder files of the earlier attempts that exist (to restart from).
        """
        files = self.manifest["recorders"][level]
        name = f"{level}.{len(files)}.sql"
        files.append(name)
        self.save()
        previous = [self.path(f) for f in files[:-1] if os.path.exists(self.path(f))]
        return self.path(name), previous

    @contextlib.contextmanager
    def openmdao_workdir(self):
        """Let OpenMDAO write its ``*_out`` folders under ``openmdao/`` of the folder.

        Yields
        ------
        None
            While the block runs, ``OPENMDAO_WORKDIR`` names the folder; restored after.
        """
        old = os.environ.get("OPENMDAO_WORKDIR")
        os.environ["OPENMDAO_WORKDIR"] = self.path("openmdao")
        try:
            yield
        finally:
            if old is None:
                os.environ.pop("OPENMDAO_WORKDIR", None)
            else:
                os.environ["OPENMDAO_WORKDIR"] = old
