"""One sweep job: make the env, run the agent for the job's episodes, return flat metrics.

:func:`run_job` is what every backend runs in its workers (it must stay importable at module
level: Ray and the process pool pickle it by reference). A job's parameters are described in
:mod:`benchmarks.sweep.spec`. The episodes run in :mod:`benchmarks.episodes` (the runner of
``benchmarks baselines`` and ``rl`` too): episode ``k`` of a job with seed ``s`` resets the env with the
``k``-th number of ``numpy.random.SeedSequence(s).generate_state(episodes)`` (so the episodes of
seeds 0 and 1 never coincide); PPO and the random agent are seeded with ``s``: the single-robot
:class:`planners.agents.RandomAgent`, or on a team env :class:`benchmarks.agents.RandomTeamAgent`
(its seeding rule is documented there), the same agents and seeds as ``benchmarks baselines``.

Metrics (:data:`METRICS`) are means over the job's episodes of the episode's
``info["episode_task"]`` (:mod:`ltl_envs.envs.score`, the task score: ``steps``, ``is_success``,
``violation``, ``satisfied``, ``first_accept_step``, ``accepting_visits``, ``task_cost`` =
prefix + γ·suffix in steps (eq. 2.10), ``task_cost_m`` in metres) plus ``return`` (sum of
rewards). A mean skips the episodes where the value is None (e.g. no accepting visit yet) and is
None when every episode's is. Team envs (PettingZoo): one :class:`~ltl_envs.envs.score.TaskScore`
per robot, every metric the mean over robots and episodes, ``all_success`` the fraction of
episodes where every robot succeeded. Planner agents add ``plan_seconds`` (mean wall time of the
plans the job computed), ``plan_cost``, ``cost_tau``, ``dist_phi`` (eq. 3.8–3.9; summed over a
team's robots) and ``product_states`` (summed over a team's clusters); online agents
(``agent.online``) ``plan_history``: ``[[seconds, cost], ...]`` of the last episode, a team's as
its total cost over time (:func:`_plan_history`). ``peak_mem_mb`` is the peak
resident memory of the process that ran the job (``resource.getrusage``; in a reused worker
process this is its high-water mark, which includes earlier jobs). :data:`TIMING_METRICS` differ
from run to run; every other metric is a function of the job's parameters.
"""

from __future__ import annotations

import math
import resource
import socket
import sys
import time
from typing import Any

import gymnasium
import numpy as np

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.agents import RandomTeamAgent
from benchmarks.episodes import episode_seeds, run_episode, run_team_episode
from benchmarks import learning, team_learning
from ltl_envs.errors import ParameterError, UnknownNameError, one_line
from ltl_envs.multiagent import parallel_env
from planners.agents import PlannerAgent, RandomAgent, TeamPlannerAgent

__all__ = ["METRICS", "TIMING_METRICS", "PPO_KWARGS", "run_job", "make_env", "make_agent", "episode_seeds",
           "execute", "peak_mem_mb"]

METRICS = ("return", "steps", "is_success", "all_success", "violation", "satisfied", "task_cost", "task_cost_m",
           "first_accept_step", "accepting_visits", "plan_seconds", "plan_cost", "cost_tau", "dist_phi",
           "product_states", "peak_mem_mb", "plan_history")
#: metrics that measure the run rather than the job (excluded when comparing two runs)
TIMING_METRICS = ("plan_seconds", "peak_mem_mb")
#: kwargs of the ``ppo`` agent (PPO of stable-baselines3 through :mod:`benchmarks.learning`) and defaults
PPO_KWARGS: dict[str, Any] = {"budget": 2048, "method": "raw", "n_steps": 256, "batch_size": 64, "n_envs": 1,
                              "lr": 3e-4, "gamma": 0.99, "ent_coef": 0.0, "shaping_scale": 1.0}
#: kwargs of the ``ppo_team`` agent (shared-parameter PPO through :mod:`benchmarks.team_learning`) and defaults
PPO_TEAM_KWARGS: dict[str, Any] = {"budget": 4096, "method": "raw", "n_steps": 64, "batch_size": 256,
                                   "num_vec_envs": 2, "lr": 3e-4, "gamma": 0.99, "ent_coef": 0.0,
                                   "shaping_scale": 1.0}
