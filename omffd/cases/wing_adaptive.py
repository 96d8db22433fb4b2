"""The adaptive fine level of the wing: new pilots chosen by the coarse level's significance.

The seed paper chose its finer level by hand (pilots added at 60 % and 80 % of the semispan,
Sec. V.B, Fig. 20) and names as future work an automatic adaptive parameterization "which adds
new design variables based on the observed significance of each design variable on coarser
levels" (Sec. V.C), estimated by an analysis of variance of the kriging model.
:class:`AdaptivePilots` does that for the wing: from a pool of candidate variables -- the
``x`` and ``z`` displacements of a leading- or trailing-edge pilot at 30, 50, 60, 70, 80 or
90 % of the semispan -- it takes those with the largest significance interpolated from the
coarse variables (:meth:`AdaptivePilots.choose` gives the rule and its reasoning), ranked by
:func:`omffd.opt.hierarchical.select_by_significance`, skipping every candidate closer in span
than the lattice's spanwise layer spacing (:meth:`AdaptivePilots.layer_spacing`) to another
pilot of its edge and direction.
"""

from dataclasses import dataclass, field

import numpy as np

from omffd._messages import plain
from omffd.opt.hierarchical import select_by_significance
from omffd.opt.sobol import SobolIndices

__all__ = ["AdaptivePilots"]

#: Spanwise stations of the candidate pilots (fractions of the semispan).
CANDIDATE_STATIONS = (0.3, 0.5, 0.6, 0.7, 0.8, 0.9)
#: Edges and displacement directions of the candidates, in the order of the score arrays.
EDGES, DIRECTIONS = ("LE", "TE"), ("x", "z")


def _candidate_name(eta, edge, direction):
    return f"{EDGES[edge]} {100 * eta:.0f}% {DIRECTIONS[direction]}"


def _too_close(eta, placed, min_spacing):
    """Return the reason a candidate at ``eta`` is skipped, or None.

    ``placed`` maps the name of each pilot of the candidate's edge and direction (coarse and
    chosen) to its station.
    """
    if not placed:
        return None
    name, at = min(placed.items(), key=lambda item: abs(item[1] - eta))
    gap = abs(at - eta)
    if gap >= min_spacing:
        return None
    return (f"{gap:.3f} of the semispan from {name}, closer than the lattice's layer "
            f"spacing {min_spacing:.3f}")


