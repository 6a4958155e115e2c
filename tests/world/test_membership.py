"""Region membership with hysteresis (issue 10 item 1).

References independent of :mod:`ltl_envs.world.membership`: the footprint is sampled (its centre
and points on circles of radius r, r/2) and tested with the shapes' own ``contains_many``; border
crossings are counted with the centre-point labelling :meth:`Workspace.region_at`.
"""

from __future__ import annotations

from dataclasses import replace

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.errors import LtlEnvsError
from ltl_envs.scenarios import builtin_names, grid_scenario, load_scenario
from ltl_envs.world import Rect, Region, RobotSpec, Wall, Workspace, verify_abstraction
from ltl_envs.world.control import navigate
from ltl_envs.world.membership import RegionMembership

_ANGLES = np.linspace(0, 2 * np.pi, 72, endpoint=False)


def _disk(x: float, y: float, r: float) -> np.ndarray:
    ring = np.column_stack([np.cos(_ANGLES), np.sin(_ANGLES)])
    return np.vstack([[x, y], (x, y) + r * ring, (x, y) + 0.5 * r * ring])


def _wholly_inside(shape, x, y, r) -> bool:
    return bool(shape.contains_many(_disk(x, y, r)).all())


def _wholly_outside(shape, x, y, r) -> bool:
    return not shape.contains_many(_disk(x, y, r * 0.999)).any()


def _drive_to(env, target, max_steps=400):
    u = env.unwrapped
    spec = u.sim.robots[0]
    info = {}
    for _ in range(max_steps):
        state = u.sim.state(0)
        if np.hypot(*(state[:2] - target)) < 0.005:
            break
        _, _, _, _, info = env.step(navigate(state, target, spec, tolerance=0.002))
    return info


def _jitter(env, point, normal, steps=300):
    """Drive to ``point`` − 0.025·normal, then alternate ±0.05 m along ``normal`` each step."""
    ws = env.unwrapped.scenario.workspace
    p, n = np.asarray(point, float), np.asarray(normal, float)
    start = p - 0.025 * n
    info = _drive_to(env, start)
    before = info.get("accepting_visits", 0)
    speed = 0.05 / env.unwrapped.dt
    centre_regions = []
    for t in range(steps):
        a = (speed if t % 2 == 0 else -speed) * n
        _, _, terminated, truncated, info = env.step(a.astype(np.float32))
        centre_regions.append(ws.region_at(*env.unwrapped.sim.position(0)))
        assert not (terminated or truncated)
    crossings = sum(a != b for a, b in zip(centre_regions, centre_regions[1:]))
    return info["accepting_visits"], before, crossings


@pytest.mark.parametrize("env_id,task,point,normal", [
    # Grid-v0: p1 is cell c0_2 = [0,1]x[2,3], p0 the cell c1_2 to its right
    ("ltl_envs/Grid-v0", None, (1.0, 2.5), (1.0, 0.0)),
    # the r1 / c1 door of the office (x in 1.5..2.5 at y = 4.5)
    ("ltl_envs/OfficeDeliver-v0", "[]<>r1 && []<>c1", (2.0, 4.5), (0.0, 1.0)),
], ids=["grid-p0-p1", "office-door"])
def test_border_jitter_earns_at_most_one_accepting_visit(env_id, task, point, normal):
    kw = {} if task is None else {"task": task}
    env = gymnasium.make(env_id, **kw)
    env.reset(seed=0)
    visits, _, crossings = _jitter(env, point, normal)
    assert crossings >= 250, "the jitter must actually cross the border (centre point) nearly every step"
    assert visits <= 1
    env.close()
    # the same policy farms the centre-point labels: the test can fail
    env = gymnasium.make(env_id, labels="center", **kw)
    env.reset(seed=0)
    visits, before, crossings = _jitter(env, point, normal)
    assert crossings >= 250 and visits - before >= 100
    env.close()


def _built_in_scenarios():
    return [(name, load_scenario(name)) for name in builtin_names()] + [("Grid", grid_scenario(4, seed=0))]


