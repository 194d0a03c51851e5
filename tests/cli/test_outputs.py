"""Outputs: never clobber a file gearsym did not write, --force, --resume with nothing to resume,
checksums of result files, and file modes that follow the umask."""

import json
import os
import zipfile

import numpy as np
import pytest

from gearsym import GearParams, InputError
from gearsym.cli import main
from gearsym.fileio import atomic_write
from gearsym.numeric.sweeps.sweep import Map2D, Sweep, bifurcation_sweep, map2d

SWEEP = ["bifurcation", "--param", "f_av", "--from", "0.06", "--to", "0.1", "--num", "4",
         "--transient", "5", "--record", "3"]


def run_cli(capsys, *argv):
    try:
        rc = main(list(argv))
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def _one_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("resume", [False, True])
def test_foreign_out_file_is_never_replaced_without_force(tmp_path, capsys, resume):
    out = tmp_path / "existing.npz"
    np.savez(out, mine=np.arange(5))  # a user's own archive, not a gearsym result
    before = out.read_bytes()
    extra = ["--resume"] if resume else []
    rc, stdout, err = run_cli(capsys, *SWEEP, "--out", str(out), *extra)
    assert rc == 2 and stdout == "" and "existing.npz" in _one_line(err) and "--force" in err
    assert out.read_bytes() == before and not (tmp_path / "existing.json").exists()
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(out), *extra, "--force")
    assert rc == 0
    assert Sweep.load(out).points.shape == (4, 3, 2)


def test_users_csv_beside_the_result_is_not_replaced(tmp_path, capsys):
    (tmp_path / "mydata.csv").write_text("my,own\n1,2\n")
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(tmp_path / "mydata.npz"))
    assert rc == 2 and "mydata.csv" in _one_line(err)
    assert (tmp_path / "mydata.csv").read_text() == "my,own\n1,2\n"
    assert not (tmp_path / "mydata.npz").exists()


def test_own_result_is_replaced_and_an_edited_csv_is_not(tmp_path, capsys):
    out = tmp_path / "s.npz"
    assert run_cli(capsys, *SWEEP, "--out", str(out))[0] == 0
    assert run_cli(capsys, *SWEEP, "--out", str(out))[0] == 0  # gearsym's own sweep: replaced
    with (tmp_path / "s.csv").open("a") as fh:
        fh.write("a line the user added\n")
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(out))
    assert rc == 2 and "s.csv" in _one_line(err)


def test_a_result_of_another_kind_is_refused(tmp_path, capsys):
    out = tmp_path / "s.npz"
    assert run_cli(capsys, *SWEEP, "--out", str(out))[0] == 0
    rc, _, err = run_cli(capsys, "map2d", "--param", "f_av", "0.06", "0.1", "2", "--param2",
                         "omega", "0.6", "0.62", "2", "--periods", "5", "--transient", "5",
                         "--out", str(out))
    assert rc == 2 and "map2d" in _one_line(err)
    assert Sweep.load(out).param == "f_av"


def test_resume_with_nothing_to_resume(tmp_path, capsys):
    out = tmp_path / "r.npz"
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(out), "--resume")
    assert rc == 0 and "nothing to resume" in _one_line(err) and "starting afresh" in err
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(out), "--resume")
    assert rc == 2 and "nothing to resume" in _one_line(err) and "--force" in err
    rc, _, err = run_cli(capsys, *SWEEP, "--out", str(out), "--resume", "--force")
    assert rc == 0 and "starting afresh" in err


def test_existing_plot_is_refused_and_replaced_with_force(tmp_path, capsys):
    """A figure carries no gearsym mark: an existing one is the user's until --force says not."""
    plot = tmp_path / "p.png"
    plot.write_bytes(b"old")
    rc, stdout, err = run_cli(capsys, *SWEEP, "--plot", str(plot))
    assert rc == 2 and stdout == "" and "p.png" in _one_line(err) and "--force" in err
    assert plot.read_bytes() == b"old"
    rc, _, err = run_cli(capsys, *SWEEP, "--plot", str(plot), "--force")
    assert rc == 0 and err == ""
    assert plot.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("argv, name", [
    (["reproduce", "--quick", "--out", "{d}"], "REPORT.md"),
    (["derive", "--out", "{d}"], "gear_pair.tex"),
    (["bench", "--quick", "--write-report", "{d}/bench.md"], "bench.md"),
])
def test_other_writing_commands_refuse_foreign_files(tmp_path, capsys, argv, name):
    (tmp_path / name).write_text("my notes\n")
    rc, stdout, err = run_cli(capsys, *[a.format(d=tmp_path) for a in argv])
    assert rc == 2 and stdout == "" and name in _one_line(err) and "--force" in err
    assert (tmp_path / name).read_text() == "my notes\n"


