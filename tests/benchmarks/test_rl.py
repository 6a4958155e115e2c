"""The CI smoke run of ``python -m benchmarks rl`` (tiny budget): CSV, curves, planner reference."""

from __future__ import annotations

import csv
import re

import gymnasium
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.suites import rl
from planners.agents import PlannerAgent

STEPS = 200


def _planner_visits(seed: int) -> tuple[int, bool]:
    env = gymnasium.make("ltl_envs/Grid-v0", max_episode_steps=STEPS)
    obs, info = env.reset(seed=seed)
    agent = PlannerAgent(env)
    agent.reset(obs, info)
    visits = 0
    while True:
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        visits += bool(info["accepting"])
        if terminated or truncated:
            break
    env.close()
    return visits, bool(info["violation"])


def test_smoke_run_writes_csv_and_curves(tmp_path, capsys):
    code = rl.main(["--ids", "Grid", "--budget", "256", "--n-steps", "64", "--batch-size", "64",
                    "--eval-every", "128", "--eval-episodes", "2", "--eval-seed", "5",
                    "--max-episode-steps", str(STEPS), "--out", str(tmp_path)])
    assert code == 0
    with open(tmp_path / "rl.csv") as fh:
        rows = list(csv.DictReader(fh))
    methods = [r["method"] for r in rows]
    assert methods.count("planner") == 1
    for m in rl.METHODS:  # evaluations at 0, 128 and 256 steps
        assert sorted(int(r["timesteps"]) for r in rows if r["method"] == m) == [0, 128, 256]
    for r in rows:
        assert 0.0 <= float(r["success_rate"]) <= 1.0 and int(r["episodes"]) == 2
    # the planner's reference line is what the planner agent does on the same seeds
    ref = [_planner_visits(s) for s in (5, 6)]
    planner = next(r for r in rows if r["method"] == "planner")
    assert float(planner["accepting_visits"]) == sum(v for v, _ in ref) / 2
    assert float(planner["success_rate"]) == sum(v >= 1 and not bad for v, bad in ref) / 2
    png = (tmp_path / "rl_Grid.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    out = capsys.readouterr().out
    assert "suite rl" in out and "planner" in out


def test_from_csv_merges_runs(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    header = ",".join(rl._COLUMNS)
    a.write_text(header + "\nGrid,planner,-,0,0.5,2,1.0,30.0,4.0,1.0,20.0,0.0,-\n"
                 "Grid,raw,0,0,1.0,2,0.0,nan,nan,0.0,0.0,0.0,deterministic\n"
                 "Grid,raw,0,100,2.0,2,0.5,80.0,9.0,0.5,3.0,0.0,deterministic\n")
    b.write_text(header + "\nGrid,product,0,0,1.0,2,0.0,nan,nan,0.0,0.0,0.0,deterministic\n"
                 "Grid,product,0,100,2.0,2,1.0,40.0,5.0,1.0,9.0,0.0,deterministic\n"
                 "Grid,product,0,200,3.0,2,0.5,45.0,5.5,1.0,8.0,0.0,deterministic\n"
                 "Grid,product,0,200,3.0,2,0.0,nan,nan,0.0,0.0,0.0,stochastic\n")
    assert rl.main(["--from-csv", str(a), str(b), "--out", str(tmp_path), "--csv", str(tmp_path / "all.csv")]) == 0
    lines = (tmp_path / "all.csv").read_text().splitlines()
    assert len(lines) == 1 + 7
    out = capsys.readouterr().out
    product = next(line for line in out.splitlines() if " product " in line and " deter " in line).split()
    # final deterministic evaluation at 200 steps: success 0.5; best 1.0, first reached 0.9 at step 100
    assert product[4] == "200" and float(product[5]) == 0.5 and float(product[9]) == 1.0 and product[10] == "100"
    stoch = next(line for line in out.splitlines() if " product " in line and " stoch " in line).split()
    assert float(stoch[5]) == 0.0 and stoch[10] == "-"
    assert (tmp_path / "rl_Grid.png").exists()


def test_stop_success_ends_a_run_and_partial_csv_keeps_rows(tmp_path):
    code = rl.main(["--ids", "Grid", "--methods", "ldba", "--budget", "512", "--n-steps", "64", "--batch-size", "64",
                    "--eval-every", "128", "--eval-episodes", "1", "--max-episode-steps", "40",
                    "--stop-success", "0", "--out", str(tmp_path)])
    assert code == 0
    with open(tmp_path / "rl.csv") as fh:
        rows = list(csv.DictReader(fh))
    # success >= 0 always holds: the run stops at its first evaluation during training
    assert [int(r["timesteps"]) for r in rows if r["method"] == "ldba"] == [0, 128]
    with open(tmp_path / "rl.partial.csv") as fh:
        partial = list(csv.DictReader(fh))
    assert [(r["method"], r["timesteps"]) for r in partial] == [(r["method"], r["timesteps"]) for r in rows]


@pytest.mark.parametrize("method", ["automaton", "product", "product_value"])
def test_shaping_scale_multiplies_the_potential(method):
    from benchmarks.suites.rl import make_env

    phis = []
    for scale in (1.0, 50.0):
        env = make_env("OfficeDeliver", method, gamma=0.999, scale=scale)
        _, info = env.reset(seed=3)
        phis.append(info["potential"])
        env.close()
    assert phis[0] != 0 and phis[1] == pytest.approx(50.0 * phis[0])


def test_runs_of_one_method_with_other_discounts_or_scales_are_not_averaged(tmp_path, capsys):
    path = tmp_path / "a.csv"
    rows = ["OfficeDeliver,planner,-,0,0.5,2,1.0,217.0,15.0,1.0,20.0,0.0,-,-,-,-",
            "OfficeDeliver,product,0,100,2.0,2,1.0,300.0,20.0,1.0,9.0,0.0,stochastic,0.9999,0.9999,50.0",
            "OfficeDeliver,product,0,100,2.0,2,0.0,nan,nan,0.0,0.0,0.0,stochastic,0.999,0.999,1.0"]
    path.write_text(",".join(rl._COLUMNS) + "\n" + "\n".join(rows) + "\n")
    assert rl.main(["--from-csv", str(path), "--out", str(tmp_path), "--csv", str(tmp_path / "all.csv")]) == 0
    out = capsys.readouterr().out
    big = next(line for line in out.splitlines() if "γ=0.9999 ×50.0" in line).split()
    small = next(line for line in out.splitlines() if "γ=0.999 " in line).split()
    # after the eval mode: seeds, steps, success
    assert float(big[big.index("stoch") + 3]) == 1.0 and float(small[small.index("stoch") + 3]) == 0.0
    assert "shaping_scale" in (tmp_path / "all.csv").read_text().splitlines()[0]


@pytest.mark.parametrize("argv,what", [(["--shaping-scale", "0"], "shaping-scale"),
                                       (["--shaping-scale", "nan"], "shaping-scale"),
                                       (["--gamma", "1.5"], "gamma"),
                                       (["--methods", "raw", "product_value", "--shaping-gamma", "1"], "product_value")])
def test_bad_discount_or_scale_is_refused_before_any_training(tmp_path, argv, what):
    from ltl_envs.errors import ParameterError

    with pytest.raises(ParameterError, match=what):
        rl.main(["--ids", "Grid", "--budget", "64", "--out", str(tmp_path)] + argv)
    assert not (tmp_path / "rl.partial.csv").exists()


def test_full_id_names_its_figure_and_csv_from_a_sanitised_id(tmp_path):
    """``--ids ltl_envs/Grid-v0`` (the documented full id) trains and writes ``rl_<stem>.png`` in --out,
    not ``rl_ltl_envs/Grid-v0.png`` (which crashed after training)."""
    code = rl.main(["--ids", "ltl_envs/Grid-v0", "--methods", "raw", "--budget", "64", "--n-steps", "32",
                    "--batch-size", "32", "--eval-every", "64", "--eval-episodes", "1", "--max-episode-steps", "20",
                    "--n-envs", "1", "--out", str(tmp_path)])
    assert code == 0
    pngs = [p.name for p in tmp_path.iterdir() if p.suffix == ".png"]
    assert len(pngs) == 1 and pngs[0].startswith("rl_ltl_envs_Grid-v0-") and "/" not in pngs[0]
    assert not (tmp_path / "rl_ltl_envs").exists()
    with open(tmp_path / "rl.csv") as fh:
        assert {r["env_id"] for r in csv.DictReader(fh)} == {"ltl_envs/Grid-v0"}


@pytest.mark.parametrize("argv,what", [(["--ids", "Gird"], "did you mean 'Grid'"),
                                       (["--ids", "ltl_envs/Nope-v0"], "not a registered ltl_envs id"),
                                       (["--threads", "0"], "--threads must be >= 1"),
                                       (["--n-envs", "0"], "--n-envs must be >= 1"),
                                       (["--lr", "nan"], "--lr must be a finite number > 0"),
                                       (["--lr", "inf"], "--lr must be a finite number > 0"),
                                       (["--lr", "-0.1"], "--lr must be a finite number > 0"),
                                       (["--budget", "0"], "--budget must be >= 1"),
                                       (["--seeds", "1", "1"], "seed twice")])
def test_every_flag_is_checked_before_any_training(tmp_path, argv, what, monkeypatch):
    from ltl_envs.errors import LtlEnvsError

    monkeypatch.setattr(rl, "_train", lambda *a, **k: pytest.fail("trained"))
    monkeypatch.setattr(rl, "evaluate", lambda *a, **k: pytest.fail("evaluated"))
    with pytest.raises(LtlEnvsError, match=re.escape(what)):
        rl.main(["--ids", "Grid", "--budget", "64", "--out", str(tmp_path / "out")] + argv)
    assert not (tmp_path / "out").exists()


def test_from_csv_with_wrong_columns_names_the_missing_ones(tmp_path):
    from ltl_envs.errors import ParameterError

    bad = tmp_path / "bad.csv"
    bad.write_text("env_id,method,seed\nGrid,raw,0\n")
    with pytest.raises(ParameterError, match="lacks the column.s. timesteps, wall_s, episodes"):
        rl.main(["--from-csv", str(bad), "--out", str(tmp_path)])
    with pytest.raises(ParameterError, match="is the same file as --from-csv"):
        rl.main(["--from-csv", str(bad), "--csv", str(bad), "--out", str(tmp_path)])
    assert bad.read_text() == "env_id,method,seed\nGrid,raw,0\n"


def test_vector_flag_trains_over_a_vector_env_through_sb3vecenv(tmp_path, capsys):
    """``--vector 2``: raw takes the id's batched vector_entry_point env when it has one (else sync, as the
    progress bar says), automaton's shaping wrapper needs per-env wrappers and so a SyncVectorEnv."""
    code = rl.main(["--ids", "Grid", "--methods", "raw", "automaton", "--vector", "2", "--budget", "128",
                    "--n-steps", "32", "--batch-size", "64", "--eval-every", "128", "--eval-episodes", "1",
                    "--max-episode-steps", "40", "--out", str(tmp_path)])
    assert code == 0
    with open(tmp_path / "rl.csv") as fh:
        rows = list(csv.DictReader(fh))
    for m in ("raw", "automaton"):
        assert sorted(int(r["timesteps"]) for r in rows if r["method"] == m) == [0, 128]
    captured = capsys.readouterr()
    batched = gymnasium.spec("ltl_envs/Grid-v0").vector_entry_point is not None
    assert f"Grid raw s0 (2 {'vector_entry_point' if batched else 'sync'})" in captured.err
    assert "Grid automaton s0 (2 sync)" in captured.err
    assert "2 envs (auto vector env)" in captured.out


@pytest.mark.parametrize("argv, what", [
    (["--vector", "0"], "--vector must be >= 1"),
    (["--vectorization", "sync"], "needs --vector"),
    (["--vector", "2", "--vectorization", "vector_entry_point", "--methods", "automaton"], "per-env wrapper|no vector_entry_point"),
])
def test_vector_flags_are_checked_before_any_training(tmp_path, argv, what):
    from ltl_envs.errors import ParameterError

    with pytest.raises(ParameterError, match=what):
        rl.main(["--ids", "Grid", "--budget", "64", "--out", str(tmp_path)] + argv)
