"""Batched sweeps: agreement with direct runs, invariants, hysteresis branches, files, resume."""

import json

import numpy as np
import pytest

from gearsym import GearParams, InputError
from gearsym.numeric.engine.flow import run_batch, simulate
from gearsym.numeric.sweeps.sweep import Map2D, Sweep, bifurcation_sweep, detect_period, map2d

BASE = GearParams()
VALS = np.linspace(0.05, 0.1, 12)


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `lyap_sweep` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_sweep")


@pytest.fixture(scope="module")
def lyap_sweep():
    return bifurcation_sweep(BASE, "f_av", VALS, transient=200, record=60, lyapunov=True,
                             chunk_size=5)


def test_sweep_point_equals_direct_simulate(lyap_sweep):
    s = bifurcation_sweep(BASE, "f_av", VALS, transient=200, record=60, chunk_size=5)
    for i in (0, 5, 11):
        tr = simulate(BASE.with_(f_av=float(VALS[i])), (0.0, 0.0), transient=200, periods=60)
        assert np.array_equal(s.points[i], tr.poincare)
        assert s.motion[i] == tr.motion
    # the tangent does not perturb the trajectory: same points with and without lyapunov
    assert np.array_equal(s.points, lyap_sweep.points)


def test_lyapunov_sum_is_minus_two_xi_for_every_value(lyap_sweep):
    # tr A_r = -2 xi in every region and S = I: lambda1 + lambda2 = -2 xi exactly (Liouville)
    assert lyap_sweep.lyapunov.shape == (VALS.size, 2)
    assert np.all(np.abs(lyap_sweep.lyapunov.sum(axis=1) + 2 * BASE.xi) < 1e-9)
    assert np.all(lyap_sweep.lyapunov[:, 0] >= lyap_sweep.lyapunov[:, 1])


def test_xi_sweep_groups_tables_and_keeps_the_sum():
    xis = np.array([0.01, 0.024, 0.05, 0.024])
    s = bifurcation_sweep(BASE.with_(f_av=0.1), "xi", xis, transient=50, record=20, lyapunov=True)
    assert np.all(np.abs(s.lyapunov.sum(axis=1) + 2 * xis) < 1e-9)
    assert np.array_equal(s.points[1], s.points[3])
    tr = simulate(BASE.with_(f_av=0.1, xi=0.05), transient=50, periods=20)
    assert np.array_equal(s.points[2], tr.poincare)


def test_omega_sweep_matches_simulate():
    oms = [0.55, 0.61, 0.7]
    s = bifurcation_sweep(BASE, "omega", oms, transient=30, record=10, chunk_size=2)
    for i, w in enumerate(oms):
        tr = simulate(BASE.with_(omega=w), transient=30, periods=10)
        assert np.array_equal(s.points[i], tr.poincare)


def test_chunk_size_does_not_change_results(lyap_sweep):
    s = bifurcation_sweep(BASE, "f_av", VALS, transient=200, record=60, lyapunov=True,
                          chunk_size=50)
    for k in ("points", "lyapunov", "period", "motion", "status"):
        assert np.array_equal(getattr(s, k), getattr(lyap_sweep, k))


def test_period_detection_known_cases():
    s = bifurcation_sweep(BASE, "f_av", [0.09, 0.25], transient=300, record=40)
    assert s.period.tolist() == [1, 1]
    assert detect_period(np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]] * 6)) == 3
    assert detect_period(np.array([[0.0, 0.0]])) == 0
    assert detect_period(np.array([[np.nan, 0.0]] * 5)) == 0


def test_hysteresis_both_branches():
    vals = np.linspace(0.1, 0.055, 8)  # given descending: branches are still up then down
    s = bifurcation_sweep(BASE, "f_av", vals, transient=150, record=30, sweep="both",
                          chunk_size=3)
    assert s.points.shape == (16, 30, 2)
    assert s.direction.tolist() == ["up"] * 8 + ["down"] * 8
    up, down = s.branch("up"), s.branch("down")
    assert up.points.shape == down.points.shape == (8, 30, 2)
    assert np.all(np.diff(up.values) > 0) and np.all(np.diff(down.values) < 0)
    ind = bifurcation_sweep(BASE, "f_av", [vals.min(), vals.max()], transient=150, record=30)
    assert np.array_equal(up.points[0], ind.points[0])
    assert np.array_equal(down.points[0], ind.points[1])
    # the second up value continues from the first one's final state
    r0 = run_batch(BASE.with_(f_av=float(up.values[0])), (0.0, 0.0), n_transient=150, n_record=30)
    r1 = run_batch(BASE.with_(f_av=float(up.values[1])), r0.final[0, :2], n_transient=150,
                   n_record=30)
    assert np.array_equal(up.points[1], r1.poincare[0])
    with pytest.raises(InputError):
        up.branch("down")


