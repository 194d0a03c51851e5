"""The results of the sweeps and their storage: :class:`Sweep` (bifurcation diagrams and
hysteresis branches) and :class:`Map2D` (two-parameter maps), with their summaries, ``save`` /
``load`` (.npz + .json + .csv, :mod:`gearsym.numeric.sweeps.storage`) and pandas export, and the
naming of a run's arrays (status and motion classes from the engine's codes and element-branch
bits, the state's component names).  Running the sweeps is :mod:`gearsym.numeric.sweeps.sweep`;
this module runs nothing.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ...errors import InputError
from ...model.convert import as_model
from ...model.spec import Model
from ...params import GearParams
from ...status import status_label
from ..engine.flow import motion_of, state_names
from .storage import load_result, save_result


def _str_array(items: Sequence[str]) -> np.ndarray:
    return np.array(list(items), dtype=f"<U{max([1] + [len(s) for s in items])}")


def _meta_json(meta: dict) -> str:
    """Metadata stored inside the .npz: everything but the timing, so equal runs give equal bytes.

    The timing is kept in the .json sidecar (the only part of a run's output that may differ).
    """
    return json.dumps({k: v for k, v in meta.items() if k != "timing"}, sort_keys=True,
                      allow_nan=False, default=str)


# The dataclass fields of Sweep and Map2D are the one list of what a saved result holds: every
# field is an .npz member of its name (a ``str`` field as a 0-d array, ``meta`` as
# ``meta_json``), a field that may be None is left out when it is None, and load reads them back
# by the same names; a field that may not be None is required in the file.


def _stored_arrays(result) -> dict[str, np.ndarray]:
    """The .npz members of a Sweep or Map2D: one per field (module note above)."""
    out = {}
    for f in fields(result):
        v = getattr(result, f.name)
        if f.name == "meta":
            out["meta_json"] = np.array(_meta_json(v))
        elif v is not None:
            out[f.name] = np.array(v) if isinstance(v, str) else v
    return out


def _required(cls) -> tuple[str, ...]:
    """The members a saved ``cls`` must have: its fields that may not be None, but ``meta``."""
    return tuple(f.name for f in fields(cls) if f.name != "meta" and "None" not in str(f.type))


def _from_stored(cls, data: dict[str, np.ndarray], meta: dict):
    """A ``cls`` from the members :func:`_stored_arrays` wrote (checked by :func:`load_result`)."""
    return cls(**{f.name: meta if f.name == "meta" else
                  str(data[f.name]) if f.type == "str" else data.get(f.name)
                  for f in fields(cls)})


def _table(columns: list[tuple[str, Any]]) -> tuple[list[str], list]:
    """The .csv of a result from its (header, column) pairs, as :func:`save_result` takes it."""
    return [h for h, _ in columns], [c for _, c in columns]


@dataclass(frozen=True, eq=False)
class Sweep:
    """Result of :func:`bifurcation_sweep` (one row per computed parameter value).

    Attributes
    ----------
    param : name of the swept parameter (a GearParams field).
    values : (N,) parameter value of each row (for ``sweep="both"``: the up branch, increasing,
        then the down branch, decreasing, so N is twice the number of values).
    points : (N, record, d) stroboscopic points after the transient (NaN after a failure): full
        states (q_1 .. q_n, q_1' .. q_n'), d = 2n; (u, u') for the paper's model.
    lyapunov : (N, d) Lyapunov exponents per unit time, decreasing, or None.
    direction : (N,) "independent", "up" or "down".
    status : (N,) "ok", "diverged" or "chattering".
    period : (N,) detected period of the recorded points (:func:`detect_period`; 0 = none).
    motion : (N,) motion class (:func:`gearsym.numeric.engine.flow.motion_of`); for n > 1 the
        combined class of the clearance elements, "mesh single-sided, bearing_p no-contact, ...".
    meta : parameters, mode, sizes, gearsym version, timing, command; for n > 1 also ``state``
        (the component names) and ``elements``.
    element_motion : (N, E) motion class of every clearance element (n > 1; None for n = 1).
    elements : (E,) the elements' names (n > 1; None for n = 1).

    Example
    -------
    >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep
    >>> s = bifurcation_sweep(GearParams(), "f_av", [0.09, 0.2], transient=300, record=8)
    >>> s.points.shape, s.period.tolist()
    ((2, 8, 2), [1, 1])
    """

    param: str
    values: np.ndarray
    points: np.ndarray
    lyapunov: np.ndarray | None
    direction: np.ndarray
    status: np.ndarray
    period: np.ndarray
    motion: np.ndarray
    meta: dict = field(default_factory=dict)
    element_motion: np.ndarray | None = None
    elements: np.ndarray | None = None

    @property
    def state(self) -> list[str]:
        """Names of the state components, in the order of ``points[..., i]``.

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=2).state
        ['u', "u'"]
        """
        return list(self.meta.get("state") or ["u", "u'"])

    def component(self, name: str | None = None) -> np.ndarray:
        """(N, record) Poincaré values of one state component (default the first, q_1).

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=2).component("u'").shape
        (1, 2)
        """
        return self.points[:, :, 0 if name is None else state_index(self.meta, name)]

    def branch(self, direction: str) -> "Sweep":
        """The rows of one direction ("up", "down" or "independent") as a Sweep.

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.1, 0.2], transient=5, record=2,
        ...                       sweep="both")
        >>> s.branch("down").values.tolist()
        [0.2, 0.1]
        """
        sel = self.direction == direction
        if not np.any(sel):
            raise InputError(f"this sweep has no {direction!r} branch; it has "
                             f"{sorted(set(self.direction.tolist()))}")
        # every array field has a row per value, but the element names
        rows = {f.name: getattr(self, f.name)[sel] for f in fields(self)
                if f.name != "elements" and isinstance(getattr(self, f.name), np.ndarray)}
        return replace(self, **rows, meta=dict(self.meta))

    def summary(self) -> dict:
        """A JSON-ready summary (no point cloud): counts of periods, motions and statuses.

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4).summary()["values"]
        1
        """
        def counts(a):
            u, c = np.unique(a, return_counts=True)
            return {str(k): int(n) for k, n in zip(u.tolist(), c.tolist())}

        out = {
            "param": self.param,
            "values": int(self.values.size),
            "range": [float(self.values.min()), float(self.values.max())],
            "record": int(self.points.shape[1]),
            "directions": counts(self.direction),
            "periods_detected": counts(self.period),
            "motions": counts(self.motion),
            "status": counts(self.status),
        }
        if self.element_motion is not None:
            out["element_motions"] = {str(e): counts(self.element_motion[:, k])
                                      for k, e in enumerate(self.elements)}
        if self.lyapunov is not None:
            fin = np.isfinite(self.lyapunov[:, 0])
            out["largest_lyapunov_max"] = float(self.lyapunov[fin, 0].max()) if fin.any() else None
            out["chaotic_values"] = int(np.sum(self.lyapunov[fin, 0] > 0))
        return out

    def save(self, path: str | os.PathLike[str], force: bool = False) -> tuple[Path, Path]:
        """Write ``path.npz`` (arrays, no object arrays), ``path.json`` (meta) and ``path.csv``
        (one row per value: status, period, motion, last point, exponents), atomically.

        ``path`` may end in ``.npz`` or have no suffix.  The .npz carries a sha256 checksum of
        its arrays (checked by :meth:`load`).  An existing file that is not a gearsym sweep (or,
        for the .csv, not the one this sweep's earlier save wrote) is never replaced: InputError
        unless ``force`` (:func:`gearsym.numeric.sweeps.storage.guard_result`).  Returns the .npz and
        .json paths.

        >>> import tempfile, os
        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4)
        >>> d = tempfile.mkdtemp(); npz, js = s.save(os.path.join(d, "s.npz"))
        >>> Sweep.load(npz).points.shape
        (1, 4, 2)
        """
        columns = [(self.param, self.values), ("direction", self.direction),
                   ("status", self.status), ("period", self.period), ("motion", self.motion)]
        if self.element_motion is None:
            columns += [("u_last", self.points[:, -1, 0]), ("du_last", self.points[:, -1, 1])]
        else:
            columns += [(f"motion_{e}", self.element_motion[:, k]) for k, e in enumerate(self.elements)]
            columns += [(f"{c}_last", self.points[:, -1, i]) for i, c in enumerate(self.state)]
        if self.lyapunov is not None:
            columns += [(f"lambda{i + 1}", self.lyapunov[:, i]) for i in range(self.lyapunov.shape[1])]
        side = {"param": self.param, "summary": self.summary(), "meta": self.meta}
        return save_result(path, "sweep", _stored_arrays(self), side, _table(columns), force)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Sweep":
        """Read a sweep written by :meth:`save` (``allow_pickle=False``); InputError if unusable.

        A file whose arrays fail their checksum (bit flip, truncation) is an InputError naming it.

        >>> Sweep.load("/nonexistent.npz")
        Traceback (most recent call last):
        ...
        gearsym.errors.InputError: sweep file '/nonexistent.npz' does not exist
        """
        data, meta = load_result(path, "sweep", _required(cls), "sweep file", "a gearsym sweep")
        n = data["values"].shape[0]
        if data["points"].ndim != 3 or data["points"].shape[0] != n:
            raise InputError(f"sweep file {str(path)!r} is inconsistent (points vs values)")
        return _from_stored(cls, data, meta)

    def to_dataframe(self):
        """A long pandas DataFrame: one row per Poincaré point (needs pandas).

        Columns: the parameter name, direction, index (row of the sweep), k (point number), u,
        du, period, motion, status, and lambda1, lambda2 when computed.

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4)
        >>> s.to_dataframe().shape  # doctest: +SKIP
        (4, 9)
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("Sweep.to_dataframe needs pandas; pip install 'gearsym[pandas]'") from None
        N, R, _ = self.points.shape
        rep = lambda a: np.repeat(np.asarray(a), R)  # noqa: E731
        comps = (["u", "du"] if self.element_motion is None else self.state)
        cols = {
            self.param: rep(self.values),
            "direction": rep(self.direction),
            "index": rep(np.arange(N)),
            "k": np.tile(np.arange(1, R + 1), N),
            **{c: self.points[:, :, i].ravel() for i, c in enumerate(comps)},
            "period": rep(self.period),
            "motion": rep(self.motion),
            "status": rep(self.status),
        }
        if self.element_motion is not None:
            cols.update({f"motion_{e}": rep(self.element_motion[:, k])
                         for k, e in enumerate(self.elements)})
        if self.lyapunov is not None:
            cols.update({f"lambda{i + 1}": rep(self.lyapunov[:, i])
                         for i in range(self.lyapunov.shape[1])})
        return pd.DataFrame(cols)


