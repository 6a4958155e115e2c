"""Simulation: collisions stop robots, determinism, dynamics, action clipping."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ltl_envs.errors import InvalidActionError, ParameterError
from ltl_envs.world import RobotSpec, Simulation

DYNAMICS = ["single_integrator", "unicycle"]
# a contact is found after the step that makes it, so a robot may overlap a wall by at most one
# step of motion (max_speed * dt) before the push-out removes the overlap
STEP = 1.0 * 0.1


def _drive(sim, action, steps):
    traj = []
    for _ in range(steps):
        sim.step(np.asarray(action, dtype=np.float32)[None, :])
        traj.append(sim.states()[0])
    return np.array(traj)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_robot_stops_at_interior_wall(office, dyn):
    # r1 is [0,4]x[4.5,7]; the wall x = 4 separates it from r2
    spec = RobotSpec(start=(3.0, 5.75), heading=0.0, dynamics=dyn)
    sim = Simulation(office, [spec])
    action = (1.0, 0.0)
    traj = _drive(sim, action, 100)
    limit = 4.0 - 0.025 - spec.radius
    assert (traj[:, 0] <= limit + STEP).all()
    assert (traj[-20:, 0] <= limit + 0.002).all()  # the overlap is pushed out
    assert traj[-1, 0] == pytest.approx(limit, abs=0.02)  # and it did reach the wall
    # every step: 0.1 m east in free space, then held at the wall; y and the label unchanged
    free = 3.0 + 0.1 * np.arange(1, 101) <= limit
    np.testing.assert_allclose(traj[free, 0], 3.0 + 0.1 * np.arange(1, 101)[free], atol=1e-9)
    assert (traj[~free, 0] >= limit - 0.002).all()
    np.testing.assert_allclose(traj[:, 1], 5.75, atol=1e-6)
    assert all(office.label_at(x, y) == {"r1"} for x, y, _ in traj)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_robot_stops_at_boundary_and_slides(office, dyn):
    spec = RobotSpec(start=(1.0, 6.0), heading=math.pi / 2, dynamics=dyn)
    sim = Simulation(office, [spec])
    traj = _drive(sim, (1.0, 0.0) if dyn == "unicycle" else (0.3, 1.0), 100)
    assert (traj[:, 1] <= 7.0 - 0.025 - spec.radius + STEP).all()
    assert (traj[-20:, 1] <= 7.0 - 0.025 - spec.radius + 0.002).all()
    assert all(office.region_at(x, y) == office.region_index("r1") for x, y, _ in traj)


def test_robot_stops_at_obstacle(pickdrop):
    spec = replace(pickdrop.robot, start=(-3.0, 0.0))
    sim = Simulation(pickdrop.workspace, [spec])
    traj = _drive(sim, (1.0, 0.0), 80)
    d = np.hypot(traj[:, 0], traj[:, 1])
    assert (d >= 1.0 + spec.radius - STEP).all()
    assert (d[-20:] >= 1.0 + spec.radius - 0.002).all()
    assert d[-1] == pytest.approx(1.0 + spec.radius, abs=0.02)


def test_robot_stays_inside_disk_boundary(pickdrop):
    spec = replace(pickdrop.robot, start=(3.5, 0.0))
    traj = _drive(Simulation(pickdrop.workspace, [spec]), (1.0, 0.0), 60)
    d = np.hypot(traj[:, 0], traj[:, 1])
    assert (d <= 5.0 - 0.025 - spec.radius + STEP).all()  # every step
    assert (d[-20:] <= 5.0 - 0.025 - spec.radius + 0.002).all()
    assert d[-1] == pytest.approx(5.0 - 0.025 - spec.radius, abs=0.02)


def test_robots_collide_with_each_other(office):
    a = RobotSpec(name="a", start=(1.0, 3.5))
    b = RobotSpec(name="b", start=(3.0, 3.5))
    sim = Simulation(office, [a, b])
    gaps = []
    for _ in range(60):
        sim.step(np.array([[1.0, 0.0], [-1.0, 0.0]]))
        s = sim.states()
        gaps.append(math.dist(s[0, :2], s[1, :2]))
    assert min(gaps) >= a.radius + b.radius - 2 * STEP
    assert all(g >= a.radius + b.radius - 0.002 for g in gaps[-20:])
    assert gaps[-1] == pytest.approx(a.radius + b.radius, abs=0.02)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_same_actions_same_states(office, dyn):
    spec = RobotSpec(start=(2.0, 5.75), dynamics=dyn)
    actions = np.random.default_rng(0).uniform(spec.action_low, spec.action_high, size=(500, 1, 2))
    runs = []
    for _ in range(2):
        sim = Simulation(office, [spec])
        states = []
        for a in actions:
            sim.step(a)
            states.append(sim.states())
        runs.append(np.array(states))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_unicycle_turns_then_drives(office):
    spec = RobotSpec(start=(6.0, 3.5), heading=0.0, dynamics="unicycle", max_turn_rate=2.0)
    sim = Simulation(office, [spec], dt=0.1)
    traj = _drive(sim, (0.0, 1.0), 10)  # turn on the spot for 1 s at 1 rad/s
    np.testing.assert_allclose(traj[:, :2], [[6.0, 3.5]] * 10, atol=1e-9)
    assert traj[-1, 2] == pytest.approx(1.0)
    np.testing.assert_allclose(traj[:, 2], 0.1 * np.arange(1, 11), atol=1e-9)  # 0.1 rad every step
    traj = _drive(sim, (0.5, 0.0), 10)  # 0.5 m along heading 1 rad, 0.05 m every step
    k = np.arange(1, 11)[:, None]
    np.testing.assert_allclose(traj[:, :2], [6.0, 3.5] + 0.05 * k * [math.cos(1.0), math.sin(1.0)], atol=1e-6)
    np.testing.assert_allclose(traj[:, 2], 1.0, atol=1e-9)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_actions_are_clipped(office, dyn):
    spec = RobotSpec(start=(6.0, 3.5), dynamics=dyn, max_speed=0.5, max_turn_rate=1.0)
    sim = Simulation(office, [spec], dt=0.1)
    sim.step(np.array([[100.0, 0.0]]))
    assert sim.position(0) == pytest.approx((6.05, 3.5))
    sim.step(np.array([[0.0, -100.0]]))
    if dyn == "unicycle":
        assert sim.states()[0, 2] == pytest.approx(-0.1)
    else:
        assert sim.position(0) == pytest.approx((6.05, 3.45))


def test_action_bounds():
    si = RobotSpec(max_speed=1.5)
    np.testing.assert_array_equal(si.action_high, np.array([1.5, 1.5], np.float32))
    uni = RobotSpec(dynamics="unicycle", max_speed=1.0, max_turn_rate=2.0)
    np.testing.assert_array_equal(uni.action_low, np.array([-1.0, -2.0], np.float32))
    assert uni.action_high.dtype == np.float32 and uni.action_high.shape == (2,)
    with pytest.raises(ValueError, match="dynamics"):
        RobotSpec(dynamics="car")


def test_states_are_fresh_and_labels(office):
    sim = Simulation(office, [RobotSpec(start=(6.0, 1.0))])
    s = sim.states()
    s[:] = 0.0
    assert sim.states()[0, 0] == 6.0
    assert sim.label(0) == {"r5", "rball"}
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(InvalidActionError, match="finite"):
            sim.step(np.array([[bad, 0.0]]))
    with pytest.raises(InvalidActionError, match=r"shape \(1, 2\)"):
        sim.step(np.zeros((2, 2)))
    with pytest.raises(InvalidActionError):
        sim.step("fast")
    assert sim.states()[0, :2].tolist() == [6.0, 1.0]  # refused actions do not move the robot


@pytest.mark.parametrize("kwargs, field", [
    ({"dt": float("inf")}, "dt"), ({"dt": float("nan")}, "dt"), ({"dt": 0.0}, "dt"), ({"dt": -0.1}, "dt"),
    ({"dt": 11.0}, "dt"), ({"dt": "0.1"}, "dt"), ({"substeps": 0}, "substeps"), ({"substeps": 1.5}, "substeps"),
    ({"substeps": 10**6}, "substeps"), ({"substeps": True}, "substeps"),
])
def test_bad_simulation_parameters(office, kwargs, field):
    with pytest.raises(ParameterError, match=field):
        Simulation(office, [RobotSpec(start=(6.0, 1.0))], **kwargs)


@pytest.mark.parametrize("field, value", [
    ("max_speed", 1e300), ("max_speed", float("inf")), ("max_speed", 0.0), ("max_speed", -1.0),
    ("max_turn_rate", float("nan")), ("max_turn_rate", 1e9), ("radius", 0.0), ("radius", float("inf")),
    ("radius", 1e300), ("sensing_radius", -1.0), ("comm_range", float("inf")), ("heading", float("nan")),
    ("start", (float("nan"), 0.0)), ("start", (1e300, 0.0)), ("start", "r1"), ("max_speed", "fast"),
])
def test_bad_robot_fields_name_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        RobotSpec(**{field: value})


def test_substeps_follow_speed_radius_and_dt(office):
    """The number of substeps keeps every substep's motion within SAFE_FRACTION of the radius."""
    from ltl_envs.world.sim import SAFE_FRACTION

    for dt, speed, radius, dyn in [(0.1, 1.0, 0.2, "single_integrator"), (2.0, 1.0, 0.2, "single_integrator"),
                                   (0.3, 3.0, 0.1, "unicycle"), (10.0, 100.0, 0.2, "unicycle")]:
        spec = RobotSpec(start=(6.0, 1.0), max_speed=speed, radius=radius, dynamics=dyn)
        sim = Simulation(office, [spec], dt=dt, substeps=1)
        reach = speed * dt * (1.0 if dyn == "unicycle" else math.sqrt(2.0))
        assert reach / sim.substeps <= SAFE_FRACTION * radius + 1e-12
        assert sim.substeps == 1 or reach / (sim.substeps - 1) > SAFE_FRACTION * radius
    assert Simulation(office, [RobotSpec(start=(6.0, 1.0))], dt=0.1, substeps=7).substeps == 7
    with pytest.raises(ParameterError, match="substeps"):  # 1e4 m per step with a 1 mm robot
        Simulation(office, [RobotSpec(start=(6.0, 1.0), radius=1e-3, max_speed=100.0)], dt=10.0)


