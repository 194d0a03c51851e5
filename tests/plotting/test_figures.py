"""Every figure draws the model it was given (issue 23, items 3 and 8).

The model of most tests is gearsym/examples/gear_general.toml: its back-side gap is 0.6 times
the drive-side one, so its contact boundaries are u = -0.6 and u = 1 (read here from the file,
not from gearsym).  The figures are taken from ``Figure.savefig`` as it writes them (after the
layout), and checked through their artists: the positions of the drawn boundary lines, the
texts of labels and titles, and the title's window extent against the figure's.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import gearsym

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "numeric"))
from general_models import general_model, two_element_model  # noqa: E402

EXAMPLES = Path(gearsym.__file__).parent / "examples"


def _toml(name: str) -> dict:
    with (EXAMPLES / name).open("rb") as fh:
        return tomllib.load(fh)["model"]


BACK = _toml("gear_general.toml")["backlash_back"]  # 0.6


@pytest.fixture
def saved(monkeypatch):
    """The figures saved while the test runs (Figure.savefig still writes them)."""
    figs = []
    original = Figure.savefig

    def record(self, *a, **kw):
        out = original(self, *a, **kw)
        if self not in figs:
            figs.append(self)
        return out

    monkeypatch.setattr(Figure, "savefig", record)
    return figs


def _vertical(ax) -> list[float]:
    """x of the full-height vertical lines (axvline) of ``ax``."""
    return sorted(float(l.get_xdata()[0]) for l in ax.lines
                  if len(l.get_xdata()) == 2 and l.get_xdata()[0] == l.get_xdata()[1]
                  and list(l.get_ydata()) == [0, 1])


def _horizontal(ax) -> list[float]:
    """y of the full-width horizontal lines (axhline) of ``ax``."""
    return sorted(float(l.get_ydata()[0]) for l in ax.lines
                  if len(l.get_ydata()) == 2 and l.get_ydata()[0] == l.get_ydata()[1]
                  and list(l.get_xdata()) == [0, 1])


def _renderer(fig):
    """A renderer of the saved figure (pyplot closed it and took its Agg canvas away; the
    artists keep the positions of the saved layout)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return FigureCanvasAgg(fig).get_renderer()


def _titles_fit(fig) -> None:
    """Every title and the suptitle lie inside the figure (window extents, after the layout)."""
    r = _renderer(fig)
    box = fig.bbox
    texts = [a.title for a in fig.axes] + ([fig._suptitle] if fig._suptitle is not None else [])
    for t in texts:
        if not t.get_text():
            continue
        e = t.get_window_extent(r)
        assert e.x0 >= box.x0 - 0.5 and e.x1 <= box.x1 + 0.5, (t.get_text(), e, box)
        assert e.y1 <= box.y1 + 0.5, (t.get_text(), e, box)


def _all_text(fig) -> str:
    parts = [fig._suptitle.get_text() if fig._suptitle is not None else ""]
    for a in fig.axes:
        parts += [a.get_title(), a.get_xlabel(), a.get_ylabel()]
    return "\n".join(parts)


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixtures `general_orbit` and `general_response` are computed once, not once per worker
pytestmark = pytest.mark.xdist_group("plotting/test_figures")


# -- trajectories and orbits ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def general_orbit():
    from gearsym.numeric.engine.flow import simulate
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    p = general_model().with_(f_av=0.25)
    tr = simulate(p, (0.0, 0.0), transient=100, periods=10, samples_per_period=100)
    orb = find_periodic_orbit(p, 1, tr.final_state)
    one = simulate(p, orb.fixed_point, transient=0, periods=orb.period, samples_per_period=200)
    return tr, orb, one


def test_trajectory_boundaries_and_title(general_orbit, saved, tmp_path):
    from gearsym.plotting.analysis_basic import plot_trajectory

    tr, _, _ = general_orbit
    assert tr.u_min < -BACK  # the motion reaches the back side: the corner is at -0.6
    plot_trajectory(tr, tmp_path / "t.png")
    (fig,) = saved
    assert _vertical(fig.axes[0]) == pytest.approx([-BACK, 1.0])
    assert fig.axes[0].get_xlabel() == "$u$" and fig.axes[0].get_ylabel() == r"$\dot u$"
    _titles_fit(fig)