@dataclass(frozen=True)
class AdaptivePilots:
    """The candidate variables of the fine wing level, their scores and the chosen ones.

    Build it with :meth:`choose`; :meth:`refine_arguments` gives what
    :meth:`omffd.aero.wing_parameterization.WingParameterization.refine` takes.

    Attributes
    ----------
    stations : (m,) ndarray
        Spanwise stations of the candidates.
    scores : (m, 2, 2) ndarray
        Score of each candidate (station, edge: LE 0 / TE 1, direction: ``x`` 0 / ``z`` 1).
    chosen : tuple of str
        Names of the chosen candidates (``"TE 80% z"``), highest score first.
    min_spacing : float
        The spacing rule's smallest spanwise distance between two pilots of one edge and
        direction (fraction of the semispan; 0: no rule).
    skipped : dict
        Name of each candidate the spacing rule excludes (whether or not its score would
        have been high enough) to the reason, in words.

    Examples
    --------
    A hand-made coarse significance (stations 20 % fixed, 40 % and the tip; 8 pilot variables
    and the angle of attack) where the trailing-edge ``z`` of the tip dominates:

    >>> total = np.array([0.02, 0.01, 0.03, 0.05, 0.04, 0.02, 0.06, 0.60, 0.17])
    >>> sobol = SobolIndices(first=total, total=total, variance=1.0,
    ...                      names=tuple(f"x{i}" for i in range(9)))
    >>> choice = AdaptivePilots.choose(sobol, [0.2, 0.4, 1.0], n_select=2)
    >>> choice.chosen
    ('TE 90% z', 'TE 80% z')
    >>> stations, free = choice.refine_arguments()
    >>> stations.tolist(), free.shape, int(free.sum())
    ([0.8, 0.9], (2, 2, 2), 2)

    With pilots kept 15 % of the semispan apart (as the DLR-F4's lattice layers are), the
    90 % candidate is too close to the tip and 70 % is next to 80 %:

    >>> spaced = AdaptivePilots.choose(sobol, [0.2, 0.4, 1.0], n_select=2, min_spacing=0.15)
    >>> spaced.chosen
    ('TE 80% z', 'TE 60% z')
    >>> spaced.skipped["TE 90% z"]
    "0.100 of the semispan from TE 100% z (coarse), closer than the lattice's layer spacing 0.150"
    """

    stations: np.ndarray
    scores: np.ndarray
    chosen: tuple
    min_spacing: float = 0.0
    skipped: dict = field(default_factory=dict)

    @staticmethod
    def layer_spacing(parameterization):
        """Return the spanwise spacing of the lattice's control-point layers.

        The lattice is a tensor-product B-spline whose spanwise control-point layers sit at
        the Greville abscissae of a clamped, uniform knot vector: inside they are one knot
        span apart, and only next to the root and beyond the tip, where the clamped knots
        crowd them, closer. One knot span is the shortest spanwise wavelength of the
        deformation the lattice resolves, so the largest gap between adjacent layers (the
        inner spacing) is returned, not the crowded end ones.

        Parameters
        ----------
        parameterization : WingParameterization
            Any level of the wing (its ``lattice`` and ``geometry`` are read).

        Returns
        -------
        float
            The spacing as a fraction of the semispan (0.151 for the DLR-F4's 10 layers
            over 1.06 semispans).
        """
        geo = parameterization.geometry
        y = np.unique(parameterization.lattice.control_points[0, :, 0, 1])
        return float(np.diff(y).max() / geo.semispan)

    @classmethod
    def choose(cls, sobol, stations, n_select=8, candidates=CANDIDATE_STATIONS,
               min_spacing=0.0):
        """Score every candidate by the coarse significance and choose the best ones.

        The rule: for each edge and direction separately, the total Sobol indices ``ST`` of
        the coarse variables of that edge and direction, at their stations, are interpolated
        linearly in span to the candidate's station; the innermost coarse station, whose
        pilots are fixed, counts as ``ST = 0``. The candidates are taken in the order of their
        scores (:func:`~omffd.opt.hierarchical.select_by_significance`; among equal scores
        the first in the order station, edge, direction) until ``n_select`` are chosen,
        skipping every candidate closer in span than ``min_spacing`` to a pilot of its edge
        and direction: a coarse one (the fixed innermost included) or one chosen before it.

        The reasoning: a new pilot between two coarse pilots of its edge refines the
        deformation between them, which the coarse level moves roughly as a blend of its
        two neighbours' displacements, weighted by the distance to each (not exactly: the
        deformation between pilots is the energy minimum, not an interpolation); how much
        its variable matters is estimated by the same blend of theirs. Scoring per edge and
        direction (not per station) keeps the leading-edge sweep (``LE x``), the chord
        (``TE x``), the height and twist (``LE z``, ``TE z``) apart, as the coarse indices
        measure them;
        interpolating rather than attaching each candidate to its nearest coarse station
        gives candidates at different spans different scores (the nearest station would
        give 30-70 % the same one); and the fixed root, which the optimizer cannot move,
        lowers the scores of the candidates near it. The indices are those of the kriging
        model of the drag over the coarse design box, not of the constraints. A chosen
        candidate adds only its own direction as a variable; the pilot's other direction
        is left to the energy minimum (``WingParameterization.refine``'s ``free``).

        The spacing rule: the lattice moves the surface through control-point layers one
        knot span apart (:meth:`layer_spacing`). Two pilots of one edge and direction
        closer than that prescribe, within one knot span, two independent displacements of
        the same component; the lattice can meet them only by moving neighbouring layers far
        in opposite directions, so the surface between and around the pilots ripples, moving
        many times as far as the pilots do (measured on the wing in docs/wing.rst). Pilots
        of different directions, or of the other edge, do not compete for the same control
        points' component and are not spaced. :class:`~omffd.cases.wing_study.WingStudy`
        passes the lattice's spacing; with fewer than ``n_select`` candidates left the
        choice is shorter.

        Parameters
        ----------
        sobol : SobolIndices
            The coarse level's indices, variables in the order of
            :class:`~omffd.aero.wing_parameterization.WingParameterization` with every
            direction free (stations after the first, LE then TE, ``x`` then ``z``), then any
            others (the angle of attack: ignored).
        stations : (s,) array_like
            The coarse stations, the first (fixed) one innermost and increasing.
        n_select : int
            Number of candidate variables to choose (8: as many as the pilots at 60 % and
            80 % add).
        candidates : sequence of float
            Stations of the candidates, strictly between the first and the last coarse
            station and none of them.
        min_spacing : float
            Smallest spanwise distance (fraction of the semispan) between two pilots of one
            edge and direction; 0 (the default) turns the rule off.

        Returns
        -------
        AdaptivePilots
        """
        if not isinstance(sobol, SobolIndices):
            raise TypeError(f"sobol must be a SobolIndices (the coarse level's significance), "
                            f"got {type(sobol).__name__}")
        eta = np.asarray(stations, dtype=float)
        if eta.ndim != 1 or eta.size < 2 or np.any(np.diff(eta) <= 0):
            raise ValueError(f"stations must be at least 2 increasing fractions of the "
                             f"semispan, got {plain(stations)}")
        cand = np.asarray(candidates, dtype=float)
        if cand.ndim != 1 or cand.size == 0 or cand.min() <= eta[0] or cand.max() >= eta[-1] \
                or np.any(np.isin(cand, eta)) or np.unique(cand).size != cand.size:
            raise ValueError(f"candidates must be distinct stations strictly between "
                             f"{eta[0]:.3g} and {eta[-1]:.3g} and not coarse ones, got "
                             f"{plain(candidates)}")
        if not np.isfinite(min_spacing) or min_spacing < 0:
            raise ValueError(f"min_spacing must be a non-negative fraction of the semispan, "
                             f"got {plain(min_spacing)}")
        n_var = 4 * (eta.size - 1)
        total, first = (np.asarray(a, dtype=float).ravel() for a in (sobol.total, sobol.first))
        if total.size < n_var:
            raise ValueError(f"sobol must have at least {n_var} variables (4 per station "
                             f"after the first), got {total.size}")

        def along_span(index):         # (s - 1, 2, 2) indices -> (m, 2, 2) at the candidates
            per = np.concatenate([np.zeros((1, 2, 2)), np.clip(index[:n_var], 0.0, None)
                                  .reshape(-1, 2, 2)])
            return np.stack([[np.interp(cand, eta, per[:, e, d]) for d in range(2)]
                             for e in range(2)]).transpose(2, 0, 1)

        scores, firsts = along_span(total), along_span(first)
        names = [_candidate_name(h, e, d) for h in cand for e in range(2) for d in range(2)]
        interpolated = SobolIndices(first=firsts.ravel(), total=scores.ravel(),
                                    variance=sobol.variance, names=tuple(names))
        attached = {n: [i] for i, n in enumerate(names)}
        select_by_significance(interpolated, attached, n_select)      # checks n_select
        ranked = select_by_significance(interpolated, attached, len(names))
        chosen, skipped = cls._spaced(ranked, cand, eta, n_select, float(min_spacing))
        return cls(stations=cand, scores=scores, chosen=chosen, min_spacing=float(min_spacing),
                   skipped=skipped)

    @staticmethod
    def _spaced(ranked, cand, eta, n_select, min_spacing):
        """Walk the ranked candidates, keep the spaced ones; return chosen and skipped."""
        where = {_candidate_name(h, e, d): (h, e, d) for h in cand for e in range(2)
                 for d in range(2)}
        placed = {(e, d): {f"{_candidate_name(h, e, d)} ({'fixed' if i == 0 else 'coarse'})": h
                           for i, h in enumerate(eta)} for e in range(2) for d in range(2)}
        chosen = []
        for name in ranked:
            h, e, d = where[name]
            if len(chosen) < n_select and _too_close(h, placed[e, d], min_spacing) is None:
                chosen.append(name)
                placed[e, d][f"{name} (chosen)"] = h
        skipped = {}
        for name in ranked:                     # against the final pilots, every candidate
            if name in chosen:
                continue
            h, e, d = where[name]
            reason = _too_close(h, placed[e, d], min_spacing)
            if reason is not None:
                skipped[name] = reason
        return tuple(chosen), skipped

    @property
    def free(self):
        """(m, 2, 2) bool ndarray: The chosen candidates (station, edge, direction)."""
        names = [[[_candidate_name(h, e, d) for d in range(2)] for e in range(2)]
                 for h in self.stations]
        return np.isin(np.array(names), self.chosen)

    def refine_arguments(self):
        """Return the stations and free directions of the chosen pilots.

        Returns
        -------
        stations : (k,) ndarray
            The candidate stations with at least one chosen variable.
        free : (k, 2, 2) bool ndarray
            The chosen variables there (the ``free`` of ``WingParameterization.refine``).
        """
        free = self.free
        used = free.any(axis=(1, 2))
        return self.stations[used], free[used]

    def markdown(self):
        """Return the scores of every candidate as a Markdown document, highest first.

        Returns
        -------
        str
            A heading, a sentence on the rule, then a table with one row per candidate:
            name, score (interpolated total index), chosen or not, and for each candidate
            the spacing rule excludes, why.
        """
        rows = sorted(((float(self.scores[i, e, d]), _candidate_name(h, e, d))
                       for i, h in enumerate(self.stations) for e in range(2)
                       for d in range(2)), key=lambda r: -r[0])
        rule = ("" if self.min_spacing == 0 else
                f" Skipped: every candidate closer than {self.min_spacing:.3f} of the semispan "
                "(the lattice's spanwise layer spacing) to a coarse or chosen pilot of its "
                "edge and direction.")
        lines = ["# Adaptive fine level", "", "The fine level's new variables: the candidates "
                 "of highest score, the coarse level's total Sobol indices of the same edge "
                 "and direction interpolated along the span (AdaptivePilots.choose)." + rule,
                 "", "| candidate | score (interpolated ST) | chosen | skipped because |",
                 "|---|---:|:---:|---|"]
        lines += [f"| {name} | {score:.4f} | {'yes' if name in self.chosen else ''} | "
                  f"{self.skipped.get(name, '')} |" for score, name in rows]
        return "\n".join(lines)

    def as_dict(self):
        """Return the choice as plain data (for ``run.json`` and ``summary.json``).

        Returns
        -------
        dict
            ``stations``, ``chosen`` (names, highest score first), ``scores`` (name to
            score), ``min_spacing`` and ``skipped`` (name to reason); :meth:`from_dict`
            reads it back.
        """
        return {"stations": self.stations.tolist(), "chosen": list(self.chosen),
                "min_spacing": self.min_spacing, "skipped": dict(self.skipped),
                "scores": {_candidate_name(h, e, d): float(self.scores[i, e, d])
                           for i, h in enumerate(self.stations) for e in range(2)
                           for d in range(2)}}

    @classmethod
    def from_dict(cls, data):
        """Rebuild a choice from :meth:`as_dict`'s data (a restarted run keeps its choice).

        Parameters
        ----------
        data : dict
            ``stations``, ``chosen`` and ``scores``; ``min_spacing`` and ``skipped`` if
            recorded (a choice recorded before the spacing rule existed had none: 0 and no
            skipped candidates).

        Returns
        -------
        AdaptivePilots
        """
        try:
            stations = np.asarray(data["stations"], dtype=float)
            scores = np.array([[[data["scores"][_candidate_name(h, e, d)] for d in range(2)]
                                for e in range(2)] for h in stations], dtype=float)
            chosen = tuple(str(c) for c in data["chosen"])
            min_spacing = float(data.get("min_spacing", 0.0))
            skipped = {str(k): str(v) for k, v in data.get("skipped", {}).items()}
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"data must hold the stations, scores and chosen candidates of "
                             f"AdaptivePilots.as_dict(), got {plain(data)} ({err})") from None
        return cls(stations=stations, scores=scores.reshape(-1, 2, 2), chosen=chosen,
                   min_spacing=min_spacing, skipped=skipped)
