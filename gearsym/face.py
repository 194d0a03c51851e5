"""The public face: ``import gearsym as gs``; every analysis takes a model and returns a result.

A model is a :class:`~gearsym.model.spec.Model` (structure + values; ``m.with_(f_av=0.1)`` a copy
with values changed): :func:`load_model` reads one from a model file or a ``[model]`` table,
:func:`paper_model` and :func:`gear_model` build one.  Wherever a model is asked for, a model
file's path, a ``[model]`` table (dict) or a :class:`~gearsym.params.GearParams` is taken too
(:func:`load_model` turns them into the Model).  A model file or table is read through the
store of compiled models (:mod:`gearsym.store`), as the commands read it: a model read before,
in any process, needs no SymPy.

The analyses wrap the engine and its maps without computing anything of their own:
:func:`simulate`, :func:`periodic_orbit`, :func:`continue_orbit`, :func:`continue_curve`,
:func:`resonant_grazing_point`, :func:`lyapunov_spectrum`,
:func:`bifurcation_sweep`, :func:`map2d`, :func:`frequency_response`, :func:`find_attractors`; the
symbolic side: :func:`derive`, :func:`reduction`, :func:`saltation_matrices`, :func:`verify`.
Their results are the engine's result objects with two methods added: ``to_dict()``, the dict the
command's ``--json`` prints (without its ``"files"`` record of written files), and
``plot(path=None, ...)``, the command's ``--plot`` figure (the only place the face reaches the
plotting layer, imported inside the method).  The default arguments are the commands' defaults
(:mod:`gearsym.defaults`), so ``gs.periodic_orbit(m)`` is ``gearsym orbit`` of the same model.

>>> import gearsym as gs
>>> m = gs.paper_model(f_av=0.25)
>>> o = gs.periodic_orbit(m, guess=(1.3, 0.0))
>>> o.motion, o.converged, bool(all(o.moduli < 1))
('no-impact', True, True)
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from . import defaults as D
from . import store as _store  # noqa: F401 - registers the store: load_model reads through it
from .errors import InputError, NumericalFault
from .physical.files import EXAMPLES, load_model
from .model.gear import gear_model, paper_model
from .model.spec import Model
from .numeric.maps.attractors import AttractorSet
from .numeric.maps.attractors import find_attractors as _find_attractors
from .numeric.maps.continuation import ContinuationResult
from .numeric.maps.continuation import continue_orbit as _continue_orbit
from .numeric.maps.curves import CurveResult
from .numeric.maps.curves import continue_curve as _continue_curve
from .numeric.maps.curves_resonant import ResonantGrazing, resonant_dict
from .numeric.maps.curves_resonant import resonant_grazing_point as _resonant_grazing_point
from .numeric.maps.lyapunov import LyapunovResult
from .numeric.maps.lyapunov import lyapunov_spectrum as _lyapunov_spectrum
from .numeric.maps.orbits import PeriodicOrbit, find_periodic_orbit
from .numeric.sweeps.response import ResponseResult
from .numeric.sweeps.response import frequency_response as _frequency_response
from .numeric.sweeps.sweep import Map2D, Sweep
from .numeric.sweeps.sweep import bifurcation_sweep as _bifurcation_sweep
from .numeric.sweeps.sweep import map2d as _map2d
from .numeric.engine.flow import Trajectory
from .numeric.engine.flow import simulate as _simulate

__all__ = [
    "EXAMPLES", "Model", "load_model", "paper_model", "gear_model",
    "simulate", "periodic_orbit", "continue_orbit", "continue_curve", "resonant_grazing_point",
    "lyapunov_spectrum", "bifurcation_sweep", "map2d", "frequency_response", "find_attractors",
    "verify", "derive", "reduction", "saltation_matrices",
    "Simulation", "Orbit", "Continuation", "Curve", "ResonantPoint", "Lyapunov", "Bifurcation", "Map",
    "Response", "Attractors", "Verification",
]


def _model(model: Any) -> Model:
    """The Model of any model argument (see the module docstring)."""
    return load_model(model)


def _rest(model: Model, x0) -> tuple[float, ...]:
    """The initial state: ``x0`` as given, or rest (2n zeros) as the commands start."""
    return (0.0,) * (2 * model.structure.n) if x0 is None else x0


def _path(path, kind: str) -> Path:
    """The figure's file: ``path``, or ``<kind>.png`` in a new temporary folder (never an
    existing file of the user's)."""
    if path is None:
        return Path(tempfile.mkdtemp(prefix="gearsym-")) / f"{kind}.png"
    return Path(path)