def test_orbit_boundaries(general_orbit, saved, tmp_path):
    from gearsym.plotting.analysis_basic import plot_orbit

    _, orb, one = general_orbit
    plot_orbit(orb, one.samples, tmp_path / "o.png")
    (fig,) = saved
    ax, bx = fig.axes
    assert _vertical(ax) == pytest.approx([-BACK, 1.0])
    assert _horizontal(bx) == pytest.approx([-BACK, 1.0])
    _titles_fit(fig)


def test_two_stops_boundaries_named(saved, tmp_path):
    """A reversed stop (direction -1, gap [-2, 1.5]) is in contact at u < -1.5 and u > 2; every
    line carries its element's name."""
    from gearsym.numeric.engine.flow import simulate
    from gearsym.plotting.analysis_basic import plot_trajectory

    m = two_element_model()
    tr = simulate(m, (0.0, 0.0), transient=50, periods=5, samples_per_period=200)
    plot_trajectory(tr, tmp_path / "t.png")
    (fig,) = saved
    ax = fig.axes[0]
    assert _vertical(ax) == pytest.approx([-1.5, -0.625, 1.0, 2.0])
    names = sorted(t.get_text().strip() for t in ax.texts)
    assert names == ["mesh", "mesh", "stop", "stop"]


def test_paper_boundaries_unchanged(saved, tmp_path):
    from gearsym import GearParams
    from gearsym.numeric.engine.flow import simulate
    from gearsym.plotting.analysis_basic import plot_trajectory

    tr = simulate(GearParams(), (0.0, 0.0), transient=10, periods=3, samples_per_period=50)
    plot_trajectory(tr, tmp_path / "t.png")
    (fig,) = saved
    assert _vertical(fig.axes[0]) == [-1.0, 1.0]
    assert not fig.axes[0].texts  # the paper's one element: no names on the lines


def test_grazing_and_basins_boundaries(general_orbit, saved, tmp_path):
    from gearsym.numeric.maps.attractors import find_attractors
    from gearsym.plotting.analysis import plot_basins, plot_grazing

    tr, _, _ = general_orbit
    p = general_model().with_(f_av=0.25)
    plot_grazing([("A", tr.samples, [])], tmp_path / "g.png", model=p)
    plot_basins(find_attractors(p, grid=4, transient=50, record=16), tmp_path / "b.png")
    g, b = saved
    assert _vertical(g.axes[0]) == pytest.approx([-BACK, 1.0])
    assert _vertical(b.axes[0]) == pytest.approx([-BACK, 1.0])
    _titles_fit(b)


# -- n-coordinate models -------------------------------------------------------------------------

def test_elements_labelled_by_name(saved, tmp_path):
    """The bearing model's deflections are labelled with their elements' names, and each
    element's boundaries are its own gaps (mesh +-1, bearings +-beta from the model file)."""
    from gearsym.model.toml import model_from_table
    from gearsym.plotting.analysis_basic import plot_elements

    table = _toml("bearing_clearance.toml")
    m = model_from_table(table)
    n = m.structure.n
    t = np.linspace(0, m.period, 20)
    samples = np.column_stack([t, 0.1 * np.sin(t[:, None] * np.arange(1, 2 * n + 1))])
    plot_elements(m, samples, samples[:1, 1:], tmp_path / "e.png", "test")
    (fig,) = saved
    names = [e.name for e in m.structure.elements]
    gaps = {"mesh": 1.0, "bearing_p": table["beta_p"], "bearing_g": table["beta_g"]}
    top = [a for a in fig.axes if a.get_title() in names]
    assert [a.get_title() for a in top] == names
    for a in fig.axes:
        lab = a.get_xlabel() + a.get_ylabel()
        if "delta" in lab:
            owner = [nm for nm in names if nm.replace("_", r"\_") in lab]
            assert len(owner) == 1, lab
    for a in top:
        g = gaps[a.get_title()]
        assert _vertical(a) == pytest.approx([-g, g])
        assert a.get_title().replace("_", r"\_") in a.get_xlabel()
    _titles_fit(fig)


