"""Online planning in partially-known workspaces (thesis Sec. 3.3, 4.2): revisions, re-plans, knowledge transfer.

Scenarios: ``ltl_envs/SurveillanceUnknown-v0`` and ``ltl_envs/OfficeBlockedDoor-v0`` (one robot),
``ltl_envs.multiagent.aerial_ground_v0`` (5 aerial + 10 ground robots, Sec. 4.2) with knowledge
transfer (``TeamPlannerAgent(transfer=True)``, the robots learn from their neighbours' replies,
eq. 4.7-4.8) and without (own sensing only). Every robot runs the per-agent online loop of
:mod:`planners.online.loop` (one :class:`planners.online.OnlinePlanner` on its belief, fed by
``info["sensed"]`` and, with transfer, the ``Reply`` messages); the single-robot envs are driven
by the same loop, so the columns mean the same everywhere. The trace, rewards and monitors are
the env's (the truth).

Per case (one row; per agent in the second table and the CSVs):

- ``observes`` belief changes the planner took in; ``revisions`` those answered by a local repair
  of the run (Alg. 14), ``reopts`` by an optimal search (Alg. 17 lines 13-15: N_call changes or
  T_call simulated seconds since the last one, or an invalid run that cannot be repaired);
- ``rev ms`` median and max wall time of ``OnlinePlanner.observe`` for the revisions, ``upd ms``
  for the observes that neither revised nor re-optimised (the incremental product update and the
  run check: the plan stayed valid), ``full ms`` median and max of a *full re-plan at the same
  moment on the same belief*: a fresh ``OnlinePlanner`` (product built from scratch + optimal
  search) from the region the robot has reached, timed right after every observe in the same run
  (``--replans`` caps how many per agent); ``rev x`` / ``upd x`` = median full / median rev / upd;
- ``msgs`` mean messages received per agent (``infos[agent]["messages_received"]``: requests and
  replies; the env sends them whether or not the agents use them), ``known`` robots whose belief
  came to equal the truth on the propositions they sense and on every passage, ``known s`` the
  simulated time when the last of those did; ``task kn`` / ``task kn s`` the same on the
  propositions the robot's task uses only (what its replies are about, eq. 4.7);
- ``hard``/``soft``: the fewest accepting visits of the hard / soft part (a plain formula counts
  as ``hard``) after it knew its workspace, over the robots that did (the env's labels read by a
  monitor of that part), ``viol`` robots whose task the env reported violated;
- a robot need not ever come to know its whole workspace (on aerial_ground a ground robot senses
  1 m and the aerial robots, blind to ``obs``, never tell it of an obstacle it does not pass), so
  ``known``/``hard``/``soft`` read ``-`` for it. What it does rely on is its plan: ``plan kn``
  robots whose belief was, from some step to the end of the episode, right about everything the
  rest of their current plan uses (the labels, on the task's propositions, of every region of the
  remaining run, and every passage it takes), ``plan kn s`` the simulated time when the last of
  them got there; ``hard pk``/``soft pk`` the fewest accepting visits after that step, over those
  robots; ``hard all``/``soft all`` the fewest over the whole episode, over every robot. A
  plan-known plan does on the truth what it predicts; it need not be optimal (an aerial robot's
  first plan, relaxing the soft part over stations it does not know, is plan-known at 0 s);
- ``cost fell``: robots whose last adopted plan is cheaper than their first.

``--out DIR``: ``online.csv`` (the rows), ``online_agents.csv``, ``online_events.csv`` (every
observe: time, kind, seconds and its phases, full re-plan seconds, plan cost) and one figure per case,
``online_<case>.png``: plan total cost over simulated time per robot (thesis Fig. 4.9/4.10; it
should fall as the workspace is discovered). ``--quick``: short episodes, few re-plans (the CI
smoke test).

``--phases``: a third table, the median wall ms of each phase of ``OnlinePlanner.observe``
(``Revision.phases``: ``update`` Alg. 11 on the FTS and the belief, ``product`` CorProd and the
block rebuild, ``validate`` Alg. 12, ``repair`` Alg. 14's bridges, ``adopt`` the new run's step
weights and history) for the revisions and for the updates, and their median total.

``python -m benchmarks online [--case ...] [--steps N] [--replans K] [--quick] [--phases] [--out DIR]``
"""

