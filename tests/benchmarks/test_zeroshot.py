"""``python -m benchmarks zeroshot`` (issue 19): the held-out files, their disjointness from the
training sampler, the row format, and a CI smoke run with a tiny budget."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from benchmarks.suites.zeroshot import ROW_KEYS, main, read_formulas, score_rows
from ltl_envs.errors import ParameterError
from ltl_envs.logic import parse, translate
from ltl_envs.scenarios.zones import COLOURS

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "zeroshot"
FILES = ("finite.txt", "infinite.txt")


@pytest.mark.parametrize("name", FILES)
def test_heldout_files_parse_translate_and_use_only_the_colours(name):
    formulas = read_formulas(DATA / name)
    assert len(formulas) >= 6 and len(set(formulas)) == len(formulas)
    classes = set()
    for f in formulas:
        formula = parse(f)
        assert formula.props <= set(COLOURS), f
        assert not translate(f).is_empty, f
        classes.add(formula.syntactic_class)
    if name == "finite.txt":
        assert classes == {"co-safety"}
    else:
        assert "co-safety" not in classes


def _reach_avoid_support(props, depths=(1, 2, 3), avoid_sizes=(0, 1, 2)) -> set[str]:
    """Every formula reach_avoid (one proposition to reach) can draw, enumerated by its own docstring's
    rule (R_i not R_{i-1}; A_i a subset of the others) and printed by its own ``_chain``."""
    from itertools import combinations

    from ltl_envs.tasks.samplers import _chain

    out: set[str] = set()

    def grow(steps, prev, left):
        if left == 0:
            out.add(_chain([([props[i] for i in a], [props[i] for i in r]) for a, r in steps]))
            return
        for r in range(len(props)):
            if r in prev:
                continue
            others = [i for i in range(len(props)) if i != r and i not in prev]
            for j in avoid_sizes:
                for a in combinations(others, j):
                    grow(steps + [(a, (r,))], (r,), left - 1)

    for d in depths:
        grow([], (), d)
    return out


def test_heldout_formulas_are_not_in_the_training_samplers_support():
    """The support of reach_avoid (depth 1-3) over the colours, enumerated (4,396 formulas); 20,000 draws
    all fall in it and cover most of it (so the enumeration is the sampler's support), and no held-out
    formula does (compared parsed)."""
    from ltl_envs.tasks import make_sampler

    support = _reach_avoid_support(COLOURS)
    sampler = make_sampler("reach_avoid", COLOURS, depth=(1, 3))
    rng = np.random.default_rng(0)
    drawn = {sampler(rng) for _ in range(20_000)}
    assert drawn <= support and len(drawn) > 0.6 * len(support)
    parsed = {parse(t) for t in support}
    for name in FILES:
        for f in read_formulas(DATA / name):
            assert parse(f) not in parsed, f


def test_read_formulas_skips_comments_and_refuses_empty_files(tmp_path):
    p = tmp_path / "f.txt"
    p.write_text("# a comment\nF blue  # trailing\n\n  G F green\n")
    assert read_formulas(p) == ["F blue", "G F green"]
    p.write_text("# nothing\n")
    with pytest.raises(ParameterError, match="no formula"):
        read_formulas(p)
    with pytest.raises(ParameterError, match="cannot read"):
        read_formulas(tmp_path / "missing.txt")


def _score(success, steps, visits, violation, cost):
    return {"is_success": success, "steps": steps, "first_accept_step": steps if visits else None,
            "accepting_visits": visits, "violation": violation, "task_cost_steps": cost}


def test_score_rows_by_hand():
    learner = [_score(True, 100, 1, False, 100.0), _score(False, 1000, 0, True, None)]
    planner = [_score(True, 50, 1, False, 50.0), _score(True, 80, 1, False, 80.0)]
    row = score_rows(3, "finite.txt", "F blue", learner, planner)
    assert tuple(row) == ROW_KEYS
    assert row["success_rate"] == 0.5 and row["steps_mean"] == 100 and row["violation_rate"] == 0.5
    assert row["visits_per_1000"] == pytest.approx(1000 * 1 / 1100)
    assert row["planner_success_rate"] == 1.0 and row["planner_cost"] == 65.0
    assert row["cost_ratio"] == 2.0  # over the episodes where both have a cost: 100 / 50


def test_zeroshot_smoke_run(tmp_path):
    heldout = tmp_path / "held.txt"
    heldout.write_text("# two formulas, in another order of propositions\nF (green && F blue)\nG F yellow && G F blue\n")
    out = tmp_path / "out"
    rc = main(["--env", "Zones", "--sampler", "reach_avoid", "--sampler-kwargs", '{"depth": [1, 2]}',
               "--budget", "128", "--seeds", "0", "--heldout", str(heldout), "--episodes", "1",
               "--json", str(tmp_path / "rows.json"), "--out", str(out), "--n-envs", "1", "--n-steps", "64",
               "--batch-size", "64", "--n-epochs", "1", "--log-every", "64", "--max-episode-steps", "150",
               "--features", "task_lidar", "--method", "product_value", "--shaping-gamma", "0.99"])
    assert rc == 0
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert [r["formula"] for r in rows] == ["F (green && F blue)", "G F yellow && G F blue"]
    for r in rows:
        assert tuple(r) == ROW_KEYS and r["seed"] == 0 and r["file"] == str(heldout) and r["episodes"] == 1
        assert 0 <= r["success_rate"] <= 1 and r["planner_success_rate"] is not None
    assert rows[1]["visits_per_1000"] is not None
    for name in ("zeroshot.csv", "zeroshot_curves.png", "zeroshot_success.png", "zeroshot_s0.log"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "zeroshot_s0.zip").exists()  # the model (--models defaults to --out)
    # the saved model evaluates again without training
    assert main(["--env", "Zones", "--sampler", "reach_avoid", "--seeds", "0", "--heldout", str(heldout),
                 "--episodes", "1", "--json", str(tmp_path / "again.json"), "--out", str(out), "--eval-only",
                 "--no-planner", "--max-episode-steps", "150", "--features", "task_lidar"]) == 0
    again = json.loads((tmp_path / "again.json").read_text())
    from benchmarks.suites.zeroshot import read_curve

    assert read_curve(out / "zeroshot_s0.log")[-1][0] == 128  # the curve of the eval-only figure
    assert [r["success_rate"] for r in again] == [r["success_rate"] for r in rows]


def test_zeroshot_planner_only_and_argument_errors(tmp_path, capsys):
    assert main(["--env", "Zones", "--sampler", "eventually", "--planner-only", "--episodes", "3",
                 "--json", str(tmp_path / "p.json"), "--out", str(tmp_path / "p")]) == 0
    (row,) = json.loads((tmp_path / "p.json").read_text())
    assert row["file"] == "eventually" and row["episodes"] == 3 and row["violation_rate"] == 0.0
    with pytest.raises(ParameterError, match="--heldout"):
        main(["--env", "Zones", "--sampler", "reach_avoid", "--json", str(tmp_path / "x.json")])
    from ltl_envs.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="reach_avoid"):
        main(["--env", "Zones", "--sampler", "reach_avoi", "--planner-only", "--json", str(tmp_path / "x.json")])
    with pytest.raises(ParameterError, match="--budget"):
        main(["--env", "Zones", "--sampler", "reach_avoid", "--budget", "0", "--planner-only",
              "--json", str(tmp_path / "x.json")])


def test_task_lidar_pools_the_lidar_by_the_reach_and_avoid_sets():
    import gymnasium

    from benchmarks.suites.zeroshot import task_lidar
    from ltl_envs.tasks import make_task_encoder

    env = task_lidar(gymnasium.make("ltl_envs/Zones-v0", task="!yellow U (blue && (!magenta U green))",
                                    task_obs="reach_avoid"))
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs) and obs["task_lidar"].shape == (4, 16)
    u = env.unwrapped
    props = list(u.propositions)
    lid = obs["lidar"]
    enc = make_task_encoder("reach_avoid", u.buchi, props, max_true=1)
    seq = enc.sequence(u.buchi.initial)
    for k in range(2):  # by hand: ray-wise minimum over the step's named propositions
        for j, names in enumerate((seq[k].reach, seq[k].avoid)):
            want = np.min([lid[props.index(p)] for p in names], axis=0) if names else np.ones(16)
            np.testing.assert_array_equal(obs["task_lidar"][2 * k + j], want)
    assert seq[0].reach == {"blue"} and seq[0].avoid == {"yellow"}
    with pytest.raises(ParameterError, match="reach_avoid"):
        task_lidar(gymnasium.make("ltl_envs/Zones-v0", task_obs="tokens"))
