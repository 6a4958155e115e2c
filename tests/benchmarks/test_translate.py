"""``python -m benchmarks translate --ldba``: the LDBA column on a hand-worked corpus."""

from __future__ import annotations

from benchmarks.suites import translate as suite


def _corpus(tmp_path):
    path = tmp_path / "mini.tsv"
    path.write_text("id\tfamily\tformula\tltl2ba_states\tltl2ba_transitions\n"
                    "1\tt\tF G a\t2\t3\n"
                    "2\tt\ta U b\t2\t3\n")
    return path


def test_ldba_column_is_opt_in_and_counts_states(tmp_path, capsys):
    corpus = _corpus(tmp_path)
    assert suite.main(["--corpus", str(corpus), "--repeat", "1"]) == 0
    assert "ldba" not in capsys.readouterr().out
    assert suite.main(["--corpus", str(corpus), "--repeat", "1", "--ldba", "--csv", str(tmp_path / "t.csv")]) == 0
    out = capsys.readouterr().out
    assert "ldba st" in out and "over budget: none" in out
    row = next(line.split() for line in out.splitlines() if line.split()[:2] == ["1", "t"])
    # F G a (q0 -true-> q0, q0 -a-> q1, q1 -a-> q1, F = {q1}): subset states {q0}, {q0,q1}; the jump
    # target ({q1}, ∅) and its breakpoint ({q1}, ∅)! on a: 4 states, one jump candidate
    assert row[7:9] == ["4", "1"]
    header = (tmp_path / "t.csv").read_text().splitlines()[0]
    assert "ldba st" in header and "jumps" in header


def test_vs_spot_without_spottl_is_one_line(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "spot", None)  # import spot -> ImportError
    assert suite.main(["--corpus", str(_corpus(tmp_path)), "--repeat", "1", "--vs", "spot"]) == 1
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and 'pip install "ltl-envs[spot]"' in out[0]


def test_json_needs_vs_spot(tmp_path):
    import pytest

    with pytest.raises(SystemExit):
        suite.main(["--corpus", str(_corpus(tmp_path)), "--json", str(tmp_path / "x.json")])


def test_vs_spot_figures_match_each_translator(tmp_path, capsys):
    """Sizes and determinism in --vs spot's CSV and JSON are those of Spot's own automaton (counted by
    Spot) and of our translate; per-family totals add up the rows."""
    import csv
    import importlib.util
    import json

    import pytest

    if importlib.util.find_spec("spot") is None:
        pytest.skip("spottl not installed")
    from ltl_envs.logic import translate
    from ltl_envs.logic.spot_backend import spot_module

    spot = spot_module()

    path = tmp_path / "mini.tsv"
    path.write_text("id\tfamily\tformula\tltl2ba_states\tltl2ba_transitions\n"
                    "1\tx\tG F a & G F b & G !c\t4\t13\n"
                    "2\tx\tF G a\t2\t3\n"
                    "3\ty\ta U (b U c)\t3\t6\n")
    out_json, out_csv = tmp_path / "vs.json", tmp_path / "vs.csv"
    assert suite.main(["--corpus", str(path), "--repeat", "1", "--vs", "spot", "--json", str(out_json),
                       "--csv", str(out_csv)]) == 0
    text = capsys.readouterr().out
    assert "issue 23 targets" in text and "median time" in text
    data = json.loads(out_json.read_text())
    rows = {r["id"]: r for r in data["formulas"]}
    for fid, f in (("1", "G F a & G F b & G !c"), ("2", "F G a"), ("3", "a U (b U c)")):
        aut = spot.translate(f, "BA", "sbacc", "small", "high")
        assert rows[fid]["spot_states"] == aut.num_states()
        assert rows[fid]["spot_det"] == bool(spot.is_deterministic(aut))
        assert rows[fid]["own_states"] == translate(f).n_states
        assert rows[fid]["nd_states"] == translate(f, deterministic=False).n_states
        assert rows[fid]["own_det"] == translate(f).is_deterministic
        assert rows[fid]["own_ms"] > 0 and rows[fid]["spot_ms"] > 0
    fam = data["families"]
    assert fam["x"]["formulas"] == 2 and fam["all"]["formulas"] == 3
    assert fam["all"]["spot_states"] == sum(r["spot_states"] for r in rows.values())
    assert fam["x"]["own_states"] == rows["1"]["own_states"] + rows["2"]["own_states"]
    assert not rows["2"]["spot_det"]  # F G a has no deterministic Büchi automaton
    with open(out_csv, newline="") as fh:
        assert len(list(csv.DictReader(fh))) == 3
