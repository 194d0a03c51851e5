"""`gearsym bench --quick --json`: the schema, and its cross-checks against SciPy and mpmath.

Timings are not asserted (speed is measured by the benchmark, not by tests); the accuracy checks
that the benchmark makes on the way are.
"""

import json

from gearsym.cli import main


def test_bench_quick_json(capsys, tmp_path):
    code = main(["bench", "--quick", "--json", "--no-dask", "--write-report", str(tmp_path / "b.md")])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert {"machine", "workloads"} <= set(out)
    names = {w["name"] for w in out["workloads"]}
    assert {"baseline", "agreement", "accuracy"} <= names
    assert any(n.startswith("bifurcation-") for n in names) and any(n.startswith("lyapunov-") for n in names)
    assert any(n.startswith("map2d-") for n in names)
    for w in out["workloads"]:
        assert {"name", "seconds", "peak_mib", "baseline_seconds", "speedup", "max_abs_diff"} <= set(w)
    by = {w["name"]: w for w in out["workloads"]}
    assert by["agreement"]["max_abs_diff"] <= 1e-8      # same Poincaré points as the SciPy baseline
    assert by["accuracy"]["max_abs_diff"] <= 1e-9       # and as the 40-digit mpmath reference
    # the library peer's rows: measured with the peers extra, "not installed" without it
    for name in ("peer-diffrax-100", "peer-diffrax-events-100"):
        w = by[name]
        assert "compile_seconds" in w
        if out["machine"]["diffrax"] == "not installed":
            assert w["check"] == "not installed" and w["seconds"] is None
        else:
            assert w["seconds"] > 0 and w["compile_seconds"] > 0
            assert w["max_abs_diff"] <= 1e-4       # Dopri8 at rtol 1e-10 vs mpmath
    from gearsym.numeric.bench import bearing_model

    if bearing_model() is not None:  # the n-D rows: 6 exponents summing to the Liouville rate
        assert any(n.startswith("bearing-bifurcation-") for n in names)
        bl = next(w for n, w in by.items() if n.startswith("bearing-lyapunov-"))
        assert bl["max_abs_diff"] <= 1e-9
        for n in ("bearing-accuracy", "bearing-multipliers"):  # measured, or skipped with a note
            assert n in by or any(x.startswith(f"{n} skipped") for x in out["notes"])
        ns = by["bearing-ns-curve"]  # every point's complex pair on the unit circle, range reached
        assert ns["max_abs_diff"] <= 1e-8 and ns["met"] is True and "status ok" in ns["notes"]
    kp = by["kernel-per-period"]["profile"]
    assert kp["substeps"] == 36 and kp["crossings_per_period"] > 0
    # the per-phase split from the counters: every period has the tables' 36 sub-steps, each on
    # one of the three paths (no timing asserted)
    for name, M in (("kernel-per-period", 36), ("bearing-kernel-per-period", None)):
        if name not in by:
            continue
        q = by[name]["profile"]
        q = q.get("phases", q)
        cpp = q["counts_per_period"]
        assert cpp["steps"] == (M or by[name]["profile"]["substeps"])
        assert abs(cpp["steps"] - cpp["steps_fast"] - cpp["steps_poly"] - cpp["steps_cross"]) < 1e-9
        assert set(q["unit_ns"]) == {"steps", "bound_tests", "newton_iterations", "crossings"}
        # both kernels' sub-step cost from a run that crosses nothing, not from the fit
        assert q["step_from"] == "the no-impact load"
    text = (tmp_path / "b.md").read_text()
    assert "| workload |" in text and out["machine"]["cpu_model"] in text


def test_bench_rows_table_build(capsys):
    """``--rows table-build``: the paper's and the bearing model's rows, each checked by
    Liouville's formula on its last table (no timing is asserted)."""
    from gearsym.cli import main

    assert main(["bench", "--rows", "table-build", "--json"]) == 0
    rows = {w["name"]: w for w in json.loads(capsys.readouterr().out)["workloads"]}
    assert sorted(rows) == ["bearing-table-build", "table-build"]
    for w in rows.values():
        assert w["seconds"] > 0 and w["max_abs_diff"] < 1e-13
        assert w["target_seconds"] == {"table-build": 0.002, "bearing-table-build": 0.030}[w["name"]]
