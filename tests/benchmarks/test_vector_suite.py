"""The CI smoke run of ``python -m benchmarks vector --quick``: rows, CSV, JSON and the figure."""

from __future__ import annotations

import csv
import json

import gymnasium

from benchmarks.suites import vector


def test_quick_run_writes_rows_csv_json_and_figure(tmp_path, capsys):
    out = tmp_path / "out"
    code = vector.main(["--quick", "--ids", "Grid", "--quiet", "--csv", str(tmp_path / "v.csv"),
                        "--json", str(tmp_path / "v.json"), "--out", str(out)])
    assert code == 0
    rows = json.loads((tmp_path / "v.json").read_text())["rows"]
    assert [(r["id"], r["n"]) for r in rows] == [("Grid", 1), ("Grid", 4), (vector.ZONES_ROW[0], 1),
                                                 (vector.ZONES_ROW[0], 4)]
    assert all(r["batched_kernel"] for r in rows)  # Grid and Zones with a task sampler: the batched kernel
    zones = rows[2:]
    rows = rows[:2]
    for r in zones:
        assert all(isinstance(r[m], float) and r[m] > 0 for m in ("single", "sync", "batched")), r
    batched = gymnasium.spec("ltl_envs/Grid-v0").vector_entry_point is not None
    for r in rows:
        for method in ("single", "sync", "async", "pymunk") + (("batched",) if batched else ()):
            assert isinstance(r[method], float) and r[method] > 0, (method, r)
        assert batched or r["batched"] == "n/a"
    assert rows[0]["single"] == rows[1]["single"]  # the single env is measured once per id
    with open(tmp_path / "v.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 4
    assert (out / "vector.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = capsys.readouterr().out
    assert "suite vector" in text and "batched x single" in text


def test_caps_are_shown_in_the_table(tmp_path):
    code = vector.main(["--quick", "--ids", "Grid", "--no-zones", "--quiet", "--async-max", "1", "--json", str(tmp_path / "v.json"),
                        "--out", str(tmp_path)])
    assert code == 0
    rows = json.loads((tmp_path / "v.json").read_text())["rows"]
    assert len(rows) == 2 and isinstance(rows[0]["async"], float) and rows[1]["async"] == "capped"