def _face(cls, result, **context):
    """``result`` as an instance of its face subclass ``cls`` (same attributes, no copy of the
    arrays), with the run's ``context`` (the options a figure or a dict needs) attached."""
    out = object.__new__(cls)
    out.__dict__.update(result.__dict__)
    object.__setattr__(out, "_context", context)
    return out


def _run_model(result):
    """The model a sweep result was computed with (its boundaries and symbols go on the figure),
    or None for a result read back from a file (the plotting default: the paper's model when the
    file's parameters are the paper's)."""
    return getattr(result, "_context", {}).get("model")


# ------------------------------------------------------------------------------------ results


class Simulation(Trajectory):
    """A trajectory (:class:`~gearsym.numeric.engine.flow.Trajectory`) from :func:`simulate`."""

    def to_dict(self, max_points: int = 1000) -> dict:
        """The ``gearsym simulate --json`` dict: the trajectory and its impacts period by period
        (:func:`gearsym.numeric.impacts.trajectory_impacts`)."""
        from .numeric.impacts import trajectory_impacts

        return {**super().to_dict(max_points), "impacts": trajectory_impacts(self, self._context["transient"])}

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The phase diagram with the Poincaré points (``gearsym simulate --plot``); returns the file."""
        import dataclasses

        from .numeric.engine.flow import trajectory_samples
        from .plotting.analysis_basic import plot_trajectory

        tr = dataclasses.replace(self, samples=trajectory_samples(self, self._context["x0"],
                                                                  transient=self._context["transient"]))
        return plot_trajectory(tr, _path(path, "trajectory"), pdf=pdf)[0]


class Orbit(PeriodicOrbit):
    """A periodic orbit (:class:`~gearsym.numeric.maps.orbits.PeriodicOrbit`) from
    :func:`periodic_orbit`: ``fixed_point``, ``multipliers``, ``moduli``, ``stable``, ..."""

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The orbit's phase portrait and time history (``gearsym orbit --plot``; for n > 1 every
        element's deflection); returns the file."""
        from .plotting.analysis_basic import plot_orbit, plot_orbit_elements

        if not self.converged:
            raise NumericalFault(f"the orbit did not converge ({self.status}); nothing to draw")
        tr = _simulate(self.params, self.fixed_point, transient=0, periods=self.period,
                       theta=self._context["theta"], samples_per_period=400)
        draw = plot_orbit if self.params.structure.n == 1 else plot_orbit_elements
        return draw(self, tr.samples, _path(path, "orbit"), pdf=pdf)[0]

    def mapping_chain(self):
        """The orbit's chain of Poincaré-map pieces DP_i of eq. (42)
        (:func:`gearsym.numeric.maps.orbits.mapping_chain`)."""
        from .numeric.maps.orbits import mapping_chain

        return mapping_chain(self)


class Lyapunov(LyapunovResult):
    """A Lyapunov spectrum (:class:`~gearsym.numeric.maps.lyapunov.LyapunovResult`)."""

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The convergence of the exponents (``gearsym lyapunov --plot``); returns the file."""
        from .plotting.analysis_basic import plot_lyapunov

        return plot_lyapunov(self, _path(path, "lyapunov"), pdf=pdf)[0]


class Continuation(ContinuationResult):
    """A continued branch (:class:`~gearsym.numeric.maps.continuation.ContinuationResult`)."""

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The branch with the multipliers' moduli beneath (``gearsym continue --plot``)."""
        from .plotting.analysis import plot_continuation

        return plot_continuation(self, _path(path, "continuation"), pdf=pdf)[0]


