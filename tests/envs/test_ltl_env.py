"""Tests of ltl_envs.envs.ltl_env: spaces, the trace letter, rewards, task overrides, rendering."""

from __future__ import annotations

import math
import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs.ltl_env import LtlEnv
from ltl_envs.errors import InvalidActionError, LtlEnvsError, ParameterError, UnknownPropositionError
from ltl_envs.scenarios import load_scenario
from ltl_envs.logic import translate


def _teleport(env: LtlEnv, region: str) -> None:
    x, y = env.scenario.workspace.center(region)
    env.sim.set_state(0, x, y)


def _still(env: LtlEnv):
    """A zero action of the env's action space (no motion, no discrete action)."""
    if isinstance(env.action_space, gymnasium.spaces.Dict):
        return {"move": np.zeros(2, dtype=np.float32), "action": 0}
    return np.zeros(2, dtype=np.float32)


def test_no_simulation_before_reset():
    env = LtlEnv("OfficeDeliver")
    assert env.sim is None
    assert "pymunk" not in {type(v).__module__.split(".")[0] for v in vars(env).values()}
    with pytest.raises(RuntimeError, match="reset"):
        env.step(_still(env))


def test_spaces_and_first_observation():
    env = LtlEnv("OfficeDeliver")
    sc = env.scenario
    obs, info = env.reset(seed=0)
    assert obs in env.observation_space
    assert env.observation_space["label"].n == len(sc.propositions)
    assert env.observation_space["automaton"].n == env.buchi.n_states
    # the start names region r1: a pose sampled with the robot's disk inside r1
    x, y = (float(v) for v in obs["state"][:2])
    assert 0.0 + 0.2 <= x <= 4.0 - 0.2 and 4.5 + 0.2 <= y <= 7.0 - 0.2
    on = {p for p, bit in zip(sc.propositions, obs["label"]) if bit}
    assert on == set(info["label"]) == {"r1"}
    assert tuple(np.flatnonzero(obs["automaton"])) == info["automaton_states"]
    assert env.action_space == gymnasium.spaces.Box(sc.robot.action_low, sc.robot.action_high, (2,), np.float32)


def test_observations_are_fresh_arrays():
    env = LtlEnv("OfficeDeliver")
    obs, _ = env.reset(seed=0)
    for v in obs.values():
        v[...] = 0
    obs2, *_ = env.step(_still(env))
    assert obs2["label"].any() and obs2["automaton"].any() and obs2["state"][0] != 0


def test_letter_follows_the_robot():
    env = LtlEnv("OfficeDeliver", task="G F r2")
    env.reset(seed=0)
    _teleport(env, "r5")
    obs, r, term, trunc, info = env.step(_still(env))
    assert info["label"] == frozenset({"r5", "rball"})
    assert env.monitor.states == frozenset(info["automaton_states"])


@pytest.mark.parametrize("task,region,reward,terminated,key", [
    ("F r2", "r2", 2.5, True, "satisfied"),
    ("G !r2", "r2", -3.0, True, "violation"),
    ("G F r2", "r2", 0.5, False, "accepting"),
    ("G F r2", "r3", 0.0, False, None),
], ids=["success", "violation", "accepting", "nothing"])
def test_reward_values(task, region, reward, terminated, key):
    env = LtlEnv("OfficeDeliver", task=task, success_reward=2.5, violation_reward=-3.0,
                 accept_reward=0.5, step_reward=-0.01)
    env.reset(seed=0)
    _teleport(env, region)
    _, r, term, trunc, info = env.step(_still(env))
    assert r == pytest.approx(reward - 0.01)
    assert term is terminated and trunc is False
    for k in ("satisfied", "violation", "accepting"):
        assert info[k] is (k == key) or (k == "accepting" and key == "satisfied" and info[k])