from __future__ import annotations

import argparse
import csv
import functools
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import gymnasium

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.harness import Table, add_common_args, atomic_path, header, save_figure
from ltl_envs.envs.monitor import Monitor
from ltl_envs.logic import parse, translate
from ltl_envs.multiagent import parallel_env
from ltl_envs.scenarios import load_scenario
from ltl_envs.world.knowledge import Belief
from planners.scenario_fts import start_region
from planners.agents import TeamPlannerAgent

__all__ = ["main", "run_case", "CASES", "CaseRun", "AgentRun"]

CASES = ("SurveillanceUnknown", "OfficeBlockedDoor", "aerial_ground", "aerial_ground_no_transfer")

#: Sec. 4.2's planner parameters: α, γ, and (N_call, T_call s) for aerial and ground robots
TEAM_ALPHA, TEAM_GAMMA = 1000.0, 10.0
TEAM_CALLS = {"aerial": (3, 60.0), "ground": (3, 100.0)}
#: the single-robot cases: PlannerAgent's defaults and the thesis's (N_call, T_call) of Sec. 3.3
SINGLE_ALPHA, SINGLE_GAMMA, SINGLE_CALLS = 100.0, 1.0, (3, 60.0)


@dataclass
class AgentRun:
    """What one robot did in one run."""

    agent: str
    kind: str
    members: Any = None                     # planners.online.loop.OnlineMember
    full_s: list = field(default_factory=list)    # per event: full re-plan seconds (None: not timed)
    full_cost: list = field(default_factory=list)
    messages: int = 0
    known_step: int | None = None
    task_known_step: int | None = None   # belief = truth on the propositions its task uses
    plan_known_step: int | None = None   # from then on: belief = truth on what its current plan uses
    plan_known_steps: int = 0            # steps at which it was so
    visits_after: dict = field(default_factory=dict)   # part -> accepting visits after known
    visits_all: dict = field(default_factory=dict)     # part -> accepting visits in the episode
    visits_plan: dict = field(default_factory=dict)    # part -> accepting visits after plan_known_step
    violation: bool = False


@dataclass
class CaseRun:
    case: str
    dt: float
    steps: int
    agents: dict
    wall_s: float = 0.0


# ---------------------------------------------------------------------------------------- runs
@functools.lru_cache(maxsize=None)
def _automaton(text: str):
    """(Büchi, tracking, exact) of a task part, translated and tested once per text."""
    b = translate(text)
    probe = Monitor(b, formula=text)
    return b, probe.tracking, probe.exact


class _PartMonitors:
    """Monitors of a robot's hard and soft parts (or its formula) over the env's labels, in the
    robot's own (unqualified) propositions so that robots of one kind share the automata."""

    def __init__(self, agent: str, task) -> None:
        from planners.online.loop import unqualify

        self.agent = agent
        parts = {"hard": task.formula or task.hard, "soft": None if task.formula else task.soft}
        self.monitors = {}
        for name, text in parts.items():
            if text:
                b, tracking, exact = _automaton(unqualify(text, agent))
                self.monitors[name] = (Monitor(b, tracking=tracking, exact=exact), frozenset(b.ap))
        self.visits = {name: 0 for name in self.monitors}       # after the workspace was known
        self.visits_all = {name: 0 for name in self.monitors}   # over the whole episode
        self.cumulative = {name: [] for name in self.monitors}  # visits_all after each read
        self.started = False
        self._prefix = f"{agent}."

    def read(self, label, counting: bool) -> None:
        n = len(self._prefix)
        own = frozenset(p[n:] if p.startswith(self._prefix) else p for p in label)
        for name, (m, ap) in self.monitors.items():
            letter = own & ap
            v = m.advance(letter) if self.started else m.reset(letter)
            if v.accepting:
                self.visits_all[name] += 1
                if counting:
                    self.visits[name] += 1
            self.cumulative[name].append(self.visits_all[name])
        self.started = True

    def since(self, read: int) -> dict:
        """Accepting visits per part after the first ``read`` reads."""
        return {name: c[-1] - (c[read - 1] if read > 0 else 0) if c else 0 for name, c in self.cumulative.items()}


