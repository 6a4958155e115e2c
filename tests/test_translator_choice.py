"""The translator choice (issue 23): ``translator="own" | "spot"`` reaches every task translation
(LtlEnv and gymnasium.make, TeamEnv, planners.plan, plan_team, OnlinePlanner, the planner agents,
``ltl-envs translate --backend`` and ``ltl-envs plan --translator``), envs built with either
backend pass Gymnasium's ``check_env`` and our determinism check, and a missing extra is the same
one-line error naming ``ltl-envs[spot]`` through every entry point. Language parity of the two
backends on the whole corpus is in ``tests/logic/test_spot_oracle.py``
(``test_corpus_equivalent_to_the_formula``, Spot's own ``are_equivalent``); here each env's
automaton is also compared with the other backend's on lasso words by our evaluator."""

from __future__ import annotations

import importlib
import importlib.util
import random
import sys

import gymnasium
import networkx as nx
import pytest
from gymnasium.utils.env_checker import check_env

import ltl_envs  # noqa: F401
from ltl_envs.cli import main as cli_main
from ltl_envs.envs.checks import check_determinism
from ltl_envs.envs.ltl_env import LtlEnv
from ltl_envs.errors import MissingDependencyError, ParameterError
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.hoa import from_hoa
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate

HAS_SPOT = importlib.util.find_spec("spot") is not None
needs_spot = pytest.mark.skipif(not HAS_SPOT, reason="spottl not installed (dev extra)")
ENV_IDS = ["ltl_envs/Grid-v0", "ltl_envs/OfficeDeliver-v0", "ltl_envs/PickDrop-v0"]


def _line_fts():
    g = nx.DiGraph()
    g.add_weighted_edges_from([("base", "a", 1), ("a", "base", 1), ("a", "b", 2), ("b", "base", 2),
                               ("base", "base", 0.5), ("b", "b", 1)])
    g.nodes["a"]["label"] = {"a"}
    g.nodes["b"]["label"] = {"b"}
    return g


def _same_language_on_lassos(a, b, formula, n=300):
    f = parse(formula) if isinstance(formula, str) else formula
    props = sorted(f.props)
    rng = random.Random(str(f))
    for _ in range(n):
        prefix = [{p for p in props if rng.random() < 0.4} for _ in range(rng.randint(0, 3))]
        cycle = [{p for p in props if rng.random() < 0.4} for _ in range(rng.randint(1, 3))]
        truth = evaluate(f, prefix, cycle)
        assert a.accepts(prefix, cycle) == truth == b.accepts(prefix, cycle), (str(f), prefix, cycle)


# ---- arguments -----------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", ["ltl2ba", "", None, 1])
def test_a_bad_translator_is_a_parameter_error_everywhere(bad):
    from planners import OnlinePlanner, plan
    from planners.team import plan_team

    with pytest.raises(ParameterError, match="translator must be one of 'own', 'spot'"):
        LtlEnv("grid", translator=bad)
    with pytest.raises(ParameterError, match="translator must be one of 'own', 'spot'"):
        plan(_line_fts(), "GF b", initial="base", translator=bad)
    with pytest.raises(ParameterError, match="translator must be one of 'own', 'spot'"):
        plan_team({1: _line_fts()}, {1: "GF b"}, initial={1: "base"}, translator=bad)
    with pytest.raises(ParameterError, match="translator must be one of 'own', 'spot'"):
        OnlinePlanner(_line_fts(), "GF b", "base", translator=bad)
    from ltl_envs.multiagent import team_grid_v0

    with pytest.raises(ParameterError, match="translator must be one of 'own', 'spot'"):
        team_grid_v0.parallel_env(translator=bad)


def test_default_is_own():
    env = LtlEnv("grid")
    assert env.translator == "own" and env.buchi is translate(parse(env.buchi.formula))
    env.close()


# ---- the missing extra, through every entry point ------------------------------------------------

def _assert_names_the_extra(err):
    msg = str(err.value)
    assert "\n" not in msg and 'pip install "ltl-envs[spot]"' in msg, msg