_SCORE_KEYS = {"steps": "steps", "is_success": "is_success", "violation": "violation", "satisfied": "satisfied",
               "task_cost": "task_cost_steps", "task_cost_m": "task_cost_m",
               "first_accept_step": "first_accept_step", "accepting_visits": "accepting_visits"}


def make_env(env: dict):
    """``(env, kind)`` of a job's env parameters: ``gymnasium.make(id, **kwargs)`` (kind ``single``)
    or ``ltl_envs.multiagent.<name>.parallel_env(**kwargs)`` (kind ``team``)."""
    kwargs = dict(env.get("kwargs") or {})
    if "id" in env:
        return gymnasium.make(env["id"], **kwargs), "single"
    return parallel_env(env["name"], **kwargs), "team"


def make_agent(agent: dict, env, kind: str, seed: int):
    """The agent of a job's agent parameters on ``env`` (``planner`` and ``random``; ``ppo`` trains
    in :func:`_run_ppo`)."""
    name, kwargs = agent["name"], dict(agent.get("kwargs") or {})
    if name == "planner":
        return (PlannerAgent if kind == "single" else TeamPlannerAgent)(env, **kwargs)
    if name == "random":
        if kwargs:
            raise ParameterError(f"the random agent takes no kwargs, got {sorted(kwargs)}")
        if kind == "single":
            return RandomAgent(env, seed=int(seed))
        return RandomTeamAgent(env, int(seed))
    raise UnknownNameError(f"make_agent: no agent {name!r} (planner, random; ppo is trained by run_job)")


# ---- planner figures -------------------------------------------------------------------------------
def _plan_figures(agent) -> dict[str, float | None]:
    plan = getattr(agent, "plan", None)
    out: dict[str, float | None] = {"plan_cost": None, "cost_tau": None, "dist_phi": None, "product_states": None}
    if plan is None:
        return out
    if hasattr(plan, "agents") and isinstance(plan.agents, dict):  # a TeamPlan
        members = list(plan.agents.values())
        out["plan_cost"] = float(sum(p.cost for p in members))
        out["cost_tau"] = float(sum(p.cost_tau for p in members))
        out["dist_phi"] = float(sum(p.dist_phi for p in members))
        sizes = [c.get("product_states") for c in plan.stats.get("clusters", []) if isinstance(c, dict)]
        sizes = [s for s in sizes if s is not None]
        out["product_states"] = float(sum(sizes)) if sizes else None
        return out
    out["plan_cost"] = float(plan.cost)
    tau = getattr(plan, "cost_tau", None)
    out["cost_tau"] = float(tau) if tau is not None else float(plan.cost)
    dist = getattr(plan, "dist_phi", None)
    out["dist_phi"] = float(dist) if dist is not None else 0.0
    states = (getattr(plan, "stats", None) or {}).get("product_states")
    out["product_states"] = float(states) if states is not None else None
    return out


def _plan_history(agent) -> list | None:
    """``[[seconds, plan cost], ...]`` of an online agent's last episode (``agent.plan_history``);
    None for offline agents. A team's per-robot histories become the team's total: at each time
    a robot adopted a plan, the sum over robots of the cost of the plan each holds then."""
    if getattr(agent, "online", False) is not True:
        return None
    hist = getattr(agent, "plan_history", None)
    if isinstance(hist, dict):
        events = sorted((float(t), str(r), float(c)) for r, h in hist.items() for t, c in h)
        held: dict[str, float] = {}
        out: list[list[float]] = []
        for t, robot, cost in events:
            held[robot] = cost
            total = float(sum(held.values()))
            if out and out[-1][0] == t:
                out[-1][1] = total
            else:
                out.append([t, total])
        return out
    if isinstance(hist, (list, tuple)):
        return [[float(t), float(c)] for t, c in hist]
    return None