class Curve(CurveResult):
    """A two-parameter curve (:class:`~gearsym.numeric.maps.curves.CurveResult`)."""

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The curve in the (P, Q) plane (``gearsym curve --plot``); returns the file."""
        from .plotting.curves import plot_curve

        return plot_curve(self, _path(path, "curve"), pdf=pdf)[0]


class ResonantPoint(ResonantGrazing):
    """:class:`~gearsym.numeric.maps.curves_resonant.ResonantGrazing` with the command's dict (no
    figure: the touching is seen on the fold curve at the parameter it prints)."""

    def to_dict(self) -> dict:
        """The ``gearsym curve --touch --json`` dict (without its ``"files"`` record)."""
        c = self._context
        return resonant_dict(self, c["param"], c["param2"], c["param3"], c["period"])


class Bifurcation(Sweep):
    """A bifurcation sweep (:class:`~gearsym.numeric.sweeps.results.Sweep`; ``save``/``load`` as
    there)."""

    def to_dict(self, coordinate: str | None = None) -> dict:
        """The ``gearsym bifurcation --json`` dict (:func:`gearsym.numeric.sweeps.tables.sweep_result`)."""
        from .numeric.sweeps.tables import sweep_result

        return sweep_result(self, coordinate)

    def plot(self, path=None, *, pdf: bool = False, coordinate: str | None = None) -> Path:
        """The bifurcation diagram (``gearsym bifurcation --plot``); returns the file."""
        from .plotting.sweep import plot_bifurcation

        return plot_bifurcation(self, _path(path, "bifurcation"), pdf=pdf, coordinate=coordinate,
                                model=_run_model(self))[0]


class Map(Map2D):
    """A two-parameter map (:class:`~gearsym.numeric.sweeps.results.Map2D`)."""

    def to_dict(self) -> dict:
        """The ``gearsym map2d --json`` dict (:func:`gearsym.numeric.sweeps.tables.map_result`)."""
        from .numeric.sweeps.tables import map_result

        return map_result(self)

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The heat maps of period and largest exponent (``gearsym map2d --plot``)."""
        from .plotting.sweep import plot_map2d

        return plot_map2d(self, _path(path, "map2d"), pdf=pdf, model=_run_model(self))[0]


class Response(ResponseResult):
    """A frequency response (:class:`~gearsym.numeric.sweeps.response.ResponseResult`)."""

    def to_dict(self) -> dict:
        """The ``gearsym response --json`` dict; for a model with physical scaling (a ``[gear]``
        table) with its ``"physical"`` block (:func:`gearsym.physical.scaling.response_block`)."""
        from .physical.scaling import Scaling, response_block

        out = super().to_dict()
        if self.base.physical is not None:
            out["physical"] = response_block(Scaling.of(self.base.physical), self, self.base)
        return out

    def plot(self, path=None, *, measures=("u_p2p",), units: str = "dimensionless",
             pdf: bool = False) -> Path:
        """The response curves, one panel per name in ``measures`` (``gearsym response --plot``
        with ``--measure``); ``units="physical"`` draws pinion rpm, DTE in micrometre and force in
        newton (a model with a ``[gear]`` table, as ``--units physical``); returns the file."""
        from .plotting.response import plot_response

        kw = {}
        if units == "physical":
            from .physical.scaling import Scaling, response_plot_options

            if self.base.physical is None:
                raise InputError("units='physical' needs a model with physical scaling (a model file "
                                 "with a [gear] table)")
            kw = response_plot_options(Scaling.of(self.base.physical), self.param)
        elif units != "dimensionless":
            raise InputError(f"units={units!r}; allowed: 'dimensionless', 'physical'")
        measures = [measures] if isinstance(measures, str) else list(dict.fromkeys(measures))
        return plot_response(self, _path(path, "response"), measures=measures, pdf=pdf, **kw)[0]


class Attractors(AttractorSet):
    """The coexisting attractors and their basins (:class:`~gearsym.numeric.maps.attractors.AttractorSet`)."""

    def plot(self, path=None, *, pdf: bool = False) -> Path:
        """The basins of attraction (``gearsym attractors --plot``); returns the file."""
        from .plotting.analysis import plot_basins

        return plot_basins(self, _path(path, "basins"), pdf=pdf)[0]