def test_missing_spot_is_one_line_through_every_entry_point(monkeypatch, capsys):
    from planners import OnlinePlanner, plan
    from planners.team import plan_team
    from ltl_envs.logic.translate import cache_clear

    cache_clear()
    monkeypatch.setitem(sys.modules, "spot", None)  # import spot -> ImportError
    task = "G F missing_extra_a"
    with pytest.raises(MissingDependencyError) as err:
        translate(task, backend="spot")
    _assert_names_the_extra(err)
    with pytest.raises(MissingDependencyError) as err:
        LtlEnv("grid", task="G F p0 & G F p1", translator="spot")
    _assert_names_the_extra(err)
    with pytest.raises(MissingDependencyError) as err:
        gymnasium.make("ltl_envs/Grid-v0", translator="spot")
    _assert_names_the_extra(err)
    with pytest.raises(MissingDependencyError) as err:
        plan(_line_fts(), "GF b & F a", initial="base", translator="spot")
    _assert_names_the_extra(err)
    with pytest.raises(MissingDependencyError) as err:
        plan_team({1: _line_fts()}, {1: "GF a & F b"}, initial={1: "base"}, translator="spot")
    _assert_names_the_extra(err)
    with pytest.raises(MissingDependencyError) as err:
        OnlinePlanner(_line_fts(), "G F a & G F b", "base", translator="spot")
    _assert_names_the_extra(err)
    from ltl_envs.multiagent import team_grid_v0

    with pytest.raises(MissingDependencyError) as err:
        team_grid_v0.parallel_env(translator="spot")
    _assert_names_the_extra(err)
    capsys.readouterr()
    assert cli_main(["translate", "--backend", "spot", "F G missing_extra_b"]) == 1
    err_lines = capsys.readouterr().err.strip().splitlines()
    assert len(err_lines) == 1 and "MissingDependencyError" in err_lines[0] and "ltl-envs[spot]" in err_lines[0]
    # the own backend needs nothing
    assert translate("F G missing_extra_b").n_states == 2


def test_cli_backend_flag_usage(capsys):
    assert cli_main(["translate", "--backend", "ltl2ba", "F a"]) == 2
    assert "--backend" in capsys.readouterr().err
    assert cli_main(["translate", "--backend", "own", "--format", "hoa", "F a & G b"]) == 0
    out = capsys.readouterr().out
    assert from_hoa(out).n_states == translate("F a & G b").n_states


# ---- both backends -------------------------------------------------------------------------------

@needs_spot
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_envs_with_either_backend_pass_the_checkers(env_id):
    autos = {}
    for backend in ("own", "spot"):
        env = gymnasium.make(env_id, translator=backend)
        assert env.spec.kwargs["translator"] == backend  # recorded, so make(env.spec) rebuilds it
        u = env.unwrapped
        assert u.translator == backend and u.buchi is translate(parse(u.buchi.formula), backend=backend)
        check_env(u, skip_render_check=True)
        check_determinism(env, steps=60)
        autos[backend] = u.buchi
        again = gymnasium.make(env.spec)
        assert again.unwrapped.translator == backend
        again.close()
        env.close()
    _same_language_on_lassos(autos["own"], autos["spot"], autos["own"].formula)


@needs_spot
def test_team_env_with_spot_passes_the_parallel_checkers():
    from pettingzoo.test import parallel_api_test

    from ltl_envs.multiagent import team_grid_v0
    from ltl_envs.multiagent.checks import check_parallel_determinism

    own, spot = team_grid_v0.parallel_env(), team_grid_v0.parallel_env(translator="spot")
    assert spot.translator == "spot"
    parallel_api_test(spot, num_cycles=20)
    check_parallel_determinism(lambda: team_grid_v0.parallel_env(translator="spot"), steps=40)
    for m_own, m_spot in zip(own._monitors, spot._monitors):
        _same_language_on_lassos(m_own.buchi, m_spot.buchi, m_own.buchi.formula, n=100)


@needs_spot
@pytest.mark.parametrize("task,kw", [("GF b & GF a", {}), ("F a & G !b", {"alpha": 1.0}),
                                     (None, {"hard": "G !b", "soft": "GF a"})])