@dataclass(frozen=True, eq=False)
class Map2D:
    """Result of :func:`map2d`: Lyapunov exponents and period on a (param, param2) grid.

    Attributes
    ----------
    param, values : first parameter and its (N1,) values (rows).
    param2, values2 : second parameter and its (N2,) values (columns).
    lyapunov : (N1, N2, d) exponents per unit time (decreasing; NaN where failed), d = 2n.
    period : (N1, N2) detected period (0 = not periodic with p <= 32).
    status, motion : (N1, N2) strings as in :class:`Sweep` (for n > 1 ``motion`` combines the
        classes of all clearance elements: one category per combination).
    meta : parameters, sizes, version, timing.
    element_motion : (N1, N2, E) class of every element (n > 1; None for n = 1).
    elements : (E,) the elements' names (n > 1; None for n = 1).

    Example
    -------
    >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
    >>> m = map2d(GearParams(), "f_av", [0.1, 0.2], "omega", [0.6], periods=20, transient=20)
    >>> m.lyapunov.shape, m.period.shape
    ((2, 1, 2), (2, 1))
    """

    param: str
    values: np.ndarray
    param2: str
    values2: np.ndarray
    lyapunov: np.ndarray
    period: np.ndarray
    status: np.ndarray
    motion: np.ndarray
    meta: dict = field(default_factory=dict)
    element_motion: np.ndarray | None = None
    elements: np.ndarray | None = None

    @property
    def largest(self) -> np.ndarray:
        """(N1, N2) largest Lyapunov exponent."""
        return self.lyapunov[..., 0]

    def summary(self) -> dict:
        """A JSON-ready summary of the map (grid, period counts, chaotic cells).

        >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
        >>> map2d(GearParams(), "f_av", [0.2], "omega", [0.6], periods=10, transient=10).summary()["cells"]
        1
        """
        u, c = np.unique(self.period, return_counts=True)
        fin = np.isfinite(self.largest)
        return {
            "param": self.param, "param2": self.param2,
            "grid": [int(self.values.size), int(self.values2.size)],
            "cells": int(self.period.size),
            "periods_detected": {str(int(k)): int(n) for k, n in zip(u, c)},
            "chaotic_cells": int(np.sum(self.largest[fin] > 0)),
            "largest_lyapunov_range": ([float(self.largest[fin].min()), float(self.largest[fin].max())]
                                       if fin.any() else None),
            **({} if self.element_motion is None else {"motions": {
                str(k): int(n) for k, n in zip(*np.unique(self.motion, return_counts=True))}}),
        }

    def save(self, path: str | os.PathLike[str], force: bool = False) -> tuple[Path, Path]:
        """Write ``path.npz``, ``path.json`` and ``path.csv`` atomically (as :meth:`Sweep.save`)."""
        I, J = np.meshgrid(np.arange(self.values.size), np.arange(self.values2.size), indexing="ij")
        columns = [(self.param, self.values[I.ravel()]), (self.param2, self.values2[J.ravel()]),
                   ("lambda1", self.lyapunov[..., 0].ravel()), ("period", self.period.ravel()),
                   ("status", self.status.ravel()), ("motion", self.motion.ravel())]
        if self.element_motion is not None:
            columns += [(f"motion_{e}", self.element_motion[..., k].ravel())
                        for k, e in enumerate(self.elements)]
        return save_result(path, "map2d", _stored_arrays(self),
                           {"summary": self.summary(), "meta": self.meta}, _table(columns), force)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Map2D":
        """Read a map written by :meth:`save` (``allow_pickle=False``); InputError if unusable."""
        data, meta = load_result(path, "map2d", _required(cls), "map file", "a gearsym 2-D map")
        return _from_stored(cls, data, meta)