def test_continuation_shows_every_multiplier(saved, tmp_path):
    """A 6-multiplier branch: 6 modulus curves; the axis label is the typeset parameter and
    the (long) title of the bearing model fits."""
    from gearsym.model.toml import model_from_table
    from gearsym.numeric.maps.continuation import BranchPoint, ContinuationResult
    from gearsym.plotting.analysis import plot_continuation

    m = model_from_table(_toml("bearing_clearance.toml"))
    mu = np.array([0.9, 0.5, 0.3, 0.2, 0.1, 0.05])
    pts = [BranchPoint(w, np.zeros(6), mu * (1 + 0.1 * i), np.eye(6), True, "", "x", 1)
           for i, w in enumerate(np.linspace(0.6, 0.62, 5))]
    plot_continuation(ContinuationResult("omega", m, pts, [], "ok"), tmp_path / "c.png")
    (fig,) = saved
    ax, bx = fig.axes
    mods = [l for l in bx.lines if len(l.get_xdata()) == 5]
    got = sorted(float(l.get_ydata()[0]) for l in mods)
    assert got == pytest.approx(sorted(mu))
    assert bx.get_xlabel() == r"$\omega$"
    assert ax.get_ylabel().startswith("$u^*$")
    _titles_fit(fig)


# -- sweeps ----------------------------------------------------------------------------------------

def test_bifurcation_boundaries_and_typeset_title(saved, tmp_path):
    from gearsym.numeric.sweeps.sweep import bifurcation_sweep
    from gearsym.plotting.sweep import plot_bifurcation

    p = general_model()
    s = bifurcation_sweep(p, "f_av", [0.1, 0.25], transient=30, record=4)
    plot_bifurcation(s, tmp_path / "b.png", model=p)
    (fig,) = saved
    ax = fig.axes[0]
    assert _horizontal(ax) == pytest.approx([-BACK, 1.0])
    title = ax.get_title()
    assert "$k_{2}=0.03$" in title and "$b_{b}=0.6$" in title  # typeset like the orbit's
    assert "k2=0.03" not in title
    assert ax.get_xlabel() == "$f_{av}$" or fig.axes[-1].get_xlabel() == "$f_{av}$"
    _titles_fit(fig)


# -- response and regimes ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def general_response():
    from gearsym.numeric.sweeps.response import frequency_response

    return frequency_response(general_model(), "omega", np.linspace(0.58, 0.64, 4), sweep="up",
                              transient=30, record=8)


def test_response_plots_exactly_the_measures(general_response, saved, tmp_path):
    from gearsym.plotting.response import plot_response

    plot_response(general_response, tmp_path / "r.png", measures=["u_rms", "force_max"])
    (fig,) = saved
    assert [a.get_ylabel() for a in fig.axes] == ["RMS of $u$", "maximum mesh force"]
    assert fig.axes[-1].get_xlabel() == r"$\omega$"
    ys = [l.get_ydata() for l in fig.axes[1].lines if len(l.get_ydata()) == 4]
    assert np.allclose(ys[0], general_response.branches[0].series("force_max"))
    _titles_fit(fig)


def test_response_cli_measures(saved, tmp_path, capsys):
    """``response --measure A --measure B`` draws A and B, nothing else."""
    from gearsym.cli import main

    rc = main(["response", "--config", str(EXAMPLES / "gear_general.toml"), "--from", "0.6",
               "--to", "0.62", "--num", "2", "--sweep", "up", "--transient", "10", "--record", "4",
               "--measure", "u_max", "--measure", "u_min", "--plot", str(tmp_path / "r.png")])
    assert rc == 0
    (fig,) = saved
    assert [a.get_ylabel() for a in fig.axes] == ["maximum of $u$", "minimum of $u$"]


def _chart(events):
    from gearsym import GearParams
    from gearsym.numeric.sweeps.regimes import RegimeChart

    v1, v2 = np.linspace(0.5, 0.9, 5), np.linspace(0.05, 0.15, 3)
    regime = np.array([["no-impact"] * 3] * 2 + [["single-sided"] * 3] * 3)
    period = np.array([[1, 1, 2], [1, 2, 2], [1, 1, 1], [3, 1, 1], [1, 1, 1]])
    lam = np.linspace(-0.05, -0.01, 15).reshape(5, 3)
    return RegimeChart("omega", v1, "f_av", v2, GearParams(), regime, period, lam, events)