def test_save_load_round_trip(tmp_path, lyap_sweep):
    npz, js = lyap_sweep.save(tmp_path / "run.npz")
    assert npz.name == "run.npz" and js.name == "run.json"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files left
    back = Sweep.load(npz)
    for k in ("values", "points", "lyapunov", "direction", "status", "period", "motion"):
        a, b = getattr(back, k), getattr(lyap_sweep, k)
        assert a.dtype != object and np.array_equal(a, b)
    assert back.param == "f_av" and back.meta == json.loads(json.dumps(lyap_sweep.meta))
    assert json.loads(js.read_text())["summary"]["values"] == VALS.size
    s = bifurcation_sweep(BASE, "f_av", [0.2], transient=5, record=3)
    assert Sweep.load(s.save(tmp_path / "nolyap")[0]).lyapunov is None


def test_load_rejects_bad_files(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    with pytest.raises(InputError, match="not a readable .npz"):
        Sweep.load(bad)
    other = tmp_path / "other.npz"
    np.savez(other, values=np.zeros(3))
    with pytest.raises(InputError, match="not a gearsym sweep"):
        Sweep.load(other)
    with pytest.raises(InputError, match="does not exist"):
        Sweep.load(tmp_path / "missing.npz")
    with pytest.raises(InputError, match="not a gearsym 2-D map"):
        Map2D.load(other)


def test_to_dataframe_or_clear_error():
    s = bifurcation_sweep(BASE, "f_av", [0.1, 0.2], transient=5, record=3, lyapunov=True)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(InputError, match="pandas"):
            s.to_dataframe()
    else:
        df = s.to_dataframe()
        assert df.shape[0] == 6 and {"f_av", "u", "du", "lambda1"} <= set(df.columns)


def test_checkpoint_resume_equals_uninterrupted(tmp_path):
    ref = bifurcation_sweep(BASE, "f_av", VALS, transient=100, record=20, lyapunov=True,
                            chunk_size=4)
    d = tmp_path / "ck"
    bifurcation_sweep(BASE, "f_av", VALS, transient=100, record=20, lyapunov=True,
                      chunk_size=4, checkpoint_dir=d)
    files = sorted(p.name for p in d.iterdir())
    assert files == ["chunk-i-00000.npz", "chunk-i-00001.npz", "chunk-i-00002.npz"]
    (d / "chunk-i-00001.npz").unlink()
    s = bifurcation_sweep(BASE, "f_av", VALS, transient=100, record=20, lyapunov=True,
                          chunk_size=4, checkpoint_dir=d, resume=True)
    assert s.meta["timing"]["chunks_resumed"] == 2 and s.meta["timing"]["chunks_computed"] == 1
    assert np.array_equal(s.points, ref.points) and np.array_equal(s.lyapunov, ref.lyapunov)


def test_hysteresis_resume_continues_the_branch(tmp_path):
    kw = dict(transient=80, record=10, sweep="both", chunk_size=3)
    ref = bifurcation_sweep(BASE, "f_av", VALS, **kw)
    d = tmp_path / "ck"
    bifurcation_sweep(BASE, "f_av", VALS, checkpoint_dir=d, **kw)
    for name in ("chunk-up-00002.npz", "chunk-up-00003.npz", "chunk-down-00003.npz"):
        (d / name).unlink()
    s = bifurcation_sweep(BASE, "f_av", VALS, checkpoint_dir=d, resume=True, **kw)
    assert s.meta["timing"]["chunks_resumed"] == 5
    assert np.array_equal(s.points, ref.points)


def test_resume_rejects_foreign_chunks_and_recomputes_corrupt_ones(tmp_path, capfd):
    d = tmp_path / "ck"
    kw = dict(transient=10, record=5, chunk_size=4, checkpoint_dir=d)
    ref = bifurcation_sweep(BASE, "f_av", VALS, **kw)
    with pytest.raises(InputError, match="different sweep"):
        bifurcation_sweep(BASE, "f_av", VALS, **dict(kw, transient=11), resume=True)
    (d / "chunk-i-00002.npz").write_bytes(b"\x00garbage")
    capfd.readouterr()
    s = bifurcation_sweep(BASE, "f_av", VALS, **kw, resume=True)
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "chunk-i-00002.npz" in err[0] and "recomputing" in err[0]
    t = s.meta["timing"]
    assert (t["chunks_corrupt"], t["chunks_resumed"], t["chunks_computed"]) == (1, 2, 1)
    assert np.array_equal(s.points, ref.points)


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(param="nope"), "unknown param"),
        (dict(values=[]), "non-empty"),
        (dict(values=[0.1, np.nan]), "non-finite"),
        (dict(sweep="sideways"), "sweep="),
        (dict(resume=True), "checkpoint_dir"),
        (dict(param="k1", values=[0.5, 1.2]), "k1=1.2"),
        (dict(record=0), "record"),
        (dict(chunk_size=0), "chunk_size"),
    ],
)
def test_bad_inputs(kw, msg):
    args = dict(param="f_av", values=[0.1])
    args.update(kw)
    with pytest.raises(InputError, match=msg):
        bifurcation_sweep(BASE, args.pop("param"), args.pop("values"), **args)