def test_rewards_can_be_assigned_after_construction():
    """The four rewards stay plain settable attributes (as before TaskProgress held them), checked finite."""
    env = LtlEnv("OfficeDeliver", task="G F r2")
    env.step_reward = -0.5
    env.accept_reward = 2.0
    assert (env.step_reward, env.accept_reward, env.violation_reward) == (-0.5, 2.0, -1.0)
    env.reset(seed=0)
    _teleport(env, "r2")
    _, r, *_ = env.step(_still(env))
    assert r == pytest.approx(2.0 - 0.5)
    with pytest.raises(ParameterError, match="success_reward"):
        env.success_reward = float("nan")
    assert env.success_reward == 1.0  # a refused value changes nothing


def test_accepting_visits_are_counted():
    env = LtlEnv("OfficeDeliver", task="G F r2")
    env.reset(seed=0)
    rewards = []
    for region in ("r2", "c2", "r2", "r2", "c1"):
        _teleport(env, region)
        _, r, term, _, info = env.step(_still(env))
        rewards.append(r)
        assert not term
    assert rewards == [1.0, 0.0, 1.0, 1.0, 0.0]
    assert info["accepting_visits"] == 3
    assert env.reset()[1]["accepting_visits"] == 0


def test_exact_flag_in_info():
    assert LtlEnv("OfficeDeliver", task="F r2").reset()[1]["exact"] is True
    # <>[] r1 (persistence) cannot be exact under any deterministic tracking
    assert LtlEnv("OfficeDeliver").reset()[1]["exact"] is False
    env = LtlEnv("Surveillance")  # a deterministic automaton (issue 23): one tracked state, exact
    assert env.reset()[1]["exact"] is True and env.monitor.tracking == "subset" and env.buchi.is_deterministic


def _visits(env: LtlEnv, regions) -> list[float]:
    out = []
    for region in regions:
        _teleport(env, region)
        obs, r, *_ = env.step(_still(env))
        out.append(r)
        assert obs in env.observation_space
    return out


@pytest.mark.parametrize("tracking", ["subset", "auto"])
def test_recurrence_reward_cannot_be_farmed(tracking):
    # Surveillance: G F a1 & G F a2 & G F a3 & G !a4 (a1 in s1, a2 in s4, a3 in s12). Patrolling
    # earns visits; then standing still in s1 must not. The env's automaton is deterministic, so
    # both trackings run its one state and are exact (the NBA's case is the next test).
    env = LtlEnv("Surveillance", tracking=tracking)
    env.reset(seed=0)
    patrol = _visits(env, ["s12", "s4", "s1"] * 4)
    stay = _visits(env, ["s1"] * 10)
    assert sum(patrol) >= 2
    assert env.buchi.is_deterministic and env.monitor.exact is True and env.monitor.tracking == "subset"
    assert sum(stay) <= 1


@pytest.mark.parametrize("tracking", ["subset", "auto"])
def test_recurrence_reward_cannot_be_farmed_on_the_nondeterministic_automaton(tracking):
    # the same trace through translate(task, deterministic=False): subset tracking over-counts
    # (and says so: exact=False), "auto" picks the exact breakpoint tracker
    from ltl_envs.envs.monitor import Monitor

    env = LtlEnv("Surveillance")
    text = env.scenario.task.formula
    m = Monitor(translate(text, deterministic=False), formula=text, tracking=tracking)
    label = {"s1": {"a1"}, "s4": {"a2"}, "s12": {"a3"}}
    m.reset(set())
    patrol = [m.advance(label[r]).accepting for r in ["s12", "s4", "s1"] * 4]
    stay = [m.advance(label["s1"]).accepting for _ in range(10)]
    assert sum(patrol) >= 2
    assert m.exact is (tracking == "auto")  # both branches below are taken, one per tracking
    if m.exact:
        assert m.tracking == "breakpoint" and sum(stay) <= 1
        assert m.marks() or sum(stay) == 1
    else:
        assert sum(stay) >= 9  # the over-count that the exact flag warns about


def test_task_override_via_make():
    env = gymnasium.make("ltl_envs/OfficeDeliver-v0", task="F r3")
    assert env.unwrapped.scenario.task.formula == "F r3"
    assert env.unwrapped.buchi.ap == ("r3",)
    env.close()