def _plan_known(member, truth, props: frozenset) -> bool:
    """Whether ``member``'s belief is right about what its current plan relies on: the labels
    (on ``props``, its task's propositions) of every region the rest of the run visits, and
    every passage it takes."""
    p = member.planner.plan
    run = [member.at] + list(p.prefix) + list(p.suffix) + list(p.suffix[:1])
    bel = member.belief.labels
    tl = truth.labels
    if any((bel[r] & props) != (tl[r] & props) for r in set(run)):
        return False
    return all(truth.has_edge(u, v) for u, v in zip(run, run[1:]))


def _full_replan(member) -> tuple[float, float]:
    """Seconds and cost of a full re-plan on ``member``'s current belief from its region."""
    factory = member.planner.__class__
    t0 = time.perf_counter()
    fresh = factory(member.belief.copy(), member.task, member.at, clock=member.clock, **member.planner_kw)
    return time.perf_counter() - t0, float(fresh.plan.cost)


def _task_props(agent: str, task) -> frozenset:
    """The (unqualified) propositions of ``agent``'s task."""
    from planners.online.loop import unqualify

    return frozenset().union(*(parse(unqualify(t, agent)).props for t in task.texts.values()))


def _senses(ws, knowledge, blind=frozenset()) -> frozenset:
    props = frozenset(ws.propositions) if knowledge.senses is None else frozenset(knowledge.senses)
    return props - frozenset(blind)


def _drive(label: str, env, reset_fn: Callable, act_fn: Callable, members: Callable,
           truth, senses: dict, tasks: dict, steps: int, replans: int, seed: int, progress: bool) -> CaseRun:
    """The common loop: step the env with ``act_fn``, time full re-plans, track knowledge and parts."""
    from tqdm import tqdm

    obs, infos = reset_fn(seed)
    ms = members()
    runs = {a: AgentRun(a, kind) for a, (kind, _) in tasks.items()}
    parts = {a: _PartMonitors(a, task) for a, (_, task) in tasks.items()}
    task_props = {a: _task_props(a, task) for a, (_, task) in tasks.items()}
    seen = {a: 0 for a in runs}
    plan_read = {a: 0 for a in runs}   # monitor reads before plan_known_step
    t_start = time.perf_counter()
    dt = float(env.unwrapped.dt) if hasattr(env.unwrapped, "dt") else 0.1
    bar = tqdm(total=steps, desc=label, leave=False, file=sys.stderr, disable=not progress)
    step = 0
    done = False

    def account(step: int, infos: dict) -> None:
        for a, run in runs.items():
            m = ms[a]
            for _ in m.events[seen[a]:]:
                if len(run.full_s) < replans:
                    s, c = _full_replan(m)
                    run.full_s.append(s)
                    run.full_cost.append(c)
                else:
                    run.full_s.append(None)
                    run.full_cost.append(None)
            seen[a] = len(m.events)
            if run.known_step is None and m.known(truth[a], senses[a]):
                run.known_step = step
            if run.task_known_step is None and m.known(truth[a], task_props[a]):
                run.task_known_step = step
            info = infos.get(a)
            if info is not None:
                if _plan_known(m, truth[a], task_props[a]):
                    run.plan_known_steps += 1
                    if run.plan_known_step is None:
                        run.plan_known_step = step
                        plan_read[a] = len(parts[a].cumulative[next(iter(parts[a].cumulative))])
                else:
                    run.plan_known_step = None
                parts[a].read(info["label"], run.known_step is not None)
                run.messages = int(info.get("messages_received", 0))
                run.violation |= bool(info.get("violation", False))

    account(0, infos)
    while not done and step < steps:
        obs, infos, done = act_fn(obs, infos)
        step += 1
        account(step, infos)
        bar.update(1)
    bar.close()
    for a, run in runs.items():
        run.members = ms[a]
        run.visits_all = dict(parts[a].visits_all)
        run.visits_after = dict(parts[a].visits) if run.known_step is not None else {k: None for k in parts[a].visits}
        run.visits_plan = parts[a].since(plan_read[a]) if run.plan_known_step is not None else \
            {k: None for k in parts[a].visits}
    return CaseRun(label, dt, step, runs, time.perf_counter() - t_start)