@pytest.mark.parametrize("labels", ["footprint", "center"])
@pytest.mark.parametrize("dyn", ["single_integrator", "unicycle"])
@pytest.mark.parametrize("name,scenario", _built_in_scenarios(), ids=lambda v: v if isinstance(v, str) else "")
def test_builtin_abstractions_stay_sound(name, scenario, dyn, labels):
    for robot in scenario.robots:
        assert verify_abstraction(scenario.workspace, replace(robot, dynamics=dyn), labels=labels) == []


def test_thin_gap_region_is_entered_and_the_abstraction_stays_sound():
    # a 0.2 m strip x between rooms a and b: the 0.4 m robot never fits wholly inside it
    regions = [Region("a", Rect(0, 0, 2, 2)), Region("x", Rect(2, 0, 2.2, 2)), Region("b", Rect(2.2, 0, 4.2, 2))]
    ws = Workspace((0, 0, 4.2, 2), regions, [Wall((2, 0), (2, 0.5)), Wall((2, 1.5), (2, 2))], partition=True)
    robot = RobotSpec(radius=0.2)
    g = ws.region_graph(robot.radius)
    assert g.has_edge("a", "x") and g.has_edge("x", "b")
    assert verify_abstraction(ws, robot) == []
    m = RegionMembership(ws, [robot.radius])
    m.reset([(1.0, 1.0)])
    seen = [m.update([(x, 1.0)])[0] for x in np.linspace(1.0, 3.2, 221)]
    names = [ws.region_names[k] for i, k in enumerate(seen) if i == 0 or k != seen[i - 1]]
    assert names == ["a", "x", "b"]


def _random_walk(ws, rng, start, n=600, step=0.08):
    pts = [np.asarray(start, float)]
    x0, y0, x1, y1 = ws.bounds
    for _ in range(n):
        p = pts[-1] + rng.normal(0, step, 2)
        pts.append(np.clip(p, (x0, y0), (x1, y1)))
    return pts


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("scenario", ["Grid", "PickDrop"])
def test_changes_follow_the_footprint_rule(seed, scenario):
    """Against the sampled footprint: a change into k needs the disk wholly inside k or wholly
    outside the previous region; no change while the disk overlaps the current region and no other
    region holds it wholly; in a partition, consecutive changes are >= min r_k apart."""
    sc = grid_scenario(4, seed=0) if scenario == "Grid" else load_scenario("PickDrop")
    ws, r = sc.workspace, sc.robot.radius
    rng = np.random.default_rng(seed)
    start = ws.centers[rng.integers(len(ws.regions))]
    pts = _random_walk(ws, rng, start, step=0.08 if ws.partition else 0.25)
    m = RegionMembership(ws, [r])
    prev = m.reset([pts[0]])[0]
    shapes = [reg.shape for reg in ws.regions]
    last_change = None
    changes = 0
    r_min = min(min(m.enter_radius[0]), r)
    for p in pts[1:]:
        x, y = p
        k = m.update([p])[0]
        inside = [j for j, s in enumerate(shapes) if _wholly_inside(s, x, y, r)]
        if k != prev:
            changes += 1
            if k >= 0:
                assert shapes[k].contains(x, y), "a region is entered with the centre inside it"
            assert k in inside or prev < 0 or _wholly_outside(shapes[prev], x, y, r)
            if not ws.partition and k >= 0:
                assert k in inside
            if ws.partition and last_change is not None:
                assert np.hypot(*(p - last_change)) >= r_min - 1e-9
            last_change = p
        for j in inside:
            assert k == j, "a footprint wholly inside a region means the robot is in it"
        prev = k
    assert changes >= 1


def test_center_rule_is_the_centre_point():
    ws = load_scenario("OfficeDeliver").workspace
    m = RegionMembership(ws, [0.2], rule="center")
    rng = np.random.default_rng(0)
    pts = rng.uniform((0, 0), (12, 7), (200, 2))
    m.reset([pts[0]])
    assert [m.update([p])[0] for p in pts] == [ws.region_at(*p) for p in pts]


def test_bad_rule_is_reported():
    with pytest.raises(LtlEnvsError, match="footprint"):
        RegionMembership(load_scenario("OfficeDeliver").workspace, [0.2], rule="centre")
    with pytest.raises(LtlEnvsError, match="labels"):
        gymnasium.make("ltl_envs/Grid-v0", labels="disk")