def test_task_override_via_reset_options():
    env = LtlEnv("OfficeDeliver", automaton_size=8)
    default = env.buchi
    env.reset(seed=0, options={"task": "F r2"})
    assert env.buchi.ap == ("r2",) and env.buchi is not default
    _teleport(env, "r2")
    _, r, term, _, info = env.step(_still(env))
    assert term and info["satisfied"] and r == 1.0
    env.reset(seed=0)  # without options: back to the scenario's task
    assert env.buchi is default
    env.reset(options={"task": "F r2"})
    assert env.buchi is env._task("F r2")[0]  # translated once, cached


@pytest.mark.parametrize("kind", ["text", "formula", "taskspec"])
def test_reset_task_takes_what_the_constructor_takes(kind):
    from ltl_envs.logic import parse
    from ltl_envs.scenarios.schema import TaskSpec

    task = {"text": "(!r3 U r2) && (F r2)", "formula": parse("(!r3 U r2) && (F r2)"),
            "taskspec": TaskSpec(hard="!r3 U r2", soft="F r2")}[kind]
    env = LtlEnv("OfficeDeliver", automaton_size=8)
    env.reset(seed=0, options={"task": task})
    assert env.buchi.ap == ("r2", "r3")
    _teleport(env, "r2")
    _, r, term, _, info = env.step(_still(env))
    assert term and info["satisfied"] and r == 1.0
    with pytest.raises(ParameterError, match="a task is LTL text"):
        env.reset(options={"task": 3})


def test_reset_task_too_large_for_observation():
    env = LtlEnv("OfficeDeliver", task="F r2")
    with pytest.raises(ParameterError, match="automaton_size"):
        env.reset(options={"task": "F (r2 & F (r3 & F (r4 & F r5)))"})


@pytest.mark.parametrize("where", ["make", "reset"])
def test_unknown_proposition(where):
    with pytest.raises(UnknownPropositionError, match="'r7'"):
        if where == "make":
            gymnasium.make("ltl_envs/OfficeDeliver-v0", task="F r7")
        else:
            LtlEnv("OfficeDeliver").reset(options={"task": "F r7"})
    with pytest.raises(UnknownPropositionError, match="did you mean 'basket'"):
        LtlEnv("OfficeDeliver", task="F baskt")


def test_truncation_only_by_time_limit():
    env = LtlEnv("OfficeDeliver", task="G F r2")
    env.reset(seed=0)
    for _ in range(50):
        *_, trunc, _ = env.step(env.action_space.sample())
        assert trunc is False
    wrapped = gymnasium.make("ltl_envs/OfficeDeliver-v0", task="G F r2", max_episode_steps=5)
    wrapped.reset(seed=0)
    outs = [wrapped.step(np.zeros(2, dtype=np.float32)) for _ in range(5)]
    assert [o[3] for o in outs] == [False] * 4 + [True]
    assert not any(o[2] for o in outs)


def test_time_limit_is_the_scenarios():
    env = gymnasium.make("ltl_envs/PickDrop-v0")
    assert env.spec.max_episode_steps == load_scenario("PickDrop").max_episode_steps


def test_discrete_actions_follow_the_action_model():
    env = LtlEnv("PickDrop")
    names = [a.name for a in env.scenario.actions]
    assert env.action_space["action"].n == 1 + len(names)
    pick_a = 1 + names.index("pick_a")
    drop_a = 1 + names.index("drop_a")
    env.reset(seed=0)
    # not in region a: the precondition fails, nothing happens
    _, _, _, _, info = env.step({"move": np.zeros(2, np.float32), "action": pick_a})
    assert info["action_failed"] and "pick_a" not in info["label"] and "has_a" not in info["label"]
    _teleport(env, "r1")
    env.step(_still(env))
    before = env.sim.position(0)
    obs, _, _, _, info = env.step({"move": np.ones(2, np.float32), "action": pick_a})
    assert not info["action_failed"]
    assert {"pick_a", "has_a", "a", "r1"} <= info["label"]
    assert np.allclose(env.sim.position(0), before)  # stays put while acting
    _, _, _, _, info = env.step(_still(env))
    assert "pick_a" not in info["label"] and "has_a" in info["label"]
    # drop needs the office
    _, _, _, _, info = env.step({"move": np.zeros(2, np.float32), "action": drop_a})
    assert info["action_failed"]
    _teleport(env, "r5")
    _, _, _, _, info = env.step({"move": np.zeros(2, np.float32), "action": drop_a})
    assert not info["action_failed"] and "drop_a" in info["label"] and "has_a" not in info["label"]
    env.reset()
    assert "has_a" not in env._get_info()["label"]