class Verification(list):
    """The outcomes of :func:`verify`: a list of :class:`~gearsym.verification.CheckResult`."""

    @property
    def passed(self) -> bool:
        """Every check that ran passed (and one did)."""
        return self.to_dict()["passed"]

    def to_dict(self) -> dict:
        """The ``gearsym verify --json`` dict (:func:`gearsym.verification.verification_dict`)."""
        from .verification import verification_dict

        return verification_dict(list(self))


# ------------------------------------------------------------------------------------ analyses


def simulate(model, x0=None, *, transient: int = D.SIMULATE_TRANSIENT,
             periods: int = D.SIMULATE_PERIODS, theta: float = 0.0,
             samples_per_period: int = 0) -> Simulation:
    """One trajectory from ``x0`` (default rest), exact switching: ``gearsym simulate``.

    Wraps :func:`gearsym.numeric.engine.flow.simulate`.

    >>> import gearsym as gs
    >>> tr = gs.simulate(gs.paper_model(f_av=0.25), (1.5, 0.0), transient=20, periods=4)
    >>> tr.motion, tr.status, tr.to_dict()["impacts"]["no_impact_periods"]
    ('no-impact', 'ok', 4)
    """
    m = _model(model)
    x0 = _rest(m, x0)
    tr = _simulate(m, x0, transient=transient, periods=periods, theta=theta,
                   samples_per_period=samples_per_period)
    return _face(Simulation, tr, x0=x0, transient=transient)


def periodic_orbit(model, period: int = D.ORBIT_PERIOD, guess=None, *, theta: float = 0.0,
                   tol: float = D.ORBIT_TOL) -> Orbit:
    """A period-``period`` orbit by shooting, with its Floquet multipliers: ``gearsym orbit``.

    Without ``guess`` the start is the attractor reached from rest.  Wraps
    :func:`gearsym.numeric.maps.orbits.find_periodic_orbit`.

    >>> import gearsym as gs
    >>> o = gs.periodic_orbit(gs.paper_model(f_av=0.08))
    >>> o.mapping, [round(float(r), 6) for r in o.moduli]
    ('P5·P1', [0.812308, 0.750857])
    """
    orb = find_periodic_orbit(_model(model), period, guess, theta=theta, tol=tol)
    return _face(Orbit, orb, theta=theta)


def continue_orbit(model, param: str = "f_av", start: float | None = None, stop: float | None = None,
                   *, period: int = D.CONTINUE_PERIOD, guess=None, step: float = D.CONTINUE_STEP,
                   cascade: int = D.CONTINUE_CASCADE) -> Continuation:
    """Pseudo-arclength continuation of a period-n orbit in ``param`` from ``start`` to ``stop``,
    locating period doublings, folds, Neimark-Sacker points and grazings: ``gearsym continue``.

    Wraps :func:`gearsym.numeric.maps.continuation.continue_orbit`.

    >>> import gearsym as gs
    >>> r = gs.continue_orbit(gs.paper_model(), "f_av", 0.25, 0.24, guess=(1.3, 0.0))
    >>> r.status, [e.type for e in r.events]
    ('ok', [])
    """
    m = _model(model)
    if start is not None:  # the branch starts from the model at start, as the command's does
        m = m.with_(**{param: start})
    res = _continue_orbit(m, param, start, stop, period=period, guess=guess, step=step,
                          cascade=cascade)
    return _face(Continuation, res)


def continue_curve(model, kind: str = "pd", param: str = "omega", start: float | None = None,
                   stop: float | None = None, param2: str = "f_av", search=None, *,
                   period: int = D.CURVE_PERIOD, element: str | None = None, side: str | None = None,
                   step: float = D.CURVE_STEP, max_points: int = D.CURVE_MAX_POINTS, guess=None,
                   event=None) -> Curve:
    """A curve of period-doubling, fold or grazing points in (``param``, ``param2``) from
    ``param = start`` to ``stop``, started at the first such event on the branch at ``start``
    continued in ``param2`` over ``search = (Q0, Q1)`` (or from ``event``, a one-parameter event:
    :func:`gearsym.numeric.maps.curves.start_event` reads one from ``continue --json``): ``gearsym curve``.

    Wraps :func:`gearsym.numeric.maps.curves.continue_curve`.

    >>> import gearsym as gs
    >>> r = gs.continue_curve(gs.paper_model(), "pd", "omega", 0.61, 0.612, "f_av", (0.1, 0.07))
    >>> r.status, r.points[-1].params["omega"], round(r.points[0].params["f_av"], 8)
    ('ok', 0.612, 0.07843151)
    """
    res = _continue_curve(_model(model), kind, param, start, stop, param2, search, period=period,
                          element=element, side=side, step=step, max_points=max_points, guess=guess,
                          event=event)
    return _face(Curve, res)