def test_plans_are_equally_optimal_with_either_backend(task, kw):
    """The optimum (Alg. 1, relaxed Alg. 8, hard/soft) does not depend on the automaton used."""
    from planners import plan

    p_own = plan(_line_fts(), task, initial="base", **kw)
    p_spot = plan(_line_fts(), task, initial="base", translator="spot", **kw)
    assert p_own.stats["translator"] == "own" and p_spot.stats["translator"] == "spot"
    assert p_spot.cost == pytest.approx(p_own.cost)


@needs_spot
def test_team_and_online_planners_use_the_translator(monkeypatch):
    from planners import OnlinePlanner
    from planners.team import plan_team
    T = importlib.import_module("ltl_envs.logic.translate")
    seen = []
    real = T.translate

    def spy(f, **kw):
        seen.append(kw.get("backend", "own"))
        return real(f, **kw)

    monkeypatch.setattr(T, "translate", spy)
    tp_own = plan_team({1: _line_fts()}, {1: "GF a & GF b"}, initial={1: "base"})
    tp = plan_team({1: _line_fts()}, {1: "GF a & GF b"}, initial={1: "base"}, translator="spot")
    assert tp.stats["translator"] == "spot" and tp.agents[1].cost == pytest.approx(tp_own.agents[1].cost)
    op = OnlinePlanner(_line_fts(), "G F a & G F b", "base", translator="spot")
    assert op.plan.cost == pytest.approx(OnlinePlanner(_line_fts(), "G F a & G F b", "base").plan.cost)
    assert seen.count("spot") >= 2 and "own" in seen


@needs_spot
def test_planner_agent_plans_with_the_envs_translator(monkeypatch):
    from planners.agents import PlannerAgent
    from planners.scenario_fts import plan_or_relax as real

    seen = []

    def spy(*a, **kw):
        seen.append(kw.get("translator"))
        return real(*a, **kw)

    monkeypatch.setattr("planners.agents.single.plan_or_relax", spy)
    env = gymnasium.make("ltl_envs/OfficeDeliver-v0", translator="spot")
    agent = PlannerAgent(env)
    obs, info = env.reset(seed=0)
    agent.reset(obs, info)
    assert seen == ["spot"] and agent.plan_regions[0] == "r1"
    env.close()


@needs_spot
def test_cli_backend_spot_prints_spots_automaton(capsys):
    f = "G F a & G F b & G !c"
    assert cli_main(["translate", "--backend", "spot", "--format", "hoa", "--stats", f]) == 0
    cap = capsys.readouterr()
    b = from_hoa(cap.out)
    assert b.n_states == translate(f, backend="spot").n_states
    assert cap.err.startswith(f"states {b.n_states} ")
    _same_language_on_lassos(b, translate(f), f)


@needs_spot
def test_plan_command_translator_flag(capsys):
    from planners.cli import plan_command

    def cost_lines(argv):
        assert plan_command(argv) == 0
        return [ln for ln in capsys.readouterr().out.splitlines() if ln.lstrip().startswith(("prefix", "suffix", "cost"))]

    own = cost_lines(["--scenario", "OfficeDeliver"])
    assert own and cost_lines(["--scenario", "OfficeDeliver", "--translator", "spot"]) == own
    with pytest.raises(SystemExit):
        plan_command(["--scenario", "OfficeDeliver", "--translator", "ltl2ba"])


def test_sweep_exports_have_a_translator_column(tmp_path):
    import json

    from benchmarks.sweep.store import Store

    with Store(tmp_path / "s.sqlite") as st:
        for key, kwargs in (("a", {}), ("b", {"translator": "spot"})):
            params = json.dumps({"env": {"id": "ltl_envs/Grid-v0", "kwargs": kwargs}, "agent": {"name": "random"},
                                 "seed": 0, "episodes": 1})
            st.write(key, spec="t", params=params, outcome={"status": "done", "metrics": {"return": 0.0}})
        cols, rows = st.table()
    col = cols.index("translator")
    assert cols[col - 1] == "env_kwargs" and {r[0]: r[col] for r in rows} == {"a": "own", "b": "spot"}