def test_dynamics_override():
    env = LtlEnv("OfficeDeliver", dynamics="unicycle")
    r = env.scenario.robot
    assert r.dynamics == "unicycle"
    np.testing.assert_array_equal(env.action_space.high, [r.max_speed, r.max_turn_rate])
    env.reset(seed=0)
    for _ in range(30):
        obs, *_ = env.step(np.array([0.5, 2.0], dtype=np.float32))
        assert obs in env.observation_space  # heading stays wrapped into [-pi, pi]
    with pytest.raises(ParameterError, match="dynamics"):
        LtlEnv("OfficeDeliver", dynamics="hovercraft")


def test_grid_scenario_kwargs():
    env = gymnasium.make("ltl_envs/Grid-v0", scenario_kwargs={"n": 3, "seed": 1})
    assert env.unwrapped.scenario.name == "Grid3x3"
    obs, _ = env.reset(seed=0)
    assert obs in env.observation_space
    with pytest.raises(ParameterError, match="scenario_kwargs"):
        LtlEnv("OfficeDeliver", scenario_kwargs={"n": 3})


def test_scenario_object_and_bad_arguments():
    env = LtlEnv(load_scenario("Surveillance"))
    assert env.scenario.name == "Surveillance"
    with pytest.raises(ParameterError, match="render_mode"):
        LtlEnv("OfficeDeliver", render_mode="ascii")
    with pytest.raises(ParameterError, match="got int 42"):
        LtlEnv(42)