def test_regimes_legend_period_and_lambda(saved, tmp_path):
    """Two rows of loci ('--loci 2'): the grazing points chain into one curve, the two
    folds are too far apart to chain (isolated dots).  The legend shows a line only for the
    curve, sits outside the axes, and the period and lambda1 of every cell are drawn."""
    from gearsym.plotting.response import plot_regimes

    ev = [{"type": "grazing", "value": 0.70, "value2": 0.05}, {"type": "grazing", "value": 0.72, "value2": 0.15},
          {"type": "fold", "value": 0.55, "value2": 0.05}, {"type": "fold", "value": 0.85, "value2": 0.15}]
    chart = _chart(ev)
    assert len(chart.curves("fold")) == 0 and len(chart.curves("grazing")) == 1
    plot_regimes(chart, tmp_path / "c.png")
    (fig,) = saved
    ax = fig.axes[0]
    leg = ax.get_legend()
    r = _renderer(fig)
    lb, axb = leg.get_window_extent(r), ax.get_window_extent(r)
    assert lb.y1 <= axb.y0 + 0.5  # beneath the axes: covers no cell
    h = {t.get_text().split(" ")[0]: l for t, l in zip(leg.get_texts(), leg.legend_handles)}
    assert h["fold"].get_linestyle() == "None" and h["fold"].get_marker() == "o"
    assert h["grazing"].get_linestyle() == "-" and h["grazing"].get_marker() == "o"
    assert "2 points" in [t.get_text() for t in leg.get_texts() if t.get_text().startswith("fold")][0]
    assert ax.get_xlabel() == r"$\omega$" and ax.get_ylabel() == "$f_{av}$"
    # the period and lambda1 panels hold the chart's own cell values
    meshes = [a.collections[0] for a in fig.axes[1:] if a.collections and a.get_title()]
    per = [m for m in meshes if "period" in m.axes.get_title()][0]
    lam = [m for m in meshes if "lambda" in m.axes.get_title()][0]
    levels = sorted(set(chart.period.ravel()))
    assert np.array_equal(np.asarray(per.get_array()).reshape(3, 5).T,
                          np.searchsorted(levels, chart.period))
    assert np.allclose(np.asarray(lam.get_array()).reshape(3, 5).T, chart.lyapunov)
    _titles_fit(fig)


def test_regimes_of_several_elements_each_class_its_colour(saved, tmp_path):
    """A chart of a model of several elements (cells "mesh no-impact, bearing_g ...", as the
    bearing model's): every class has its own colour in the cells and its own legend entry (they
    were all drawn as "other", grey, with no legend entry, and a grazing curve between two of them
    separated nothing visible); the element class both share is the legend's title, not repeated
    in each label; a grazing curve's entry names its boundary."""
    from matplotlib.colors import to_hex

    from gearsym.plotting.response import plot_regimes

    from gearsym.numeric.maps.curves import CurvePoint, CurveResult

    a, b = "mesh no-impact, bearing_g no-impact", "mesh no-impact, bearing_g single-sided"
    pts = [CurvePoint({"omega": w, "f_av": f}, np.zeros(6), np.zeros(6), True, "", {}, t_star=1.0,
                      element="bearing_p", side="back") for w, f in ((0.6, 0.05), (0.7, 0.15))]
    chart = _chart([])
    chart.two_param = [CurveResult("grazing", "f_av", "omega", 1, "ok", "", pts)]
    chart.regime = np.array([[a] * 3, [a] * 3, [b] * 3, [b, b, "chaotic"], [b, "chaotic", "chaotic"]])
    plot_regimes(chart, tmp_path / "n.png")
    (fig,) = saved
    ax = fig.axes[0]
    legend = ax.get_legend()
    texts = [t.get_text() for t in legend.get_texts()]
    assert "grazing curve of bearing_p:back, period 1: 1 (ok)" in texts  # the curve's boundary named
    leg = {t: to_hex(h.get_facecolor()) for t, h in zip(texts, legend.legend_handles) if "curve" not in t}
    short = {a: "bearing_g no-impact", b: "bearing_g single-sided", "chaotic": "chaotic"}
    assert set(leg) == set(short.values()) and len(set(leg.values())) == 3, leg
    assert legend.get_title().get_text() == "every non-chaotic class: mesh no-impact"  # shared by both
    mesh = ax.collections[0]
    cells = np.asarray(mesh.get_array()).reshape(3, 5).T
    colors = [to_hex(c) for c in mesh.cmap(mesh.norm(cells.ravel()))]
    assert [leg[short[r]] for r in chart.regime.ravel()] == colors