def resonant_grazing_point(model, which: str, param: str, start: float, stop: float, param2: str,
                           search, param3: str, bracket, *, period: int = D.CURVE_PERIOD,
                           step: float = D.CURVE_STEP, max_points: int = D.CURVE_MAX_POINTS,
                           guess=None) -> ResonantPoint:
    """The resonant-grazing point of the period-``period`` fold curve in (``param``, ``param2``)
    (followed from ``param = start`` to ``stop``, started from ``search = (Q0, Q1)``) with the
    boundary ``which`` (``"element:side"``), solved in a third parameter ``param3`` within
    ``bracket = (R0, R1)``: ``gearsym curve --kind fold --element E --side S --touch R R0 R1``.

    Wraps :func:`gearsym.numeric.maps.curves_resonant.resonant_grazing_point`; the status is
    ``ok`` only where the margin's extremum on the curve was solved onto the boundary.
    """
    res = _resonant_grazing_point(_model(model), which, param, start, stop, param2, search, param3,
                                  bracket, period=period, step=step, max_points=max_points, guess=guess)
    return _face(ResonantPoint, res, param=param, param2=param2, param3=param3, period=period)


def lyapunov_spectrum(model, x0=None, *, transient: int = D.LYAPUNOV_TRANSIENT,
                      periods: int = D.LYAPUNOV_PERIODS) -> Lyapunov:
    """All 2n Lyapunov exponents (per unit time) with saltation: ``gearsym lyapunov``.

    Wraps :func:`gearsym.numeric.maps.lyapunov.lyapunov_spectrum`.

    >>> import gearsym as gs
    >>> ly = gs.lyapunov_spectrum(gs.paper_model(f_av=0.25), (1.5, 0.0), transient=20, periods=50)
    >>> round(ly.sum, 6)    # -2 xi: the Liouville invariant of the paper's model
    -0.048
    """
    m = _model(model)
    r = _lyapunov_spectrum(m, _rest(m, x0), transient=transient, periods=periods)
    return _face(Lyapunov, r)


def bifurcation_sweep(model, param: str, values, *, transient: int = D.SWEEP_TRANSIENT,
                      record: int = D.SWEEP_RECORD, lyapunov: bool = False, x0=None,
                      sweep: str = "independent", **options) -> Bifurcation:
    """Poincaré points over a range of ``param`` (independent, up, down or both ways):
    ``gearsym bifurcation``.  ``options`` (``executor``, ``chunk_size``, ``checkpoint_dir``,
    ``resume``, ``progress``) go to :func:`gearsym.numeric.sweeps.sweep.bifurcation_sweep`.

    >>> import gearsym as gs
    >>> s = gs.bifurcation_sweep(gs.paper_model(), "f_av", [0.2, 0.25], transient=20, record=4)
    >>> s.points.shape, s.to_dict()["table"]["value"]
    ((2, 4, 2), [0.2, 0.25])
    """
    m = _model(model)
    s = _bifurcation_sweep(m, param, values, transient=transient, record=record, lyapunov=lyapunov,
                           x0=_rest(m, x0), sweep=sweep, **options)
    return _face(Bifurcation, s, model=m)


def map2d(model, param: str, values, param2: str, values2, *, periods: int = D.MAP2D_PERIODS,
          transient: int = D.MAP2D_TRANSIENT, x0=None, **options) -> Map:
    """Period and largest Lyapunov exponent over a grid of two parameters: ``gearsym map2d``.
    ``options`` go to :func:`gearsym.numeric.sweeps.sweep.map2d`.

    >>> import gearsym as gs
    >>> mp = gs.map2d(gs.paper_model(), "f_av", [0.2], "omega", [0.6, 0.62], periods=10, transient=10)
    >>> mp.to_dict()["cells"]
    2
    """
    m = _model(model)
    r = _map2d(m, param, values, param2, values2, periods=periods, transient=transient,
               x0=_rest(m, x0), **options)
    return _face(Map, r, model=m)