def _status_names(codes: np.ndarray) -> np.ndarray:
    return _str_array([status_label(c) for c in np.ravel(codes)]).reshape(np.shape(codes))


def _motion_names(base, bits: np.ndarray) -> np.ndarray:
    flat = np.ravel(np.asarray(bits, dtype=np.int64))
    kinds, inv = np.unique(flat, return_inverse=True)  # a map has few distinct bit sets
    names = [motion_of(base, int(b))[0] for b in kinds]
    return _str_array([names[i] for i in inv]).reshape(np.shape(bits))


def _motions(base: GearParams | Model, bits: np.ndarray):
    """(motion, element_motion, elements) of the element-branch bits of a sweep or map
    (``BatchResult.branches``).

    For the paper's form (one coordinate, one element): the paper's motion class, no
    per-element arrays.  Otherwise (:func:`gearsym.numeric.engine.flow.element_motions`): ``motion`` the
    combined class "mesh single-sided, bearing_p no-contact, ..." (one category per combination
    of the elements' classes), ``element_motion`` (..., E) the class of every element.
    """
    s = as_model(base).structure
    if s.n == 1 and len(s.elements) == 1:
        return _motion_names(base, bits), None, None
    names = [e.name for e in s.elements]
    flat = np.ravel(bits)
    kinds, inv = np.unique(flat.astype(np.int64), return_inverse=True)
    seen = [motion_of(base, int(b))[1] for b in kinds]
    per = [seen[i] for i in inv]
    elem = _str_array([c for m in per for c in m.values()]).reshape(np.shape(bits) + (len(names),))
    combined = _str_array([", ".join(f"{k} {v}" for k, v in m.items()) for m in per])
    return combined.reshape(np.shape(bits)), elem, _str_array(names)


def _state_meta(base: GearParams | Model) -> dict:
    """The state's component names and the clearance elements, for the result's metadata."""
    s = as_model(base).structure
    if s.n == 1:
        return {}
    return {"state": state_names(s.coordinates)[1:-1].split(", "),
            "elements": [e.name for e in s.elements]}


def state_index(meta_or_base: Any, name: str) -> int:
    """Index of the state component ``name`` (a coordinate ``q`` or its velocity ``q'``).

    ``meta_or_base``: a model / GearParams, or a result's ``meta`` (its ``"state"`` list; a
    one-coordinate result has ``(u, u')``).  InputError naming the allowed names otherwise.

    >>> state_index(GearParams(), "u'")
    1
    """
    if isinstance(meta_or_base, dict):
        names = list(meta_or_base.get("state") or ["u", "u'"])
    else:
        names = state_names(as_model(meta_or_base).structure.coordinates)[1:-1].split(", ")
    if name not in names:
        raise InputError(f"state component {name!r} is not one of this model's: {', '.join(names)}")
    return names.index(name)
