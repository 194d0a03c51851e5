"""The latency section of ``gearsym bench`` (gearsym/numeric/bench/latency.py): its structure, from a
tiny run (no timing is asserted: timings are measurements, not tests)."""

from __future__ import annotations

import json

from gearsym.numeric.bench import latency


def test_latency_rows_structure():
    r = latency.run_latency(repeats=1, rows=("gearsym --help",), first_run=False)
    assert r["repeats"] == 1 and r["stack_import"] > 0
    (row,) = r["rows"]
    assert row["command"] == "gearsym --help" and row["target_ratio"] == 0.5
    assert row["first_run"] is None and row["first_run_ratio"] is None
    for k in ("warm", "cold"):
        assert row[k] > 0 and row[f"{k}_ratio"] == row[k] / r["stack_import"]
    md = "\n".join(latency.latency_markdown(r))
    assert "## Latency" in md and "| `gearsym --help` |" in md and "≤ 0.5x" in md


def test_the_three_rows_of_the_issue():
    assert [name for name, _, _ in latency.ROWS] == [
        "gearsym --help", "gearsym orbit --f-av 0.1",
        "gearsym orbit --config gearsym/examples/bearing_clearance.toml"]
    assert [t for _, _, t in latency.ROWS] == [0.5, 2.0, 2.5]
    assert latency.BEARING_FILE.is_file()


def test_bench_rows_latency_reports_the_section(monkeypatch, capsys):
    fake = {"stack_import": 1.0, "repeats": 3,
            "rows": [{"command": "gearsym --help", "warm": 0.3, "cold": 0.3, "first_run": 0.4,
                      "warm_ratio": 0.3, "cold_ratio": 0.3, "first_run_ratio": 0.4,
                      "target_ratio": 0.5}]}
    monkeypatch.setattr(latency, "run_latency", lambda **kw: fake)
    from gearsym.cli import main

    assert main(["bench", "--rows", "latency", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["latency"] == fake and out["workloads"] == []
    assert main(["bench", "--rows", "latency"]) == 0
    assert "| `gearsym --help` | 0.30 s (0.30x) |" in capsys.readouterr().out