def frequency_response(model, param: str, values, *, sweep: str = "both", continued: bool = False,
                       transient: int = D.RESPONSE_TRANSIENT, record: int = D.RESPONSE_RECORD,
                       step: float = D.RESPONSE_STEP, **options) -> Response:
    """Amplitude measures of the response along ``param`` (up/down sweeps, with ``continued``
    the continued period-1 branch): ``gearsym response``.  ``options`` go to
    :func:`gearsym.numeric.sweeps.response.frequency_response`.

    >>> import gearsym as gs
    >>> r = gs.frequency_response(gs.paper_model(f_e=0.05), "omega", [0.5, 0.6], sweep="up",
    ...                           transient=20, record=4)
    >>> [b.kind for b in r.branches]
    ['up']
    """
    r = _frequency_response(_model(model), param, values, sweep=sweep, continued=continued,
                            transient=transient, record=record, step=step, **options)
    return _face(Response, r)


def find_attractors(model, grid: int = D.ATTRACTORS_GRID, **options) -> Attractors:
    """The coexisting attractors from a grid of initial states, with their basins:
    ``gearsym attractors``.  ``options`` go to :func:`gearsym.numeric.maps.attractors.find_attractors`.

    >>> import gearsym as gs
    >>> a = gs.find_attractors(gs.paper_model(f_av=0.25), grid=3, transient=30, record=8)
    >>> sum(x.count for x in a.attractors)
    9
    """
    return _face(Attractors, _find_attractors(_model(model), grid, **options))


# ------------------------------------------------------------------------------------ symbolic


def verify(model=None, only=None) -> Verification:
    """Run the checks (all, or those named in ``only``) of the paper's model (``model`` None) or of
    ``model``: ``gearsym verify``.  Wraps :func:`gearsym.verification.run_checks`.

    >>> import gearsym as gs
    >>> v = gs.verify(only=["saltation_identity"])
    >>> v.passed, [c.name for c in v]
    (True, ['saltation_identity'])
    """
    from .verification import available_checks, run_checks

    m = None if model is None else _model(model)
    if only is not None:
        known = {n for n, _ in available_checks(m)}
        for name in only:
            if name not in known:
                raise InputError(f"unknown check {name!r}; known checks: {', '.join(sorted(known))}")
    return Verification(run_checks(list(only) if only is not None else None, m))


def derive(model=None):
    """The SymPy derivation of the paper's model (``model`` None) or of ``model``
    (:class:`gearsym.symbolic.derivation.Derivation`: its sections, ``checks()``, ``to_latex()``):
    what ``gearsym derive`` writes.  Wraps :func:`gearsym.symbolic.derivation.build_derivation`.

    >>> import gearsym as gs
    >>> d = gs.derive()
    >>> all(ok for _, ok, _ in d.checks()), d.to_latex().startswith("\\\\documentclass")
    (True, True)
    """
    from .symbolic.derivation import build_derivation

    return build_derivation(None if model is None else _model(model))


def reduction():
    """The reduction of the two torsional equations (3)-(4) to the relative coordinate (5), solved
    by SymPy (:func:`gearsym.symbolic.reduction.relative_reduction`); it is the physical gear
    pair's and the same for every one-mesh model, so it takes no model.

    >>> import gearsym as gs
    >>> gs.reduction().m_e
    I_g*I_p/(I_g*R_p**2 + I_p*R_g**2)
    """
    from .symbolic.reduction import relative_reduction

    return relative_reduction()


def saltation_matrices(model=None) -> dict:
    """The saltation matrix of every switching boundary of the paper's model (``model`` None) or
    of ``model``, on the boundary, simplified by SymPy
    (:func:`gearsym.symbolic.saltation.all_model_saltations`).

    >>> import gearsym as gs
    >>> gs.saltation_matrices()["S21"]     # S = I for the paper's model
    Matrix([
    [1, 0],
    [0, 1]])
    """
    from .symbolic.saltation import all_model_saltations

    return all_model_saltations(None if model is None else _model(model))