def test_label_mapping():
    from gearsym.plotting.style import label

    m = general_model()
    assert label("omega", m) == r"$\omega$" and label("f_av") == "$f_{av}$"
    assert label("backlash_back", m) == "$b_{b}$"  # the model's own symbol
    assert label("u_p2p", m) == "peak-to-peak $u$"


def test_long_titles_fit(general_orbit, general_response, saved, tmp_path):
    """The titles that ran off the image: a general model's simulate figure and frequency
    response, the bearing model's continuation (its 15 parameters)."""
    from gearsym.model.toml import model_from_table
    from gearsym.numeric.maps.continuation import BranchPoint, ContinuationResult
    from gearsym.plotting.analysis import plot_continuation
    from gearsym.plotting.analysis_basic import plot_trajectory
    from gearsym.plotting.response import plot_response

    plot_trajectory(general_orbit[0], tmp_path / "t.png")
    plot_response(general_response, tmp_path / "r.png")
    m = model_from_table(_toml("bearing_clearance.toml"))
    pts = [BranchPoint(w, np.zeros(6), np.full(6, 0.5), np.eye(6), True, "", "x", 1)
           for w in (0.1, 0.11)]
    plot_continuation(ContinuationResult("f_av", m, pts, [], "ok"), tmp_path / "c.png")
    assert len(saved) == 3
    for fig in saved:
        _titles_fit(fig)


def test_every_measure_has_a_label():
    from gearsym.numeric.sweeps.response import MEASURES
    from gearsym.plotting.style import MEASURE_LABELS

    assert set(MEASURE_LABELS) == set(MEASURES)


def test_other_figures_of_a_general_model(general_orbit, saved, tmp_path):
    """Spectrum, Lyapunov convergence, 2-D map and regime chart of the general model: titles
    inside the figure, typeset (no raw 'k2=' or 'backlash_back'), axes labelled by the model."""
    from types import SimpleNamespace

    from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
    from gearsym.numeric.maps.spectrum import response_spectrum
    from gearsym.numeric.sweeps.sweep import map2d
    from gearsym.plotting.analysis_basic import plot_lyapunov, plot_orbit_elements, plot_spectrum
    from gearsym.plotting.response import plot_regimes
    from gearsym.plotting.sweep import plot_map2d

    p = general_model().with_(f_av=0.25)
    plot_spectrum(response_spectrum(p, (0.0, 0.0), transient=50, periods=16), tmp_path / "s.png")
    plot_lyapunov(lyapunov_spectrum(p, transient=20, periods=40), tmp_path / "l.png")
    plot_map2d(map2d(p, "f_av", [0.2, 0.25], "backlash_back", [0.5, 0.6], periods=5, transient=5),
               tmp_path / "m.png", model=p)
    chart = _chart([])
    chart.base, chart.param2 = p, "backlash_back"
    plot_regimes(chart, tmp_path / "r.png")
    spec, lyap, mp, reg = saved
    for fig in saved:
        _titles_fit(fig)
        text = _all_text(fig)
        assert "k2=" not in text and "backlash_back" not in text, text
    assert mp.axes[0].get_ylabel() == "$b_{b}$" and reg.axes[0].get_ylabel() == "$b_{b}$"
    assert "$k_{2}=0.03$" in mp._suptitle.get_text()
    # an n-coordinate orbit figure: the bearing model's elements, each with its own gaps
    from gearsym.model.toml import model_from_table

    table = _toml("bearing_clearance.toml")
    m = model_from_table(table)
    t = np.linspace(0, m.period, 30)
    samples = np.column_stack([t, 0.2 * np.cos(t[:, None] * np.arange(1, 7))])
    orbit = SimpleNamespace(params=m, period=1, minimal_period=1, fixed_point=samples[0, 1:],
                            multipliers=np.full(6, 0.5), stable=True, motion="x")
    plot_orbit_elements(orbit, samples, tmp_path / "oe.png")
    fig = saved[-1]
    bearing = [a for a in fig.axes if a.get_title() == "bearing_p"][0]
    assert _vertical(bearing) == pytest.approx([-table["beta_p"], table["beta_p"]])
    assert bearing.get_xlabel() == r"$\delta_{\mathrm{bearing\_p}}$"
    _titles_fit(fig)