def _single_case(name: str, steps: int, replans: int, seed: int, progress: bool, method: str,
                 factory=None) -> CaseRun:
    from planners.agents.control import RegionController, format_move
    from planners.online.loop import OnlineMember

    env = gymnasium.make(f"ltl_envs/{name}-v0", max_episode_steps=steps)
    u = env.unwrapped
    sc = u.scenario
    ws = sc.workspace
    box: dict = {}
    clock_steps = [0]

    def reset(seed):
        obs, info = env.reset(seed=seed)
        state = obs["state"]
        region = ws.region_names[start_region(ws, state[:2])]
        ctl = RegionController(ws, u.sim.robots[0], rule=getattr(getattr(u, "membership", None), "rule", "center"))
        inside = ctl.start(state) >= 0
        n_call, t_call = SINGLE_CALLS
        m = OnlineMember("robot", sc.task, u.initial_belief(), region, ctl, transfer=False,
                         clock=lambda: clock_steps[0] * u.dt, factory=factory, alpha=SINGLE_ALPHA,
                         gamma=SINGLE_GAMMA, method=method, n_call=n_call, t_call=t_call)
        m.entered_first = inside
        m.observe(info, 0)
        box["m"], box["ctl"] = m, ctl
        return obs, {"robot": info}

    def act(obs, infos):
        m, ctl = box["m"], box["ctl"]
        state = obs["state"]
        move = m.act(state, ctl.region(state))
        obs, _, term, trunc, info = env.step(format_move(env.action_space, move))
        clock_steps[0] += 1
        m.observe(info, clock_steps[0])
        return obs, {"robot": info}, term or trunc

    truth = {"robot": Belief.from_workspace(ws, float(sc.robot.radius))}
    senses = {"robot": _senses(ws, sc.knowledge)}
    out = _drive(name, env, reset, act, lambda: {"robot": box["m"]}, truth, senses,
                 {"robot": ("robot", sc.task)}, steps, replans, seed, progress)
    env.close()
    return out


def team_kind(robot) -> str:
    """``aerial`` for a robot whose task mentions no-fly zones, else ``ground`` (Sec. 4.2)."""
    return "aerial" if "nfly" in (robot.task.combined or "") else "ground"


def _team_case(transfer: bool, steps: int, replans: int, seed: int, progress: bool, method: str,
               factory=None, env_kwargs: dict | None = None) -> CaseRun:
    env = parallel_env("aerial_ground_v0", max_cycles=steps, **(env_kwargs or {}))
    sc = env.scenario
    ws = sc.workspace
    kinds = {r.name: team_kind(r) for r in sc.robots}

    class Agent(TeamPlannerAgent):
        _planner_factory = factory

    agent = Agent(env, alpha=TEAM_ALPHA, gamma=TEAM_GAMMA, method=method, online=True, transfer=transfer,
                  n_call={a: TEAM_CALLS[k][0] for a, k in kinds.items()},
                  t_call={a: TEAM_CALLS[k][1] for a, k in kinds.items()})

    def reset(seed):
        obs, infos = env.reset(seed=seed)
        agent.reset(obs, infos)
        return obs, infos

    def act(obs, infos):
        obs, _, _, _, infos = env.step(agent.act(obs, infos))
        if env.agents:
            return obs, infos, False
        agent.act(obs, infos)  # the last infos: let the agents take them in
        return obs, infos, True

    truth = {r.name: Belief.from_workspace(ws, float(r.spec.radius)) for r in sc.robots}
    senses = {r.name: _senses(ws, r.knowledge, r.blind_to) for r in sc.robots}
    tasks = {r.name: (kinds[r.name], r.task) for r in sc.robots}
    label = "aerial_ground" + ("" if transfer else "_no_transfer")
    out = _drive(label, env, reset, act, lambda: agent.members, truth, senses, tasks, steps, replans,
                 seed, progress)
    env.close()
    return out