class _PlanTracker:
    """Wall time of every plan an agent computes (a new ``agent.plan`` object after ``reset``)."""

    def __init__(self) -> None:
        self.seconds: list[float] = []
        self.figures: list[dict] = []
        self._last = None

    def after_reset(self, agent) -> None:
        plan = getattr(agent, "plan", None)
        if plan is None:
            return
        if plan is not self._last:
            s = (getattr(agent, "stats", None) or {}).get("plan_s")
            if s is not None:
                self.seconds.append(float(s))
            self._last = plan
        self.figures.append(_plan_figures(agent))


# ---- episodes --------------------------------------------------------------------------------------
def _single_episode(env, agent, seed: int, tracker: _PlanTracker) -> dict:
    ep = run_episode(env, agent, seed, on_reset=lambda: tracker.after_reset(agent))
    out = {m: ep["score"].get(k) for m, k in _SCORE_KEYS.items()}
    out["return"] = ep["return"]
    return out


def _team_episode(env, agent, seed: int, tracker: _PlanTracker) -> dict:
    ep = run_team_episode(env, agent, seed, on_reset=lambda: tracker.after_reset(agent))
    per = list(ep["scores"].values())
    out = {}
    for m, k in _SCORE_KEYS.items():
        vals = [p.get(k) for p in per if p.get(k) is not None]
        out[m] = float(np.mean([float(v) for v in vals])) if vals else None
    out["return"] = float(np.mean(list(ep["returns"].values())))
    out["all_success"] = float(all(p["is_success"] for p in per))
    return out


def _mean(values: list) -> float | None:
    vals = [float(v) for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


class _ModelAgent:
    """A trained stable-baselines3 model as an agent (its mean action)."""

    def __init__(self, model) -> None:
        self.model, self.plan = model, None

    def reset(self, obs, info=None) -> None:
        """Nothing to prepare."""

    def act(self, obs, info=None):
        return self.model.predict(obs, deterministic=True)[0]


def _train_ppo(env: dict, kwargs: dict, seed: int):
    """PPO (``MultiInputPolicy``) trained on :func:`benchmarks.suites.learning.make_env` for ``budget`` steps."""
    learning.require_sb3()
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    kw = {**PPO_KWARGS, **kwargs}
    torch.set_num_threads(1)
    steps = (env.get("kwargs") or {}).get("max_episode_steps")
    venv = make_vec_env(lambda: learning.make_env(env["id"], kw["method"], gamma=kw["gamma"], max_episode_steps=steps,
                                            scale=float(kw["shaping_scale"])),
                        n_envs=int(kw["n_envs"]), seed=int(seed))
    model = PPO("MultiInputPolicy", venv, n_steps=int(kw["n_steps"]), batch_size=int(kw["batch_size"]),
                gamma=float(kw["gamma"]), ent_coef=float(kw["ent_coef"]), learning_rate=float(kw["lr"]),
                seed=int(seed), device="cpu", verbose=0)
    model.learn(total_timesteps=int(kw["budget"]))
    venv.close()
    return model, learning.evaluation_env(env["id"], kw["method"], max_episode_steps=steps)


def _train_ppo_team(env: dict, kwargs: dict, seed: int):
    """Shared-parameter PPO (``MlpPolicy``) trained on :func:`benchmarks.team_learning.team_vec_env`
    for ``budget`` agent-steps; the model and its evaluation env (unshaped, the learner's observations)."""
    team_learning.require_marl()
    import torch
    from stable_baselines3 import PPO

    kw = {**PPO_TEAM_KWARGS, **kwargs}
    torch.set_num_threads(1)
    env_kw = dict(env.get("kwargs") or {})
    venv = team_learning.team_vec_env(env["name"], kw["method"], num_vec_envs=int(kw["num_vec_envs"]),
                                      gamma=float(kw["gamma"]), scale=float(kw["shaping_scale"]), **env_kw)
    batch = min(int(kw["batch_size"]), int(kw["n_steps"]) * venv.num_envs)
    model = PPO("MlpPolicy", venv, n_steps=int(kw["n_steps"]), batch_size=batch, gamma=float(kw["gamma"]),
                ent_coef=float(kw["ent_coef"]), learning_rate=float(kw["lr"]), seed=int(seed), device="cpu",
                verbose=0)
    model.learn(total_timesteps=int(kw["budget"]))
    venv.close()
    return model, team_learning.evaluation_env(env["name"], **env_kw)


def _model_team_episode(env, model, seed: int) -> dict:
    """One episode of a shared-parameter model on its evaluation env, scored by the env's own
    per-agent task scores (the ``episode_task`` of each agent; identical to the planner rows')."""
    obs, _ = env.reset(seed=int(seed))
    returns: dict[str, float] = {a: 0.0 for a in env.possible_agents}
    while env.agents:
        obs, rewards, _te, _tr, _inf = env.step(team_learning.model_actions(model, env, obs))
        for a, r in rewards.items():
            returns[a] += float(r)
    per = list(env.unwrapped.task_scores().values())
    out = {}
    for m, k in _SCORE_KEYS.items():
        vals = [p.get(k) for p in per if p.get(k) is not None]
        out[m] = float(np.mean([float(v) for v in vals])) if vals else None
    out["return"] = float(np.mean(list(returns.values())))
    out["all_success"] = float(all(p["is_success"] for p in per))
    return out


def peak_mem_mb() -> float:
    """This process's peak resident memory so far, MB (``ru_maxrss``: KiB on Linux, bytes on macOS)."""
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024 * 1024) if sys.platform == "darwin" else rss / 1024