@pytest.mark.parametrize("path, kind", [("derivations/gear_pair.tex", "derivation"),
                                        ("reports/REPORT.md", "report"),
                                        ("reports/benchmarks.md", "benchmarks")])
def test_gearsyms_own_text_outputs_are_recognised(path, kind):
    from pathlib import Path

    from gearsym.fileio import guard_output, output_kind

    f = Path(__file__).resolve().parents[2] / path  # committed outputs of derive/reproduce/bench
    assert output_kind(f) == kind
    assert guard_output(f, kind) == f  # may be replaced by the command that wrote it
    with pytest.raises(InputError, match="--force"):
        guard_output(f, "sweep")


def test_python_save_uses_the_same_rule(tmp_path):
    s = bifurcation_sweep(GearParams(), "f_av", [0.08], transient=5, record=3)
    (tmp_path / "x.json").write_text('{"mine": 1}')
    with pytest.raises(InputError, match="x.json"):
        s.save(tmp_path / "x.npz")
    assert (tmp_path / "x.json").read_text() == '{"mine": 1}'
    s.save(tmp_path / "x.npz", force=True)
    assert json.loads((tmp_path / "x.json").read_text())["kind"] == "sweep"
    s.save(tmp_path / "x.npz")  # its own result now


def _rewrite_member(npz, name, fn):
    """Rewrite one array of an .npz as a valid archive (CRCs right) with ``fn`` applied to it."""
    with np.load(npz, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data[name] = fn(data[name])
    os.unlink(npz)
    with zipfile.ZipFile(npz, "w") as zf:
        for k, a in data.items():
            with zf.open(f"{k}.npy", "w") as fh:
                np.lib.format.write_array(fh, a, allow_pickle=False)


def test_result_failing_its_checksum_is_an_error_naming_it(tmp_path):
    s = bifurcation_sweep(GearParams(), "f_av", [0.08, 0.09], transient=5, record=3)
    npz, _ = s.save(tmp_path / "s.npz")

    def nudge(a):
        b = a.copy()
        b[0, 0, 0] = np.nextafter(b[0, 0, 0], np.inf)  # one ulp: a valid, plausible file
        return b

    _rewrite_member(npz, "points", nudge)
    with pytest.raises(InputError, match=r"s\.npz.*checksum"):
        Sweep.load(npz)
    npz, _ = s.save(tmp_path / "t.npz")
    raw = bytearray(npz.read_bytes())
    raw[len(raw) // 2] ^= 0x10  # a bit flip in the middle of the archive
    npz.write_bytes(bytes(raw))
    with pytest.raises(InputError, match=r"t\.npz.*corrupt"):
        Sweep.load(npz)


def test_files_get_the_umask_mode(tmp_path):
    s = bifurcation_sweep(GearParams(), "f_av", [0.08], transient=5, record=3)
    m = map2d(GearParams(), "f_av", [0.08], "omega", [0.6], periods=5, transient=5)
    old = os.umask(0o027)
    try:
        for mask in (0o027, 0o002):
            os.umask(mask)
            d = tmp_path / f"u{mask:o}"
            d.mkdir()
            files = [atomic_write(d / "a.txt", "x")]
            s.save(d / "s.npz")
            m.save(d / "m.npz")
            files += [d / n for n in ("s.npz", "s.json", "s.csv", "m.npz", "m.json", "m.csv")]
            with open(d / "plain.txt", "w"):  # what open() gives: the reference
                pass
            want = (d / "plain.txt").stat().st_mode & 0o777
            assert want == 0o666 & ~mask
            assert {f.name: f.stat().st_mode & 0o777 for f in files} == {f.name: want for f in files}
    finally:
        os.umask(old)


def test_map_csv_holds_the_largest_exponent(tmp_path):
    import csv

    m = map2d(GearParams(), "f_av", [0.06, 0.1], "omega", [0.6, 0.62], periods=20, transient=10)
    m.save(tmp_path / "m.npz")
    with (tmp_path / "m.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    got = {(float(r["f_av"]), float(r["omega"])): float(r["lambda1"]) for r in rows}
    want = {(float(a), float(b)): float(m.lyapunov[i, j, 0])
            for i, a in enumerate(m.values) for j, b in enumerate(m.values2)}
    assert got == want
    assert np.array_equal(Map2D.load(tmp_path / "m.npz").lyapunov, m.lyapunov)