def run_case(case: str, *, steps: int, replans: int, seed: int, progress: bool = True,
             method: str = "full", factory=None) -> CaseRun:
    """One case of :data:`CASES` for ``steps`` env steps (or until the episode ends)."""
    if case in ("aerial_ground", "aerial_ground_no_transfer"):
        return _team_case(case == "aerial_ground", steps, replans, seed, progress, method, factory)
    return _single_case(case, steps, replans, seed, progress, method, factory)


# ---------------------------------------------------------------------------------------- figures
def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def _max(xs):
    xs = [x for x in xs if x is not None]
    return max(xs) if xs else None


def _summary(run: CaseRun) -> list:
    rev_s, upd_s, full_s, ev_n, n_rev, n_opt = [], [], [], 0, 0, 0
    for r in run.agents.values():
        for e, fs in zip(r.members.events, r.full_s):
            ev_n += 1
            revised = bool(getattr(e.revision, "revised", False))
            reopt = bool(getattr(e.revision, "reoptimised", False))
            n_rev += revised
            n_opt += reopt
            if revised and not reopt:
                rev_s.append(e.seconds)
            elif not reopt:
                upd_s.append(e.seconds)
            if fs is not None:
                full_s.append(fs)
    known = [r.known_step for r in run.agents.values()]
    n_known = sum(k is not None for k in known)
    task_known = [r.task_known_step for r in run.agents.values()]
    n_task_known = sum(k is not None for k in task_known)
    last_task = max((k for k in task_known if k is not None), default=None)
    last_known = max((k for k in known if k is not None), default=None)
    hard = [r.visits_after.get("hard") for r in run.agents.values() if r.known_step is not None]
    soft = [r.visits_after.get("soft") for r in run.agents.values()
            if r.known_step is not None and "soft" in r.visits_after]
    pk = [r for r in run.agents.values() if r.plan_known_step is not None]
    last_pk = max((r.plan_known_step for r in pk), default=None)
    hard_pk = [r.visits_plan.get("hard") for r in pk]
    soft_pk = [r.visits_plan.get("soft") for r in pk if "soft" in r.visits_plan]
    hard_all = [r.visits_all.get("hard") for r in run.agents.values() if "hard" in r.visits_all]
    soft_all = [r.visits_all.get("soft") for r in run.agents.values() if "soft" in r.visits_all]
    fell = sum(1 for r in run.agents.values() if r.members.history[-1][1] < r.members.history[0][1])
    mr, mu, mf = _median(rev_s), _median(upd_s), _median(full_s)
    ms = lambda x: None if x is None else 1000.0 * x  # noqa: E731
    return [run.case, len(run.agents), run.steps, ev_n, n_rev, n_opt, ms(mr), ms(_max(rev_s)), ms(mu),
            ms(_max(upd_s)), ms(mf), ms(_max(full_s)), (mf / mr) if mr and mf else None,
            (mf / mu) if mu and mf else None, statistics.mean(r.messages for r in run.agents.values()),
            f"{n_known}/{len(run.agents)}", None if last_known is None else last_known * run.dt,
            f"{n_task_known}/{len(run.agents)}", None if last_task is None else last_task * run.dt,
            min(hard) if hard else None, min(soft) if soft else None,
            f"{len(pk)}/{len(run.agents)}", None if last_pk is None else last_pk * run.dt,
            min(hard_pk) if hard_pk else None, min(soft_pk) if soft_pk else None,
            min(hard_all) if hard_all else None, min(soft_all) if soft_all else None,
            sum(r.violation for r in run.agents.values()), f"{fell}/{len(run.agents)}"]


_COLUMNS = ["case", "robots", "steps", "observes", "revisions", "reopts", "rev med ms", "rev max ms",
            "upd med ms", "upd max ms", "full med ms", "full max ms", "rev x", "upd x", "msgs", "known",
            "known s", "task kn", "task kn s", "hard", "soft", "plan kn", "plan kn s", "hard pk", "soft pk",
            "hard all", "soft all", "viol", "cost fell"]
