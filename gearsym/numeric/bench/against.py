"""This tree's benchmark timings against another revision of gearsym, measured now, interleaved.

A stored ``reports/benchmarks.md`` holds the seconds of one run on one day; on a shared or
virtual machine the same code can take 1.5x as long on another day (other jobs, another host).
A speed target such as "within 1.10x of the report" therefore means: within 1.10x of the code
that produced the report, measured on this machine at the same time.  :func:`compare_against`
does that: it runs the reference tree's own ``gearsym bench --json`` and this tree's, each in a
fresh interpreter, alternating reference and current for ``rounds`` rounds (so a slow spell of
the machine hits both), and keeps each workload's minimum over the rounds (the least-disturbed
run, the rule of :mod:`timeit`).  Each tree defines its workloads with its own bench code, so
the reference numbers are exactly what that revision's report measured.

The reference is a git revision of the repository this gearsym runs from (or of the current
directory's repository), extracted with ``git archive`` into a temporary directory, or a
directory holding a gearsym source tree.  Nothing is written outside a temporary directory.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ... import defaults as D
from ...errors import InputError

#: Default speed target: this tree's minimum over the reference's minimum, per workload.
TOLERANCE = 1.10
#: Rows the target does not apply to: the SciPy baseline (not gearsym's engine; its ratio shows
#: how much the machine drifted between the runs) and derived rows.
CONTROL_ROWS = ("baseline",)
#: Rows faster than this (seconds) are dominated by timer and scheduling noise: shown, no verdict.
NOISE_FLOOR = 0.01

_DRIVER = ("import sys, gearsym; sys.stderr.write('GEARSYM_FILE=' + str(gearsym.__file__) + '\\n'); "
           "from gearsym.cli import main; sys.exit(main(sys.argv[1:]))")


@dataclass
class Comparison:
    """The result of :func:`compare_against`.

    ``rows``: one dict per workload both trees measured, in this tree's order, with
    ``reference`` / ``current`` (every round's seconds), ``reference_min`` / ``current_min``,
    ``ratio`` = current_min / reference_min, ``target`` (None: no verdict) and ``met``.
    """

    reference: str
    label: str
    rounds: int
    tolerance: float
    rows: list[dict]
    only_reference: list[str] = field(default_factory=list)
    only_current: list[str] = field(default_factory=list)
    load_average: list[list[float]] = field(default_factory=list)
    seconds: float = 0.0

    def as_json(self) -> dict:
        """Plain-data form (the ``comparison`` entry of ``gearsym bench --json``)."""
        return {"reference": self.reference, "label": self.label, "rounds": self.rounds,
                "tolerance": self.tolerance, "rows": self.rows,
                "only_reference": self.only_reference, "only_current": self.only_current,
                "load_average": self.load_average, "seconds": self.seconds}


def _git(repo: Path, *args: str, binary: bool = False):
    r = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, check=False)
    return r.returncode, (r.stdout if binary else r.stdout.decode().strip())


def _repositories() -> list[Path]:
    """Git work trees to look up a revision in: this gearsym's source, then the current directory."""
    import gearsym

    out = []
    for start in (Path(gearsym.__file__).resolve().parents[1], Path.cwd()):
        code, top = _git(start, "rev-parse", "--show-toplevel")
        if code == 0 and top and Path(top) not in out:
            out.append(Path(top))
    return out


def resolve_reference(ref: str, workdir: str | os.PathLike[str]) -> tuple[Path, str]:
    """The source tree of ``ref`` and a label for it.

    ``ref`` is a directory holding ``gearsym/__init__.py`` (used in place) or a git revision
    (extracted with ``git archive`` into ``workdir``).  Raises :class:`InputError` (one line)
    when it is neither.

    Example
    -------
    >>> import tempfile
    >>> resolve_reference("no-such-revision-xyz", tempfile.mkdtemp())   # doctest: +SKIP
    Traceback (most recent call last):
    InputError: --against 'no-such-revision-xyz': neither a gearsym source tree nor a git revision ...
    """
    p = Path(ref)
    if p.is_dir():
        if (p / "gearsym" / "__init__.py").is_file():
            return p.resolve(), f"source tree {p.resolve()}"
        raise InputError(f"--against {ref!r}: a directory without gearsym/__init__.py; "
                         "allowed: a gearsym source tree or a git revision")
    repos = _repositories()
    for repo in repos:
        code, sha = _git(repo, "rev-parse", "--verify", "--quiet", f"{ref}^{{commit}}")
        if code != 0 or not sha:
            continue
        code, tar = _git(repo, "archive", "--format=tar", sha, "gearsym", binary=True)
        if code != 0:
            continue
        dest = Path(workdir) / f"gearsym-{sha[:12]}"
        dest.mkdir(parents=True, exist_ok=True)
        with tarfile.open(fileobj=io.BytesIO(tar)) as tf:
            tf.extractall(dest, filter="data")
        if not (dest / "gearsym" / "__init__.py").is_file():
            break
        # the label goes into a committed report: the revision, not this machine's path to it
        return dest, f"{sha[:7]} (git revision {ref!r})"
    where = ", ".join(str(r) for r in repos) or "no git repository here"
    raise InputError(f"--against {ref!r}: neither a gearsym source tree nor a git revision of "
                     f"{where}; allowed: a directory or a revision such as a commit hash or tag")


def _options(tree: Path | None, *, quick: bool, workers: int, dask: bool) -> list[str]:
    """The ``gearsym bench`` options for one tree: the paper-model rows, without peers."""
    help_text = _run(tree, ["bench", "--help"], tree_check=False, allowed=(0,))[0]
    opts = ["bench", "--json", "--workers", str(workers)]
    if quick:
        opts.append("--quick")
    if not dask:
        opts.append("--no-dask")
    if "--rows" in help_text:
        opts += ["--rows", "paper"]
    if "--no-peers" in help_text:
        opts.append("--no-peers")
    return opts


def _run(tree: Path | None, argv: list[str], *, tree_check: bool = True,
         allowed: tuple[int, ...] = (0, 1)) -> tuple[str, str]:
    """Run ``gearsym argv`` in a fresh interpreter on ``tree`` (None: the gearsym this process
    imported, by its source directory: an installed copy or a leftover directory in
    site-packages, e.g. numba cache files of an earlier non-editable install, must not stand in).

    ``allowed``: the exit statuses that are results (``gearsym bench`` exits 1 when one of its
    correctness checks fails, and still prints its JSON).
    """
    import gearsym

    env = dict(os.environ)
    root = tree if tree is not None else Path(gearsym.__file__).resolve().parents[1]
    env["PYTHONPATH"] = str(root) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryDirectory(prefix="gearsym-against-") as cwd:
        r = subprocess.run([sys.executable, "-c", _DRIVER, *argv], capture_output=True, text=True,
                           env=env, cwd=cwd, check=False)
    label = str(tree) if tree is not None else "this gearsym"
    if r.returncode not in allowed:
        last = (r.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise InputError(f"--against: gearsym {' '.join(argv[:2])} of {label} exited with "
                         f"status {r.returncode}: {last}")
    if tree_check and tree is not None:
        used = next((ln.split("=", 1)[1] for ln in r.stderr.splitlines()
                     if ln.startswith("GEARSYM_FILE=")), "")
        if not Path(used).resolve().is_relative_to(tree.resolve()):
            raise InputError(f"--against: the reference run imported gearsym from {used}, "
                             f"not from {tree} (an installed copy shadows PYTHONPATH)")
    return r.stdout, r.stderr


def _seconds(stdout: str, stderr: str, label: str) -> dict[str, float]:
    try:
        data = json.loads(stdout)
    except json.JSONDecodeError:
        last = (stderr.strip().splitlines() or ["(no output)"])[-1]
        raise InputError(f"--against: gearsym bench of {label} printed no JSON: {last}") from None
    return {w["name"]: float(w["seconds"]) for w in data["workloads"]
            if w.get("seconds") is not None and w["seconds"] == w["seconds"]}


def summarise(reference: list[dict[str, float]], current: list[dict[str, float]],
              tolerance: float = TOLERANCE) -> tuple[list[dict], list[str], list[str]]:
    """Per workload in both: every round, the minima, their ratio and the verdict.

    ``reference`` and ``current`` are lists (one per round) of ``{workload: seconds}``.  A
    workload's verdict is ``current_min / reference_min <= tolerance``, except for the control
    rows (:data:`CONTROL_ROWS`) and rows whose reference minimum is below :data:`NOISE_FLOOR`.

    Returns ``(rows, only_in_reference, only_in_current)``.

    Example
    -------
    >>> rows, _, _ = summarise([{"a": 1.0}, {"a": 0.8}], [{"a": 0.9}, {"a": 0.85}])
    >>> round(rows[0]["ratio"], 4), rows[0]["met"]
    (1.0625, True)
    """
    ref_names = [n for n in reference[0]] if reference else []
    cur_names = [n for n in current[0]] if current else []
    rows = []
    for name in cur_names:
        if name not in ref_names:
            continue
        r = [run[name] for run in reference if name in run]
        c = [run[name] for run in current if name in run]
        r_min, c_min = min(r), min(c)
        ratio = c_min / r_min if r_min > 0 else float("nan")
        judged = name not in CONTROL_ROWS and r_min >= NOISE_FLOOR
        rows.append({"name": name, "reference": r, "current": c, "reference_min": r_min,
                     "current_min": c_min, "ratio": ratio,
                     "target": tolerance if judged else None,
                     "met": (ratio <= tolerance) if judged else None})
    only_ref = [n for n in ref_names if n not in cur_names]
    only_cur = [n for n in cur_names if n not in ref_names]
    return rows, only_ref, only_cur


def compare_against(ref: str, *, rounds: int = D.BENCH_AGAINST_ROUNDS, quick: bool = False,
                    workers: int = 2, dask: bool = True, tolerance: float = TOLERANCE,
                    progress: bool = False,
                    tree: tuple[Path, str] | None = None) -> Comparison:
    """Run the paper-model benchmark of ``ref`` and of this gearsym, interleaved, ``rounds`` times.

    Parameters
    ----------
    ref : a git revision (e.g. the commit that wrote ``reports/benchmarks.md``) or a directory
        with a gearsym source tree.
    rounds : how many times each tree's ``gearsym bench --json`` runs (reference first in each
        round); each workload keeps its minimum.
    quick, workers, dask : passed to both benches (``--quick``, ``--workers``, ``--no-dask``).
    tolerance : the target ratio (this tree / reference) for every judged row.
    tree : an already resolved ``(path, label)`` from :func:`resolve_reference`.

    Returns
    -------
    Comparison

    Example
    -------
    >>> c = compare_against("b61f154", rounds=2)          # doctest: +SKIP
    >>> [(r["name"], round(r["ratio"], 2)) for r in c.rows][:1]   # doctest: +SKIP
    [('baseline', 0.99)]
    """
    if isinstance(rounds, bool) or not isinstance(rounds, int) or rounds < 1:
        raise InputError(f"rounds={rounds!r} must be an integer >= 1")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="gearsym-ref-") as work:
        path, label = tree if tree is not None else resolve_reference(ref, work)
        ref_opts = _options(path, quick=quick, workers=workers, dask=dask)
        cur_opts = _options(None, quick=quick, workers=workers, dask=dask)
        ref_runs, cur_runs, loads = [], [], []
        for i in range(rounds):
            for which, t, opts, runs in (("reference", path, ref_opts, ref_runs),
                                         ("this tree", None, cur_opts, cur_runs)):
                if progress:
                    sys.stderr.write(f"[against {i + 1}/{rounds}] {which}: gearsym "
                                     f"{' '.join(opts)}\n")
                    sys.stderr.flush()
                ts = time.perf_counter()
                runs.append(_seconds(*_run(t, opts), str(t) if t else "this gearsym"))
                loads.append([round(x, 2) for x in os.getloadavg()])
                if progress:
                    shown = ", ".join(f"{k} {v:.3g}" for k, v in runs[-1].items())
                    sys.stderr.write(f"[against {i + 1}/{rounds}] {which} done in "
                                     f"{time.perf_counter() - ts:.0f} s: {shown}\n")
                    sys.stderr.flush()
    rows, only_ref, only_cur = summarise(ref_runs, cur_runs, tolerance)
    return Comparison(ref, label, rounds, tolerance, rows, only_ref, only_cur, loads,
                      time.perf_counter() - t0)


def comparison_markdown(c: Comparison | dict) -> list[str]:
    """The report section of a comparison (a :class:`Comparison` or its ``as_json``)."""
    d = c.as_json() if isinstance(c, Comparison) else c
    lines = [f"## Against {d['label']}", "",
             f"Both trees' own `gearsym bench --json` (paper-model rows), each in a fresh "
             f"interpreter, alternating reference and this tree for {d['rounds']} rounds on "
             f"this machine ({d['seconds']:.0f} s); seconds are each workload's minimum over "
             f"the rounds, the ratio is this tree's over the reference's.", "",
             "| workload | reference s | this tree s | ratio | target | met | every round (reference / this tree) |",
             "|---|---:|---:|---:|---:|:---:|---|"]
    for r in d["rows"]:
        rounds = "; ".join(f"{a:.3g} / {b:.3g}" for a, b in zip(r["reference"], r["current"]))
        target = f"≤ {r['target']:g}×" if r["target"] is not None else "–"
        met = "–" if r["met"] is None else ("yes" if r["met"] else "**no**")
        lines.append(f"| {r['name']} | {r['reference_min']:.4g} | {r['current_min']:.4g} | "
                     f"{r['ratio']:.3f} | {target} | {met} | {rounds} |")
    judged = [r for r in d["rows"] if r["met"] is not None]
    missed = [r["name"] for r in judged if not r["met"]]
    lines.append("")
    if judged:
        worst = max(judged, key=lambda r: r["ratio"])
        lines.append((f"Every judged workload within {d['tolerance']:g}× of the reference"
                      if not missed else "Slower than the target: " + ", ".join(f"`{m}`" for m in missed))
                     + f"; the largest ratio is {worst['ratio']:.3f} (`{worst['name']}`).")
    lines.append(f"No verdict for {', '.join(f'`{n}`' for n in CONTROL_ROWS)} (the SciPy baseline, "
                 f"not the engine: its ratio shows the machine's drift between the runs) and for "
                 f"rows under {NOISE_FLOOR:g} s (timer noise).")
    if d["only_reference"]:
        lines.append("Only in the reference: " + ", ".join(f"`{n}`" for n in d["only_reference"]) + ".")
    if d["only_current"]:
        lines.append("Only in this tree: " + ", ".join(f"`{n}`" for n in d["only_current"]) + ".")
    lines.append(f"Load average after each run: {d['load_average']}.")
    return lines + [""]