def test_map2d_sum_and_agreement_with_sweep(tmp_path):
    v1, v2 = np.array([0.06, 0.08, 0.1]), np.array([0.58, 0.61])
    m = map2d(BASE, "f_av", v1, "omega", v2, periods=80, transient=40, chunk_size=2)
    assert m.lyapunov.shape == (3, 2, 2) and m.period.shape == (3, 2)
    assert np.all(np.abs(m.lyapunov.sum(axis=-1) + 2 * BASE.xi) < 1e-9)
    for j, w in enumerate(v2):
        s = bifurcation_sweep(BASE.with_(omega=float(w)), "f_av", v1, transient=40, record=80,
                              lyapunov=True)
        assert np.array_equal(m.lyapunov[:, j], s.lyapunov)
        assert np.array_equal(m.period[:, j], [detect_period(p) for p in s.points])
    back = Map2D.load(m.save(tmp_path / "m.npz")[0])
    assert np.array_equal(back.lyapunov, m.lyapunov) and np.array_equal(back.period, m.period)
    with pytest.raises(InputError, match="two different"):
        map2d(BASE, "f_av", v1, "f_av", v1)


def test_worker_with_different_engine_is_refused(monkeypatch):
    import gearsym.numeric.sweeps.sweep as sw
    from gearsym import NumericalFault

    real = sw._chunk_independent

    def stale(*args):
        out = real(*args)
        out["engine"] = np.array("0123456789abcdef")
        return out

    monkeypatch.setattr(sw, "_chunk_independent", stale)
    with pytest.raises(NumericalFault, match="different gearsym engine"):
        bifurcation_sweep(BASE, "f_av", VALS, transient=5, record=3)


def test_csv_table_matches_the_arrays(tmp_path):
    import csv

    s = bifurcation_sweep(BASE, "f_av", [0.08, 0.25], transient=50, record=6, lyapunov=True)
    s.save(tmp_path / "s.npz")
    with (tmp_path / "s.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["f_av"]) for r in rows] == s.values.tolist()
    assert [float(r["lambda1"]) for r in rows] == s.lyapunov[:, 0].tolist()
    assert [float(r["u_last"]) for r in rows] == s.points[:, -1, 0].tolist()
    assert [int(r["period"]) for r in rows] == s.period.tolist()


def test_map2d_resume_reuses_sound_chunks_and_recomputes_damaged_ones(tmp_path, capfd):
    v1, v2 = np.array([0.06, 0.08, 0.1]), np.array([0.58, 0.61])
    kw = dict(periods=30, transient=20, chunk_size=2)
    ref = map2d(BASE, "f_av", v1, "omega", v2, **kw)
    d = tmp_path / "ck"
    map2d(BASE, "f_av", v1, "omega", v2, checkpoint_dir=d, **kw)
    files = sorted(d.glob("chunk-m-*.npz"))
    assert len(files) == 3
    files[0].unlink()
    files[2].write_bytes(files[2].read_bytes()[:100])
    capfd.readouterr()
    m = map2d(BASE, "f_av", v1, "omega", v2, checkpoint_dir=d, resume=True, **kw)
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and files[2].name in err[0]
    t = m.meta["timing"]
    assert (t["chunks_resumed"], t["chunks_computed"], t["chunks_corrupt"]) == (1, 2, 1)
    for k in ("lyapunov", "period", "status", "motion"):
        assert np.array_equal(getattr(m, k), getattr(ref, k)), k