_WIDTHS = [27, 7, 7, 9, 10, 7, 11, 11, 11, 11, 12, 12, 8, 8, 7, 7, 9, 9, 11, 6, 6, 8, 10, 8, 8, 9, 9, 5, 10]


def plot_costs(run: CaseRun, path: Path) -> Path:
    """Plan total cost over simulated time per robot, one panel per robot kind (Fig. 4.9/4.10)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = sorted({r.kind for r in run.agents.values()})
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.5 * len(kinds), 3.6), squeeze=False)
    end = run.steps * run.dt
    for ax, kind in zip(axes[0], kinds):
        for r in run.agents.values():
            if r.kind != kind:
                continue
            hist = r.members.history
            xs = [t for t, _ in hist] + [end]
            ys = [c for _, c in hist] + [hist[-1][1]]
            ax.step(xs, ys, where="post", label=r.agent, lw=1.2)
        costs = [c for r in run.agents.values() if r.kind == kind for _, c in r.members.history if c > 0]
        if costs and max(costs) > 100 * min(costs):  # α-weighted relaxations dwarf the motion costs
            ax.set_yscale("log")
        ax.set_xlabel("time (simulated s)")
        ax.set_ylabel("plan total cost")
        ax.set_title(f"{run.case}: {kind}")
        ax.grid(alpha=0.3)
        if sum(r.kind == kind for r in run.agents.values()) <= 10:
            ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


def _write_details(runs: list[CaseRun], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "online_agents.csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "agent", "kind", "observes", "revisions", "reopts", "messages_received", "replies_used",
                    "known_step", "known_s", "task_known_step", "hard_visits_after", "soft_visits_after", "hard_visits",
                    "soft_visits", "plan_known_step", "plan_known_steps", "hard_visits_plan_known",
                    "soft_visits_plan_known", "violation",
                    "first_cost", "last_cost", "plans"])
        for run in runs:
            for r in run.agents.values():
                evs, h = r.members.events, r.members.history
                w.writerow([run.case, r.agent, r.kind, len(evs), sum(bool(e.revision.revised) for e in evs),
                            sum(bool(e.revision.reoptimised) for e in evs), r.messages, r.members.replies_used,
                            r.known_step, None if r.known_step is None else r.known_step * run.dt,
                            r.task_known_step,
                            r.visits_after.get("hard"), r.visits_after.get("soft"), r.visits_all.get("hard"),
                            r.visits_all.get("soft"), r.plan_known_step, r.plan_known_steps,
                            r.visits_plan.get("hard"), r.visits_plan.get("soft"), r.violation,
                            h[0][1], h[-1][1], len(h)])
    with atomic_path(out / "online_events.csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "agent", "step", "time_s", "revised", "reoptimised", "valid", "observe_s",
                    "full_replan_s", "plan_cost", "full_replan_cost", "replies"] + [f"{k}_s" for k in PHASES])
        for run in runs:
            for r in run.agents.values():
                for e, fs, fc in zip(r.members.events, r.full_s, r.full_cost):
                    rv = e.revision
                    w.writerow([run.case, r.agent, e.step, e.time, bool(rv.revised), bool(rv.reoptimised),
                                bool(getattr(rv, "valid", True)), e.seconds, fs, getattr(rv, "cost", None), fc,
                                e.replies] + [(getattr(rv, "phases", None) or {}).get(k) for k in PHASES])


PHASES = ("update", "product", "validate", "repair", "adopt")


def _phase_rows(run: CaseRun) -> list[list]:
    """Median ms per phase of ``OnlinePlanner.observe`` (``Revision.phases``), for the revisions
    and for the updates (observes that neither revised nor re-optimised), and the median total."""
    groups: dict[str, list] = {"revision": [], "update": []}
    for r in run.agents.values():
        for e in r.members.events:
            rv = e.revision
            ph = getattr(rv, "phases", None)
            if not ph or rv.reoptimised:
                continue
            groups["revision" if rv.revised else "update"].append((ph, e.seconds))
    rows = []
    for kind, xs in groups.items():
        if not xs:
            continue
        rows.append([run.case, kind, len(xs)] + [1000.0 * statistics.median(ph[k] for ph, _ in xs) for k in PHASES]
                    + [1000.0 * statistics.median(sec for _, sec in xs)])
    return rows


def _agent_rows(run: CaseRun) -> list[list]:
    rows = []
    for r in run.agents.values():
        evs, h = r.members.events, r.members.history
        rows.append([run.case, r.agent, r.kind, len(evs), sum(bool(e.revision.revised) for e in evs),
                     sum(bool(e.revision.reoptimised) for e in evs), r.messages,
                     None if r.known_step is None else r.known_step * run.dt,
                     None if r.task_known_step is None else r.task_known_step * run.dt,
                     r.visits_after.get("hard"), r.visits_after.get("soft"),
                     None if r.plan_known_step is None else r.plan_known_step * run.dt,
                     r.visits_plan.get("hard"), r.visits_plan.get("soft"), r.visits_all.get("hard"),
                     r.visits_all.get("soft"), r.violation, h[0][1], h[-1][1]])
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks online", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=0)
    parser.add_argument("--case", nargs="+", choices=CASES, default=list(CASES))
    parser.add_argument("--steps", type=int, default=None,
                        help="env steps per case (default: each env's episode length; --quick: 40)")
    parser.add_argument("--replans", type=int, default=None,
                        help="full re-plans timed per robot (default: all; --quick: 2)")
    parser.add_argument("--method", choices=["full", "on-the-fly"], default="full")
    parser.add_argument("--quick", action="store_true", help="short episodes (CI smoke test)")
    parser.add_argument("--no-progress", action="store_true", help="no tqdm bars")
    parser.add_argument("--phases", action="store_true",
                        help="also print the median time of each phase of observe (Revision.phases)")
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    write = any(a == "--out" or a.startswith("--out=") for a in argv)
    if args.steps is not None and args.steps < 1:
        parser.error("--steps must be at least 1")
    if args.replans is not None and args.replans < 0:
        parser.error("--replans must be at least 0")
    replans = args.replans if args.replans is not None else (2 if args.quick else 10**9)
    print(header("online", seed=args.seed) + f"   method {args.method}" + ("   quick" if args.quick else ""))
    table = Table(_COLUMNS, widths=_WIDTHS)
    table.print_header()
    runs = []
    for case in args.case:
        steps = args.steps or (40 if args.quick else _episode_steps(case))
        run = run_case(case, steps=steps, replans=replans, seed=args.seed, progress=not args.no_progress,
                       method=args.method)
        runs.append(run)
        table.add(_summary(run))
    print()
    agents = Table(["case", "agent", "kind", "observes", "revisions", "reopts", "msgs", "known s", "task kn s",
                    "hard", "soft", "plan kn s", "hard pk", "soft pk", "hard all", "soft all", "viol", "first cost",
                    "last cost"],
                   widths=[27, 10, 8, 9, 10, 7, 7, 9, 11, 6, 6, 10, 8, 8, 9, 9, 6, 11, 11])
    agents.print_header()
    for run in runs:
        for row in _agent_rows(run):
            agents.add(row)
    if args.phases:
        print()
        phases = Table(["case", "observe", "n"] + [f"{k} ms" for k in PHASES] + ["total ms"],
                       widths=[27, 9, 5, 10, 11, 12, 10, 9, 10])
        phases.print_header()
        for run in runs:
            for row in _phase_rows(run):
                phases.add(row)
    table.write_csv(args.csv)
    if write:
        table.write_csv(args.out / "online.csv")
        _write_details(runs, args.out)
        for run in runs:
            print(f"figure {plot_costs(run, args.out / f'online_{run.case}.png')}")
    return 0


def _episode_steps(case: str) -> int:
    """The env's own episode length for ``case``."""
    if case.startswith("aerial_ground"):
        from ltl_envs.multiagent import parallel_env

        env = parallel_env("aerial_ground_v0")
        n = env.max_cycles
        env.close()
        return n
    return load_scenario(case).max_episode_steps


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
