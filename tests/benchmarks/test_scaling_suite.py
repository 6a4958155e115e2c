"""``python -m benchmarks scaling``: the Table 2.1 mode and ``--states`` rows with ``--json`` (issue 22)."""

from __future__ import annotations

import json

import pytest

from benchmarks.suites import scaling


def test_states_rows_reach_the_target_and_carry_the_json_fields(tmp_path, capsys):
    out = tmp_path / "rows.json"
    assert scaling.main(["--states", "2e3", "5e3", "--in-process", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert [r["target"] for r in rows] == [2e3, 5e3]
    for r in rows:
        assert {"states", "edges", "seconds", "peak_rss_mb", "cost"} <= set(r)
        assert r["states"] >= r["target"] and r["states"] == r["n"] ** 2 * r["q"]
        assert (r["n"] - 1) ** 2 * r["q"] < r["target"]  # the least grid that reaches it
        assert r["edges"] > 0 and r["seconds"] > 0 and r["peak_rss_mb"] > 0 and r["cost"] > 0
        assert 40 < r["array_bytes_per_state"] < 60
    text = capsys.readouterr().out
    assert "RSS B/state" in text and "arrays B/state" in text


def test_table_mode_plans_the_csr_grid_as_plan_does(tmp_path):
    from ltl_envs.logic.translate import translate
    from planners import compile_fts, grid_fts, label_cells, plan

    out = tmp_path / "rows.json"
    assert scaling.main(["--n", "6", "--repeat", "1", "--in-process", "--json", str(out)]) == 0
    (row,) = json.loads(out.read_text())
    g = label_cells(grid_fts(6, seed=2014), scaling.task_cells(6))
    ref = plan(compile_fts(g, initial=(0, 0)), translate(scaling.TASK), gamma=scaling.GAMMA)
    assert row["cost"] == ref.cost and row["states"] == 36 * row["q"]


@pytest.mark.parametrize("bad", ["0", "x", "nan"])
def test_states_must_be_a_positive_number(bad):
    with pytest.raises(SystemExit):
        scaling.main(["--states", bad])