def run_job(params: dict) -> dict[str, Any]:
    """The flat metrics of one job (module docstring); raises what the env or agent raises."""
    seed, episodes = int(params["seed"]), int(params["episodes"])
    agent_params = params["agent"]
    if agent_params["name"] == "ppo":
        model, env = _train_ppo(params["env"], agent_params.get("kwargs") or {}, seed)
        kind, agent = "single", _ModelAgent(model)
    elif agent_params["name"] == "ppo_team":
        model, env = _train_ppo_team(params["env"], agent_params.get("kwargs") or {}, seed)
        kind, agent = "team_model", _ModelAgent(model)
    else:
        env, kind = make_env(params["env"])
        agent = make_agent(agent_params, env, kind, seed)
    tracker = _PlanTracker()
    try:
        run = {"single": _single_episode, "team": _team_episode,
               "team_model": lambda e, _a, s, _t: _model_team_episode(e, model, s)}[kind]
        eps = [run(env, agent, s, tracker) for s in episode_seeds(seed, episodes)]
    finally:
        env.close()
    keys = ("return", "steps", "is_success", "all_success", "violation", "satisfied", "task_cost", "task_cost_m",
            "first_accept_step", "accepting_visits")
    out: dict[str, Any] = {k: _mean([e.get(k) for e in eps]) for k in keys}
    out["plan_seconds"] = _mean(tracker.seconds)
    for k in ("plan_cost", "cost_tau", "dist_phi", "product_states"):
        out[k] = _mean([f[k] for f in tracker.figures])
    out["plan_history"] = _plan_history(agent)
    out["peak_mem_mb"] = peak_mem_mb()
    wanted = params.get("metrics")
    if wanted:
        out = {k: out.get(k) for k in wanted}
    for k, v in out.items():  # the store keeps JSON: no NaN
        if isinstance(v, float) and not math.isfinite(v):
            out[k] = None
    return out


def execute(fn, params: dict) -> dict[str, Any]:
    """Run ``fn(params)`` in a worker: the outcome a backend hands to the driver.

    ``{"status": "done" | "failed", "metrics", "error", "started", "finished", "seconds", "host"}``;
    an exception in the job becomes a ``failed`` outcome with its one-line text (the driver stores
    it and a re-run retries it).
    """
    started, t0 = time.time(), time.perf_counter()
    try:
        metrics, status, error = fn(params), "done", None
    except Exception as exc:  # the job's own failure: reported, never raised into the pool
        metrics, status, error = None, "failed", one_line(exc)
    return {"status": status, "metrics": metrics, "error": error, "started": started, "finished": time.time(),
            "seconds": time.perf_counter() - t0, "host": socket.gethostname()}
