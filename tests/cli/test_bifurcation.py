"""``gearsym bifurcation`` / ``map2d``: outputs, one-line errors, resume (faults: tests/fault/)."""

import json

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.cli import main
from gearsym.numeric.sweeps.sweep import Map2D, Sweep, bifurcation_sweep


def run_cli(capsys, *argv):
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # argparse rejects a malformed option this way (status 2)
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def test_bifurcation_writes_files_and_json(tmp_path, capsys):
    out = tmp_path / "fav.npz"
    rc, stdout, err = run_cli(
        capsys, "bifurcation", "--param", "f_av", "--from", "0.06", "--to", "0.1", "--num", "9",
        "--transient", "100", "--record", "20", "--lyapunov", "--out", str(out),
        "--plot", str(tmp_path / "fav.png"), "--json", "--chunk-size", "4",
    )
    assert rc == 0 and err == ""
    d = json.loads(stdout)
    assert d["param"] == "f_av" and d["values"] == 9 and d["record"] == 20
    assert set(d["files"]) == {"npz", "json", "csv", "plot"} and "points" not in d
    assert (tmp_path / "fav.csv").read_text().count("\n") == 10  # header + one row per value
    assert sum(d["periods_detected"].values()) == 9
    s = Sweep.load(out)
    ref = bifurcation_sweep(GearParams(), "f_av", np.linspace(0.06, 0.1, 9), transient=100,
                            record=20, lyapunov=True)
    assert np.array_equal(s.points, ref.points) and np.array_equal(s.lyapunov, ref.lyapunov)
    assert s.meta["gearsym_version"] and s.meta["command"].startswith("gearsym")
    assert (tmp_path / "fav.png").stat().st_size > 0
    assert not (tmp_path / "fav.npz.chunks").exists()  # finished: chunks removed


def test_bifurcation_both_plot_and_text(tmp_path, capsys):
    rc, stdout, err = run_cli(
        capsys, "bifurcation", "--param", "f_av", "--from", "0.06", "--to", "0.09", "--num", "5",
        "--transient", "50", "--record", "10", "--sweep", "both", "--plot", str(tmp_path / "b.png"),
    )
    assert rc == 0 and "5 values of f_av" not in stdout and "10 values of f_av" in stdout
    assert (tmp_path / "b.png").exists()


def test_map2d_cli(tmp_path, capsys):
    rc, stdout, _ = run_cli(
        capsys, "map2d", "--param", "f_av", "0.06", "0.1", "3", "--param2", "omega", "0.58", "0.62",
        "2", "--periods", "40", "--transient", "20", "--out", str(tmp_path / "m.npz"),
        "--plot", str(tmp_path / "m.png"), "--json",
    )
    assert rc == 0
    d = json.loads(stdout)
    assert d["grid"] == [3, 2] and d["cells"] == 6
    m = Map2D.load(tmp_path / "m.npz")
    assert np.all(np.abs(m.lyapunov.sum(axis=-1) + 2 * 0.024) < 1e-9)


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--param", "zeta", "--from", "0", "--to", "1", "--num", "3"], "unknown --param"),
        (["--param", "f_av", "--from", "0.1", "--to", "0.1", "--num", "3"], "empty"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "0"], "--num"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "-2"], "--num"),
        (["--param", "f_av", "--from", "nan", "--to", "0.1", "--num", "3"], "not finite"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "3", "--workers", "0"], "--workers"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "3", "--resume"], "--resume needs --out"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "3", "--out", "/no/such/dir/x.npz"], "does not exist"),
        (["--param", "f_av", "--from", "0", "--to", "0.1", "--num", "3", "--plot", "/no/such/dir/x.png"], "does not exist"),
        (["--param", "k1", "--from", "0.5", "--to", "1.5", "--num", "3"], "k1=1.5"),
    ],
)
def test_bad_options_one_line_exit_2(capsys, extra, needle):
    rc, stdout, err = run_cli(capsys, "bifurcation", *extra)
    assert rc == 2
    assert stdout == ""
    assert len(err.strip().splitlines()) == 1 and needle in err


def test_bad_options_exit_status_via_systemexit(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bifurcation", "--param", "f_av", "--from", "0", "--to", "1", "--num", "0"])
    assert exc.value.code == 2


def test_resume_with_corrupt_chunk_recomputes_it(tmp_path, capsys):
    out = tmp_path / "r.npz"
    ck = tmp_path / "r.npz.chunks"
    ck.mkdir()
    (ck / "chunk-i-00000.npz").write_bytes(b"this is not an npz archive")
    rc, stdout, err = run_cli(capsys, "bifurcation", "--param", "f_av", "--from", "0.06", "--to",
                              "0.1", "--num", "4", "--transient", "5", "--record", "3",
                              "--out", str(out), "--resume", "--json")
    assert rc == 0
    assert len(err.strip().splitlines()) == 1 and "chunk-i-00000.npz" in err and "corrupt" in err
    assert json.loads(stdout)["chunks"] == {"chunks_total": 1, "chunks_computed": 1,
                                            "chunks_resumed": 0, "chunks_corrupt": 1}
    ref = bifurcation_sweep(GearParams(), "f_av", np.linspace(0.06, 0.1, 4), transient=5, record=3)
    assert np.array_equal(Sweep.load(out).points, ref.points)