def test_render_rgb_array_and_close_twice():
    env = LtlEnv("OfficeDeliver", render_mode="rgb_array", render_size=(120, 80))
    env.reset(seed=0)
    env.step(np.ones(2, dtype=np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (80, 120, 3)
    env.close()
    env.close()


def test_render_without_pygame(monkeypatch):
    env = LtlEnv("OfficeDeliver", render_mode="rgb_array")
    env.reset(seed=0)
    monkeypatch.setitem(sys.modules, "pygame", None)
    with pytest.raises(gymnasium.error.DependencyNotInstalled, match=r"ltl-envs\[render\]"):
        env.render()


def test_import_is_light():
    code = ("import sys, ltl_envs, gymnasium; gymnasium.spec('ltl_envs/OfficeDeliver-v0');"
            "bad = [m for m in ('pymunk', 'pygame', 'ltl_envs.world', 'ltl_envs.scenarios') if m in sys.modules];"
            "print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr


def test_several_robots_are_driven_together():
    import dataclasses

    sc = load_scenario("PickDrop")
    second = dataclasses.replace(sc.robots[0], name="robot2", start=sc.workspace.center("r1"))
    env = LtlEnv(dataclasses.replace(sc, robots=(sc.robots[0], second)))
    assert env.observation_space["state"].shape == (2, 3)
    assert env.action_space["move"].shape == (2, 2)
    env.reset(seed=0)
    pick_a = 1 + [a.name for a in sc.actions].index("pick_a")
    # robot 2 stands in r1 (label a): its pick succeeds; the letter joins both robots' labels
    _, _, _, _, info = env.step({"move": np.ones((2, 2), np.float32), "action": np.array([0, pick_a])})
    assert not info["action_failed"]
    assert {"pick_a", "has_a", "r1", "r3"} <= info["label"]
    np.testing.assert_allclose(env.sim.position(1), sc.workspace.center("r1"))


def test_make_survives_a_shadowed_logic_package():
    # translate("...") imports the submodule ltl_envs.logic.parse, which leaves the *module* as
    # the package attribute `parse`; the scenario loader's `from ltl_envs.logic import parse`
    # must still get the function when the env is made
    code = ("from ltl_envs.logic import translate; translate('F a');"
            "import gymnasium, ltl_envs; gymnasium.make('ltl_envs/Grid-v0').reset(seed=0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]


# ---------------------------------------------------------------- hostile input (issue 8.3, 8.5, 8.7, 8.9)
@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((1, 2)), np.zeros((2, 1)), np.array([np.inf, 0.0]),
                                 np.array([0.0, np.nan]), "fast", None, {"move": np.zeros(2)},
                                 np.array([1 + 1j, 0]), [[0.0, 0.0]], 7.0])
def test_bad_box_actions_raise_invalid_action(bad):
    env = LtlEnv("OfficeDeliver")
    env.reset(seed=0)
    before = env.sim.states()
    with pytest.raises(InvalidActionError):
        env.step(bad)
    np.testing.assert_array_equal(env.sim.states(), before)  # nothing moved
    obs, *_ = env.step([0.5, 0.25])  # a list of numbers is a valid action (slow path)
    assert obs in env.observation_space


@pytest.mark.parametrize("bad, match", [
    ({"move": np.zeros(2), "action": 1.7}, "integer"), ({"move": np.zeros(2), "action": 1.0}, "integer"),
    ({"move": np.zeros(2), "action": -1}, r"0\.\.5"), ({"move": np.zeros(2), "action": 6}, r"0\.\.5"),
    ({"move": np.zeros(2)}, "keys"), ({"action": 0}, "keys"), ({"move": np.zeros(2), "action": 0, "x": 1}, "keys"),
    (np.zeros(2), "dict"), ({"move": np.zeros(3), "action": 0}, r"\(2,\)"), ({"move": np.zeros(2), "action": "1"}, "integer"),
])
def test_bad_dict_actions_raise_invalid_action(bad, match):
    env = LtlEnv("PickDrop")
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match=match):
        env.step(bad)
    _, _, _, _, info = env.step({"move": np.zeros(2, np.float32), "action": np.int64(1)})
    assert not info["violation"]


@pytest.mark.parametrize("options", ["str", 3, ["task"], {"taks": "F r2"}])
def test_bad_reset_options(options):
    env = LtlEnv("OfficeDeliver")
    with pytest.raises(ParameterError, match="options"):
        env.reset(options=options)


@pytest.mark.parametrize("kwargs, field", [
    ({"dt": float("inf")}, "dt"), ({"dt": 0.0}, "dt"), ({"dt": 1e300}, "dt"), ({"substeps": 0}, "substeps"),
    ({"substeps": 2.5}, "substeps"), ({"step_reward": float("nan")}, "step_reward"),
    ({"accept_reward": float("inf")}, "accept_reward"), ({"violation_reward": "-1"}, "violation_reward"),
    ({"success_reward": None}, "success_reward"), ({"render_size": (0, 100)}, "render_size"),
    ({"render_size": (10**6, 100)}, "render_size"), ({"render_size": 480}, "render_size"),
    ({"tracking": "ldbaa"}, "tracking"), ({"automaton_size": 2.5}, "automaton_size"),
])
def test_bad_constructor_arguments(kwargs, field):
    with pytest.raises(ParameterError, match=field):
        LtlEnv("OfficeDeliver", **kwargs)


def test_long_steps_cannot_leave_and_obs_is_true_state():
    """dt = 2 s drove the robot to y = 15.75 (ymax = 7) behind a clipped observation, dt = 0.3 s
    through a doorless wall; now it stays inside, the observation is the simulator's true state, and
    at dt = 0.3 s (at most 0.43 m per step) every region change is an edge of the region graph."""
    for dt in (0.3, 2.0, 10.0):
        env = LtlEnv("OfficeDeliver", dt=dt)
        env.reset(seed=0)
        ws = env.scenario.workspace
        graph = ws.region_graph(env.scenario.robot.radius)
        rng = np.random.default_rng(3)
        prev = ws.region_at(*env.sim.position(0))
        for t in range(300):
            action = rng.choice([-1.0, 1.0], size=2) if t % 20 else np.zeros(2)
            obs, _, terminated, _, _ = env.step(action.astype(np.float32))
            true = env.sim.state(0)
            assert obs in env.observation_space
            np.testing.assert_array_equal(obs["state"][:2], true[:2].astype(np.float32))
            assert ws.inside(*true[:2])
            cur = ws.region_at(*true[:2])
            if dt == 0.3 and cur != prev:
                assert graph.has_edge(ws.region_names[prev], ws.region_names[cur]), (t, prev, cur)
            prev = cur
            if terminated:
                env.reset(seed=t)
                prev = ws.region_at(*env.sim.position(0))
        env.close()


_FUZZ_IDS = ["OfficeDeliver", "PickDrop", "Surveillance", "Grid"]
_FUZZ_ENVS: dict[str, LtlEnv] = {}


def _fuzz_env(name: str) -> LtlEnv:
    env = _FUZZ_ENVS.get(name)
    if env is None:
        env = _FUZZ_ENVS[name] = LtlEnv(name)
    return env


def _values():
    from hypothesis import strategies as st

    scalars = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                        st.booleans(), st.none(), st.text(max_size=3), st.complex_numbers(max_magnitude=5))
    dtypes = st.sampled_from(["float32", "float64", "float16", "int8", "int64", "uint8", "bool", "complex64", "object"])

    def arrays():
        from hypothesis.extra import numpy as hnp

        return dtypes.flatmap(lambda d: hnp.arrays(d, hnp.array_shapes(min_dims=0, max_dims=3, max_side=3),
                                                   elements=None if d != "object" else scalars))

    leaves = st.one_of(scalars, arrays(), st.lists(scalars, max_size=4))
    return st.recursive(leaves, lambda inner: st.one_of(
        st.lists(inner, max_size=3),
        st.dictionaries(st.sampled_from(["move", "action", "x"]), inner, max_size=3)), max_leaves=6)