def test_non_convex_obstacle_blocks():
    from ltl_envs.world import Obstacle, Polygon, Rect, Region, Workspace

    ell = Polygon(((2, 0.5), (3, 0.5), (3, 3.5), (2, 3.5), (2, 3), (2.5, 3), (2.5, 1), (2, 1)))
    ws = Workspace((0, 0, 5, 4), [Region("w", Rect(0, 0, 5, 4))], obstacles=[Obstacle("ell", ell)], partition=True)
    sim = Simulation(ws, [RobotSpec(start=(1.0, 2.0))])
    traj = _drive(sim, (1.0, 0.0), 60)
    assert (traj[:, 0] <= 2.5 - 0.2 + STEP).all()
    assert (traj[-20:, 0] <= 2.5 - 0.2 - 0.01 + 0.002).all()
    assert traj[-1, 0] == pytest.approx(2.5 - 0.2 - 0.01, abs=0.01)


# ---------------------------------------------------------------- no tunnelling (issue 8.3)
def _crossings(path: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Brute force: which path pieces (path[k], path[k+1]) touch which segments a[w]-b[w] (closed
    segments, by orientation signs; collinear overlaps count). Shape (len(path) - 1, len(a))."""
    p, q = path[:-1, None, :], path[1:, None, :]

    def orient(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    def within(u, v, c):  # c in the bounding box of u-v
        return ((np.minimum(u[..., 0], v[..., 0]) <= c[..., 0]) & (c[..., 0] <= np.maximum(u[..., 0], v[..., 0]))
                & (np.minimum(u[..., 1], v[..., 1]) <= c[..., 1]) & (c[..., 1] <= np.maximum(u[..., 1], v[..., 1])))

    a, b = np.broadcast_to(a[None], (len(p), *a.shape)), np.broadcast_to(b[None], (len(p), *b.shape))
    p, q = np.broadcast_to(p, a.shape), np.broadcast_to(q, a.shape)
    d1, d2, d3, d4 = orient(a, b, p), orient(a, b, q), orient(p, q, a), orient(p, q, b)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    touch = ((d1 == 0) & within(a, b, p)) | ((d2 == 0) & within(a, b, q)) | \
            ((d3 == 0) & within(p, q, a)) | ((d4 == 0) & within(p, q, b))
    return proper | touch


def _distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Brute force: distance of each point to each segment a[w]-b[w], shape (len(points), len(a))."""
    d = (b - a)[None]
    rel = points[:, None, :] - a[None]
    t = np.clip((rel * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return np.hypot(*(rel - t[..., None] * d).transpose(2, 0, 1))


class _RecordingSpace:
    """Stands in for ``sim.space`` and records robot 0's centre after every physics substep."""

    def __init__(self, space, body) -> None:
        self._space, self._body, self.centres = space, body, []

    def step(self, h: float) -> None:
        self._space.step(h)
        x, y = self._body.position
        self.centres.append((x, y))


def _scenarios():
    from ltl_envs.scenarios import builtin_names, grid_scenario, load_scenario

    return [load_scenario(n) for n in builtin_names()] + [grid_scenario(4, seed=3)]


def test_no_tunnelling_at_max_speed():
    """Every built-in (and Grid), both dynamics, driven at full speed into every wall and obstacle with
    random dt up to MAX_DT: the centre stays inside the bounds, outside every obstacle, never crosses a
    wall's centre line between consecutive positions (after every physics substep: one step of a long
    dt may legitimately slide along walls and through a door), and overlaps a wall by at most one
    substep of motion."""
    from ltl_envs.world.sim import MAX_DT, SAFE_FRACTION

    scenarios = _scenarios()
    rng = np.random.default_rng(8)
    total = 0
    per_run = 10_000 // (len(scenarios) * len(DYNAMICS) * 2) + 1
    for sc in scenarios:
        ws = sc.workspace
        wa = np.array([w.a for w in ws.all_walls], float)
        wb = np.array([w.b for w in ws.all_walls], float)
        surface = np.array([w.thickness / 2 for w in ws.all_walls])
        targets = [tuple(m) for m in (wa + wb) / 2]
        targets += [o.shape.centroid for o in ws.obstacles]
        for dyn in DYNAMICS:
            for _ in range(2):
                dt = float(np.exp(rng.uniform(math.log(0.05), math.log(MAX_DT))))
                if rng.random() < 0.25:
                    dt = MAX_DT
                spec = replace(sc.robots[0], dynamics=dyn)
                sim = Simulation(ws, [spec], dt=dt)
                rec = sim.space = _RecordingSpace(sim.space, sim._bodies[0])
                r = spec.radius
                prev = sim.state(0)
                order = rng.permutation(len(targets))
                steps_each = -(-per_run // len(targets))
                for t in order:
                    tx, ty = targets[t]
                    for _ in range(steps_each):
                        x, y, th = prev
                        ang = math.atan2(ty - y, tx - x) + rng.normal(0.0, 0.3)
                        if dyn == "single_integrator":  # full speed: the larger component at its bound
                            c, s = math.cos(ang), math.sin(ang)
                            scale = spec.max_speed / max(abs(c), abs(s))
                            action = (c * scale, s * scale)
                        else:
                            err = (ang - th + math.pi) % (2 * math.pi) - math.pi
                            action = (spec.max_speed, max(-spec.max_turn_rate, min(spec.max_turn_rate, err / dt)))
                        rec.centres = [(prev[0], prev[1])]
                        sim.step(np.array([action]))
                        cur = sim.state(0)
                        total += 1
                        assert np.isfinite(cur).all()
                        assert len(rec.centres) == sim.substeps + 1
                        assert rec.centres[-1] == (cur[0], cur[1])
                        path = np.array(rec.centres)
                        where = (sc.name, dyn, dt, cur)
                        assert all(ws.inside(x, y) for x, y in path[1:]), where
                        for o in ws.obstacles:
                            assert not o.shape.contains_many(path[1:]).any(), (*where, o.name)
                        assert not _crossings(path, wa, wb).any(), where
                        # overlap with a wall's surface: at most one substep of motion
                        assert (_distances(path[1:], wa, wb) >= surface + r * (1 - SAFE_FRACTION) - 1e-6).all(), where
                        prev = cur
    assert total >= 10_000


@pytest.mark.parametrize("dt", [0.3, 2.0, 10.0])
def test_robots_do_not_pass_through_each_other(office, dt):
    """Head-on at full speed with long steps: after every substep the centres keep apart by at least
    the radii sum less both robots' substep motion, and they never swap sides."""
    from ltl_envs.world.sim import SAFE_FRACTION

    a = RobotSpec(name="a", start=(5.0, 3.5))
    b = RobotSpec(name="b", start=(7.0, 3.5))
    sim = Simulation(office, [a, b], dt=dt)
    gaps, order = [], []

    class Record:
        def __init__(self, space):
            self.space = space

        def step(self, h):
            self.space.step(h)
            (xa, ya), (xb, yb) = sim._bodies[0].position, sim._bodies[1].position
            gaps.append(math.hypot(xb - xa, yb - ya))
            order.append(xb - xa)

    sim.space = Record(sim.space)
    for _ in range(20):
        sim.step(np.array([[1.0, 0.0], [-1.0, 0.0]]))
    assert len(gaps) == 20 * sim.substeps
    assert min(gaps) >= a.radius + b.radius - 2 * SAFE_FRACTION * a.radius - 1e-9
    assert min(order) > 0