def test_fuzz_actions_only_family_errors():
    """Arbitrary action values, shapes and dtypes on several built-ins: a step either works (the
    observation is in the space) or raises an LtlEnvsError subclass, never anything else."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=300, deadline=None)
    @given(name=st.sampled_from(_FUZZ_IDS), action=_values(), valid_move=st.booleans())
    def check(name, action, valid_move):
        env = _fuzz_env(name)
        if env.sim is None:
            env.reset(seed=0)
        if valid_move and isinstance(env.action_space, gymnasium.spaces.Dict) and isinstance(action, dict):
            action = dict(action, move=np.zeros(2, np.float32))  # reach the discrete-choice checks too
        try:
            obs, reward, terminated, truncated, info = env.step(action)
        except LtlEnvsError:
            return
        assert obs in env.observation_space
        assert math.isfinite(reward)
        if terminated:
            env.reset(seed=0)

    check()
    # valid samples of the action space always step
    for name in _FUZZ_IDS:
        env = _fuzz_env(name)
        env.reset(seed=1)
        env.action_space.seed(1)
        for _ in range(50):
            obs, *_ = env.step(env.action_space.sample())
            assert obs in env.observation_space


def test_env_passes_the_translation_budget_through():
    """translate_budget reaches the translator: 12 eventualities need 2^12 states."""
    from ltl_envs.errors import ResourceLimitError

    task = " & ".join(f"F p{i}" for i in range(2))
    LtlEnv("Grid", scenario_kwargs={"n": 4, "n_labels": 2, "seed": 0}, task=task,
           translate_budget={"max_states": 100})  # small tasks fit
    big = " & ".join(f"F p{i}" for i in range(12))
    with pytest.raises(ResourceLimitError) as err:
        LtlEnv("Grid", scenario_kwargs={"n": 6, "n_labels": 12, "seed": 0}, task=big,
               translate_budget={"max_states": 100})
    assert err.value.limit == "max_states"
    with pytest.raises(ParameterError, match="translate_budget"):
        LtlEnv("Grid", translate_budget={"states": 1})
