"""Issue 8's hostile inputs: the ``hostile`` suite's cases (:data:`CASES`) and the inputs they are
made of, which ``tests/scenarios/test_hostile.py`` reads too (:data:`BASE_TOML`,
:func:`toml_with`, :func:`latin1_toml`, :func:`deep_toml`, :func:`deep_json`,
:func:`write_extends_chain`, :data:`SECRET_TOML`, :data:`BOWTIE`, :func:`circle_polygon`,
:func:`lattice_robots`).

A case is ``(name, entry point, how)``: ``how`` is a function ``c_*(tmp) -> str`` run in a child
process by :mod:`benchmarks.suites.hostile.runner` (it returns the result it checked, or raises:
a member of the ``LtlEnvsError`` family is a refusal, :class:`Unrefused` an input that went
through), or an argv builder of an ``ltl-envs`` command. The case functions import what their
entry point needs inside themselves, on purpose: each runs in a fresh process under an
address-space limit, and the module-level imports here are only the standard library's, so a
case's peak RSS is that of its own entry point (the first case measures the floor).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

__all__ = ["CASES", "Unrefused", "BASE_TOML", "SECRET_TOML", "BOWTIE", "toml_with", "latin1_toml", "deep_toml",
           "deep_json", "write_extends_chain", "circle_polygon", "lattice_robots"]


# ---- helpers used inside the child --------------------------------------------------------------

#: a well-formed one-region scenario, the base the hostile scenario files are made from
BASE_TOML = """\
name = "B"
[workspace]
bounds = [0.0, 0.0, 10.0, 10.0]
regions = [{ name = "a", rect = [0.0, 0.0, 10.0, 10.0] }]
[[robots]]
start = [5.0, 5.0]
[task]
formula = "<>a"
"""
#: a file outside the scenario's folder that ``extends`` must not read (nor echo)
SECRET_TOML = 'password = "hunter2"\n[workspace]\nkey = 1\n'
#: a self-intersecting polygon whose signed area is not 0 (not caught by the zero-area check)
BOWTIE = [[1, 1], [5, 5], [5, 1], [1, 5], [0.5, 3]]


def toml_with(line: str) -> str:
    """:data:`BASE_TOML` with ``line`` after its name (e.g. a 401-digit ``max_episode_steps``)."""
    return BASE_TOML.replace('name = "B"', f'name = "B"\n{line}')


def latin1_toml() -> bytes:
    """:data:`BASE_TOML` named ``Bé``, encoded as Latin-1 (not UTF-8)."""
    return BASE_TOML.replace('"B"', '"Bé"').encode("latin-1")


def deep_toml(depth: int) -> str:
    """:data:`BASE_TOML` plus an array nested ``depth`` levels deep."""
    return BASE_TOML + "x = " + "[" * depth + "]" * depth + "\n"


def deep_json(depth: int) -> str:
    """A scenario whose workspace is a table nested ``depth`` levels deep."""
    return '{"name": "B", "workspace": ' + '{"a": ' * depth + "1" + "}" * depth + "}"


def write_extends_chain(folder: Path, n: int) -> Path:
    """``f0.toml`` (:data:`BASE_TOML`) .. ``f<n-1>.toml``, each extending the one before; the last."""
    (folder / "f0.toml").write_text(BASE_TOML)
    for k in range(1, n):
        (folder / f"f{k}.toml").write_text(f'extends = "f{k - 1}.toml"\n')
    return folder / f"f{n - 1}.toml"


def circle_polygon(n: int, r: float = 4.0) -> list[list[float]]:
    """A regular ``n``-gon of radius ``r`` around (5, 5)."""
    return [[5 + r * math.cos(2 * math.pi * k / n), 5 + r * math.sin(2 * math.pi * k / n)] for k in range(n)]


def lattice_robots(n: int, **extra) -> list[dict]:
    """``n`` robots ``r0``.. of radius 0.02 on a 0.1 m lattice (99 a row) in [0, 10]², each with ``extra``."""
    return [{"name": f"r{k}", "start": [0.05 + (k % 99) * 0.1, 0.05 + (k // 99) * 0.1], "radius": 0.02, **extra}
            for k in range(n)]


def _scenario(workspace: dict | None = None, **top) -> dict:
    data = {"name": "H", "workspace": workspace or {"bounds": [0, 0, 10, 10], "regions": [
        {"name": "a", "rect": [0, 0, 10, 10]}]}, "robots": [{"start": [5.0, 5.0]}], "task": {"formula": "<>a"}}
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key].update(value)
        else:
            data[key] = value
    return data


def _write(tmp: Path, name: str, data) -> Path:
    p = tmp / name
    if isinstance(data, bytes):
        p.write_bytes(data)
    elif isinstance(data, str):
        p.write_text(data)
    else:
        p.write_text(json.dumps(data))
    return p


def _fts(props):
    """A two-node FTS: 's' unlabelled, 'g' labelled with every proposition."""
    import networkx as nx

    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "g", 1.0), ("g", "s", 1.0), ("g", "g", 1.0), ("s", "s", 1.0)])
    g.nodes["s"]["label"] = frozenset()
    g.nodes["g"]["label"] = frozenset(props)
    return g


def _summary(buchi) -> str:
    return f"{buchi.n_states} states"


_F14 = " & ".join(f"F p{i}" for i in range(1, 15))
_FG10 = " & ".join(f"(F p{i} | G q{i})" for i in range(10))
_GRID = {"n": 6, "n_labels": 20, "seed": 0}


def _fs(k):
    return " & ".join(f"F p{i}" for i in range(k))


def _hoa(body_guard: str, n_ap: int) -> str:
    aps = " ".join(f'"p{i}"' for i in range(n_ap))
    return (f"HOA: v1\nStates: 1\nStart: 0\nAP: {n_ap} {aps}\nAcceptance: 1 Inf(0)\n--BODY--\n"
            f"State: 0 {{0}}\n[{body_guard}] 0\n--END--\n")


def _never(guard: str) -> str:
    return "never {\naccept_init:\n\tif\n\t:: " + guard + " -> goto accept_init\n\tfi;\n}\n"


class Unrefused(AssertionError):
    """A hostile input that should have been refused went through (the text says what happened)."""


# ---- the cases: python cases return a result string (asserting it is right) or raise -----------

def c_bare_import(tmp):
    import gymnasium  # noqa: F401
    import networkx  # noqa: F401
    import numpy  # noqa: F401
    import pymunk  # noqa: F401

    import ltl_envs.envs  # noqa: F401
    import planners  # noqa: F401
    status = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines() if ":" in line)
    vm = int(status.get("VmSize", "0 kB").split()[0]) / 1024
    return f"ltl_envs(.envs), planners, numpy, pymunk, gymnasium, networkx: address space {vm:.0f} MB of the limit"


def c_translate_f14(tmp, backend="own"):
    from ltl_envs.logic import translate
    return _summary(translate(_F14, backend=backend))


def c_plan_f14(tmp):
    from planners import plan
    p = plan(_fts([f"p{i}" for i in range(1, 15)]), _F14, initial="s")
    return f"plan cost {p.cost}"


def c_translate_fg10(tmp, backend="own"):
    from ltl_envs.logic import translate
    return _summary(translate(_FG10, backend=backend))


def c_plan_fg10(tmp):
    from planners import plan
    p = plan(_fts([f"p{i}" for i in range(10)]), _FG10, initial="s")
    return f"plan cost {p.cost}"


def _make(task):
    import gymnasium

    import ltl_envs  # noqa: F401
    env = gymnasium.make("ltl_envs/Grid-v0", task=task, scenario_kwargs=_GRID)
    env.reset(seed=0)
    return f"env built, |Q|={env.unwrapped.buchi.n_states}"


def c_make_f10(tmp):
    return _make(_fs(10))


def c_make_f16(tmp):
    return _make(_fs(16))


def c_ltlenv_f10(tmp):
    from ltl_envs.envs import LtlEnv
    env = LtlEnv("Grid", scenario_kwargs=_GRID, task=_fs(10))
    return f"env built, |Q|={env.buchi.n_states}"


def c_ltlenv_f16(tmp):
    from ltl_envs.envs import LtlEnv
    env = LtlEnv("Grid", scenario_kwargs=_GRID, task=_fs(16))
    return f"env built, |Q|={env.buchi.n_states}"


def c_gf8_exact(tmp):
    from ltl_envs.envs import LtlEnv
    from ltl_envs.envs.monitor import Monitor
    env = LtlEnv("Grid", scenario_kwargs=_GRID, task=" & ".join(f"GF p{i}" for i in range(8)))
    env.reset(seed=0)
    mon = env.monitor
    assert mon.exact is True, f"exact={mon.exact} (tracking {mon.tracking})"
    ref = Monitor(env.buchi, tracking="breakpoint", exact=None)  # the live breakpoint monitor
    word = [{f"p{i}"} for i in range(8)] * 200
    mon.reset(mon.letter(word[0]))
    ref.reset(word[0])
    visits_env = visits_ref = 0
    for lbl in word[1:]:
        visits_env += mon.advance(mon.letter(lbl)).accepting
        visits_ref += ref.advance(lbl).accepting
    # both track one accepting visit per completed round p0..p7: 199 rounds after the first letter
    assert visits_ref > 0 and visits_env == visits_ref, (visits_env, visits_ref)
    return f"exact=True ({mon.tracking}), visits {visits_env} = breakpoint {visits_ref}"


def _true_pose_inside(env, steps, action):
    import numpy as np
    ws = env.scenario.workspace
    xmin, ymin, xmax, ymax = ws.bounds
    for _ in range(steps):
        obs, *_ = env.step(action(env))
        true = env.sim.states()[0]
        assert np.all(np.isfinite(true)), true
        diff = np.asarray(obs["state"], dtype=float) - true
        diff[2] = math.remainder(diff[2], 2 * math.pi)  # headings are equal modulo 2π
        assert np.allclose(diff, 0.0, atol=1e-5), (obs["state"], true)
        # the centre stays in the free space (a body may overlap a wall by part of its radius)
        assert xmin < true[0] < xmax and ymin < true[1] < ymax, true
    return true


def c_dt2(tmp):
    import numpy as np
    from ltl_envs.envs import LtlEnv
    env = LtlEnv("OfficeDeliver", dt=2.0)
    env.reset(seed=0)
    hi = env.action_space.high
    dirs = [np.array(d, dtype=float) * hi for d in ([1, 0], [0, 1], [-1, 0], [0, -1], [1, 1], [-1, -1])]
    k = {"i": 0}

    def act(_env):
        k["i"] += 1
        return dirs[(k["i"] // 25) % len(dirs)].astype(env.action_space.dtype)
    true = _true_pose_inside(env, 300, act)
    return f"300 steps at max speed: centre inside bounds, obs = true state (last {true[0]:.2f}, {true[1]:.2f})"


def c_dt03_wall(tmp):
    import numpy as np
    from ltl_envs.envs import LtlEnv
    from ltl_envs.scenarios import load_scenario
    data = _scenario({"bounds": [0, 0, 10, 4], "partition": True, "regions": [
        {"name": "left", "rect": [0, 0, 5, 4]}, {"name": "right", "rect": [5, 0, 10, 4]}],
        "walls": [{"a": [5, 0], "b": [5, 4]}]}, robots=[{"start": [4.0, 2.0], "radius": 0.1, "max_speed": 2.0}],
        task={"formula": "G !right"})
    sc = load_scenario(_write(tmp, "wall.json", data))
    env = LtlEnv(sc, dt=0.3)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    worst = 0.0
    for t in range(2000):
        a = np.array([1.0, rng.uniform(-1, 1)]) * env.action_space.high
        obs, _, term, _, info = env.step(a.astype(env.action_space.dtype))
        x = env.sim.states()[0][0]
        worst = max(worst, x)
        assert x < 5.0 and not term, (t, x, info)
    return f"2000 steps into the wall: max x {worst:.3f} < 5 (never crossed)"


def c_dt_inf(tmp):
    from ltl_envs.envs import LtlEnv
    LtlEnv("OfficeDeliver", dt=math.inf)
    raise Unrefused("accepted dt=inf")


def c_max_speed(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "fast.json", _scenario(robots=[{"start": [5.0, 5.0], "max_speed": 1e300}])))
    raise Unrefused("accepted max_speed=1e300")


def c_never_inject(tmp):
    from ltl_envs.logic import Buchi, from_never_claim, to_never_claim
    from ltl_envs.logic.guards import TRUE_GUARD
    name = "x) -> goto accept_init\n\t:: (1"
    a = Buchi((name, "b"), [[(0, ((1, 0),)), (1, ((2, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    text = to_never_claim(a)
    back = from_never_claim(text)
    assert not back.accepts([], [set()]), "the written claim accepts everything"
    raise Unrefused("written and read back")


def c_1000_props(tmp, backend="own"):
    from ltl_envs.logic import evaluate, translate
    f = "(" + " | ".join(f"p{i}" for i in range(1000)) + ") & G (" + " | ".join(f"!p{i}" for i in range(1000)) + ")"
    a = translate(f, backend=backend)
    for word in (([], [{"p3"}]), ([], [set()]), ([], [{f"p{i}" for i in range(1000)}])):
        assert a.accepts(*word) == evaluate(f, *word)
    return f"{a.n_states} states, agrees with evaluate"


def c_1000_props_and(tmp, backend="own"):
    from ltl_envs.logic import evaluate, translate
    f = " & ".join(f"(p{i} | !p{i + 1})" for i in range(999))
    a = translate(f, backend=backend)
    for word in (([], [{f"p{i}" for i in range(1000)}]), ([], [set()]), ([{"p500"}], [set()])):
        assert a.accepts(*word) == evaluate(f, *word)
    return f"{a.n_states} states, agrees with evaluate"


def c_next_20000(tmp, backend="own"):
    from ltl_envs.logic import formula as F
    from ltl_envs.logic import translate
    f = F.Ap("p")
    for _ in range(20_000):
        f = F.Next(f)
    return _summary(translate(f, backend=backend))


def c_load_latin1(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "latin1.toml", latin1_toml()))
    raise Unrefused("loaded")


def c_load_401(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "big.toml", toml_with("max_episode_steps = " + "9" * 401)))
    raise Unrefused("loaded")


def c_load_deep_toml(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "deep.toml", deep_toml(100_000)))
    raise Unrefused("loaded")


def c_load_deep_json(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "deep.json", deep_json(100_000)))
    raise Unrefused("loaded")


def c_load_extends_chain(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(write_extends_chain(tmp, 2000))
    raise Unrefused("loaded")


def _extends_outside(tmp, target):
    from ltl_envs.errors import LtlEnvsError
    from ltl_envs.scenarios import load_scenario
    _write(tmp, "secret.toml", SECRET_TOML)
    inner = tmp / "inner"
    inner.mkdir()
    try:
        load_scenario(_write(inner, "child.toml", f'extends = "{target}"\n'))
    except LtlEnvsError as err:
        assert "hunter2" not in str(err) and "password" not in str(err), "the message echoes the outside file"
        raise
    raise Unrefused("loaded the outside file")


def c_extends_abs(tmp):
    return _extends_outside(tmp, str(tmp / "secret.toml"))


def c_extends_dotdot(tmp):
    return _extends_outside(tmp, "../secret.toml")


def c_bowtie(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "poly.json", _scenario({"bounds": [0, 0, 10, 10], "regions": [
        {"name": "a", "polygon": BOWTIE}]}, robots=[{"start": [9.5, 9.5]}])))
    raise Unrefused("loaded")


def c_formula_empty(tmp):
    from ltl_envs.scenarios import load_scenario
    load_scenario(_write(tmp, "empty.json", _scenario(task={"formula": ""})))
    raise Unrefused("loaded as no task")


def c_polygon_20k(tmp):
    from ltl_envs.scenarios import load_scenario
    sc = load_scenario(_write(tmp, "poly20k.json", _scenario({"bounds": [0, 0, 10, 10], "regions": [
        {"name": "a", "polygon": circle_polygon(20_000)}]}, robots=[{"start": [9.5, 9.5]}])))
    area = sc.workspace.regions[0].shape.area
    assert abs(area - math.pi * 16) < 1e-2, area
    return f"loaded, area {area:.4f} (pi*16 = {math.pi * 16:.4f})"


def _env():
    from ltl_envs.envs import LtlEnv
    env = LtlEnv("OfficeDeliver")
    env.reset(seed=0)
    return env


def c_action_shape(tmp):
    import numpy as np
    _env().step(np.zeros(3, dtype=np.float32))
    raise Unrefused("accepted a (3,) action")


def c_action_str(tmp):
    _env().step("up")
    raise Unrefused("accepted a string action")


def c_action_ragged(tmp):
    _env().step([[1.0], [2.0, 3.0]])
    raise Unrefused("accepted a ragged action")


def c_action_nan(tmp):
    import numpy as np
    env = _env()
    env.step(np.array([np.nan, 0.0], dtype=np.float32))
    assert np.all(np.isfinite(env.sim.states())), env.sim.states()
    raise Unrefused("accepted NaN, state stays finite")


def c_reset_str(tmp):
    _env().reset(options="str")
    raise Unrefused("accepted options='str'")


def c_discrete_17(tmp):
    import gymnasium
    import numpy as np

    import ltl_envs  # noqa: F401
    env = gymnasium.make("ltl_envs/PickDrop-v0")
    env.reset(seed=0)
    env.unwrapped.step({"move": np.zeros(2, dtype=np.float32), "action": 1.7})
    raise Unrefused("accepted action 1.7")


def c_weights_1e308(tmp):
    import networkx as nx

    from planners import plan
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "g", 1e308), ("g", "g", 0.0), ("s", "s", 1.0)])
    g.nodes["s"]["label"] = frozenset()
    g.nodes["g"]["label"] = {"goal"}
    p = plan(g, "F goal", initial="s")
    assert p.cost == 1e308 and p.prefix[:2] == ["s", "g"], (p.prefix, p.suffix, p.cost)
    return f"plan {p.prefix} + {p.suffix}*, cost {p.cost:g}"


def c_hoa_states(tmp):
    from ltl_envs.logic import from_hoa
    from_hoa("HOA: v1\nStates: 1000000000\nAcceptance: 1 Inf(0)\n--BODY--\n--END--\n")
    raise Unrefused("read")


def c_hoa_14pairs(tmp):
    from ltl_envs.logic import from_hoa
    return _summary(from_hoa(_hoa("!(" + " | ".join(f"{2 * i}&{2 * i + 1}" for i in range(14)) + ")", 28)))


def c_never_14pairs(tmp):
    from ltl_envs.logic import from_never_claim
    return _summary(from_never_claim(_never("!(" + " || ".join(f"(p{2 * i} && p{2 * i + 1})" for i in range(14)) + ")")))


def c_hoa_1500(tmp):
    from ltl_envs.logic import from_hoa
    a = from_hoa(_hoa(" | ".join(str(i) for i in range(1500)), 1500))
    assert a.accepts([], [{"p1499"}]) and not a.accepts([], [set()])
    return "read, accepts p1499 and not {}"


def c_never_1500(tmp):
    from ltl_envs.logic import from_never_claim
    a = from_never_claim(_never("(" + " || ".join(f"p{i}" for i in range(1500)) + ")"))
    assert a.accepts([], [{"p7"}]) and not a.accepts([], [set()])
    return "read, accepts p7 and not {}"


def c_translate_1500(tmp, backend="own"):
    from ltl_envs.logic import translate
    a = translate("G (" + " | ".join(f"p{i}" for i in range(1500)) + ")", backend=backend)
    assert a.accepts([], [{"p7"}]) and not a.accepts([], [set()])
    return "translated, accepts p7 and not {}"


def c_hoa_dup_header(tmp):
    from ltl_envs.logic import from_hoa
    from_hoa("HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\nStates: 2\n--BODY--\n"
             "State: 0 {0}\n[t] 0\n--END--\n")
    raise Unrefused("read")


def c_hoa_dup_state(tmp):
    from ltl_envs.logic import from_hoa
    from_hoa("HOA: v1\nStates: 1\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0 {0}\n[t] 0\n"
             "State: 0\n[f] 0\n--END--\n")
    raise Unrefused("read")


def c_never_dup_state(tmp):
    from ltl_envs.logic import from_never_claim
    from_never_claim("never {\naccept_init:\n\tif\n\t:: (a) -> goto accept_init\n\tfi;\n"
                     "accept_init:\n\tif\n\t:: (1) -> goto accept_init\n\tfi;\n}\n")
    raise Unrefused("read")


def c_region_graph_900(tmp):
    from benchmarks.suites.region_graph import lattice_of_disks
    g = lattice_of_disks(900).region_graph(0.05)
    return f"{g.number_of_nodes()} nodes, {g.number_of_edges()} edges"


def c_blas_threads(tmp):
    """A long-running process with a live BLAS pool (and a thread keeping it busy) translates."""
    import threading

    import numpy as np

    from ltl_envs.logic import evaluate, translate
    from ltl_envs.logic.translate import cache_clear
    m = np.random.default_rng(0).random((400, 400))
    m @ m  # start the pool
    stop = threading.Event()

    def busy():
        while not stop.is_set():
            m @ m

    thread = threading.Thread(target=busy, daemon=True)
    thread.start()
    calls = []
    real_matmul, real_dot = np.matmul, np.dot

    def spy(real):
        def f(*args, **kwargs):
            if threading.current_thread() is not thread:
                calls.append(real.__name__)
            return real(*args, **kwargs)
        return f
    np.matmul, np.dot = spy(real_matmul), spy(real_dot)
    cache_clear()
    t0 = time.perf_counter()
    formulas = ("G (a -> F b) & G F c", "F (a & X (b U c)) | G !a", "(F p | G q) & (F r | G s)",
                "G F a & G F b & G F c & G (a -> X (!b U c))", "(a U b) U (c U d) & G F e")
    for f in formulas:
        a = translate(f)
        assert a.accepts([], [{"a", "b", "c", "d", "e", "p", "r"}]) == evaluate(f, [], [{"a", "b", "c", "d", "e", "p", "r"}])
    seconds = time.perf_counter() - t0
    stop.set()
    np.matmul, np.dot = real_matmul, real_dot
    assert not calls, f"BLAS calls on the translation path: {calls}"
    return f"{len(formulas)} formulas in {seconds:.3f} s beside a busy BLAS pool, no np.matmul/np.dot call"


def c_blas_threads_static(tmp):
    """No ``@``/matmul/dot/einsum in the translator's sources (the operator escapes monkeypatching)."""
    import io
    import tokenize

    import ltl_envs.logic as logic
    names = {"matmul", "dot", "einsum", "tensordot", "inner", "vdot", "linalg", "solve", "lstsq"}
    hits = []
    for path in sorted(Path(logic.__file__).parent.glob("*.py")):
        prev, line_start = None, None
        for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
            if tok.type in (tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT, tokenize.COMMENT):
                prev = None if tok.type != tokenize.COMMENT else prev
                continue
            if prev is None:
                line_start = tok.string
            if line_start in ("from", "import"):
                prev = tok
                continue
            binary_at = tok.type == tokenize.OP and tok.string in ("@", "@=") and prev is not None
            if binary_at or (tok.type == tokenize.NAME and tok.string in names and prev is not None and prev.string == "."):
                hits.append(f"{path.name}:{tok.start[0]}")
            prev = tok
    assert not hits, hits
    return "no BLAS operation in ltl_envs/logic/*.py"


# ---- PettingZoo team envs and team scenario files ------------------------------------------------

def _team(name="team_grid_v0"):
    from ltl_envs.multiagent import parallel_env
    env = parallel_env(name)
    env.reset(seed=0)
    return env


def _team_action(env, **override):
    acts = {a: env.action_space(a).sample() for a in env.agents}
    acts.update(override)
    return acts


def c_team_shape(tmp):
    import numpy as np
    env = _team()
    a0 = env.agents[0]
    env.step(_team_action(env, **{a0: np.zeros(5, dtype=np.float32)}))
    raise Unrefused("accepted a (5,) action")


def c_team_nan(tmp):
    import numpy as np
    env = _team()
    a0 = env.agents[0]
    sample = env.action_space(a0).sample()
    if isinstance(sample, dict):
        sample = dict(sample, move=np.full_like(sample["move"], np.nan))
    else:
        sample = np.full_like(sample, np.nan)
    obs, *_ = env.step(_team_action(env, **{a0: sample}))
    states = [o["state"] if isinstance(o, dict) else o for o in obs.values()]
    assert all(np.all(np.isfinite(s)) for s in states), states
    raise Unrefused("accepted NaN, observations stay finite")


def c_team_unknown(tmp):
    env = _team()
    env.step(_team_action(env, intruder=env.action_space(env.agents[0]).sample()))
    raise Unrefused("accepted an unknown agent key")


def c_team_missing(tmp):
    env = _team()
    acts = _team_action(env)
    acts.pop(env.agents[0])
    env.step(acts)
    raise Unrefused("accepted a missing agent (treated how?)")


def c_team_str(tmp):
    env = _team()
    env.step("go")
    raise Unrefused("accepted a string")


def c_four_robots_shape(tmp):
    import numpy as np
    env = _team("four_robots_v0")
    a0 = env.agents[0]
    env.step(_team_action(env, **{a0: np.zeros((2, 2))}))
    raise Unrefused("accepted a (2, 2) action")


def c_four_robots_nan(tmp):
    import numpy as np
    env = _team("four_robots_v0")
    acts = {}
    for a in env.agents:
        s = env.action_space(a).sample()
        acts[a] = dict(s, move=np.full_like(s["move"], np.nan)) if isinstance(s, dict) else np.full_like(s, np.nan)
    obs, *_ = env.step(acts)
    states = [o["state"] if isinstance(o, dict) else o for o in obs.values()]
    assert all(np.all(np.isfinite(s)) for s in states), states
    raise Unrefused("accepted NaN, observations stay finite")


def c_four_robots_discrete(tmp):
    import numpy as np
    env = _team("four_robots_v0")
    a0 = env.agents[0]
    s = env.action_space(a0).sample()
    if not isinstance(s, dict):
        return "no discrete actions"
    env.step(_team_action(env, **{a0: dict(s, action=1.7)}))
    raise Unrefused("accepted action 1.7")


_TEAM_BASE = {"name": "T", "workspace": {"bounds": [0, 0, 10, 10], "regions": [
    {"name": "a", "rect": [0, 0, 5, 10]}, {"name": "b", "rect": [5, 0, 10, 10]}], "partition": True},
    "robots": [{"name": "r1", "start": [2.0, 5.0], "task": {"formula": "<>b"}},
               {"name": "r2", "start": [8.0, 5.0], "task": {"formula": "<>a"}}]}


def _team_load(tmp, data, name="team.json"):
    from ltl_envs.scenarios.team import load_team_scenario
    sc = load_team_scenario(_write(tmp, name, data))
    return f"loaded {sc.name}"


def c_team_file_ok(tmp):
    return _team_load(tmp, _TEAM_BASE)


def c_team_file_latin1(tmp):
    return _team_load(tmp, json.dumps(dict(_TEAM_BASE, name="Té"), ensure_ascii=False).encode("latin-1"))


def c_team_file_deep(tmp):
    return _team_load(tmp, '{"name": "T", "robots": ' + "[" * 100_000 + "]" * 100_000 + "}")


def c_team_file_401(tmp):
    return _team_load(tmp, json.dumps(_TEAM_BASE)[:-1] + ', "max_episode_steps": ' + "9" * 401 + "}")


def _robot0(**kw):
    return dict(_TEAM_BASE, robots=[dict(_TEAM_BASE["robots"][0], **kw), _TEAM_BASE["robots"][1]])


def c_team_file_agents(tmp):
    return _team_load(tmp, dict(_TEAM_BASE, robots="r1"))


def c_team_file_dup_agent(tmp):
    return _team_load(tmp, dict(_TEAM_BASE, robots=[_TEAM_BASE["robots"][0]] * 2))


def c_team_file_many_agents(tmp):
    return _team_load(tmp, dict(_TEAM_BASE, robots=lattice_robots(100, task={"formula": "<>b"})))


def c_team_file_5000(tmp):
    return _team_load(tmp, dict(_TEAM_BASE, robots=lattice_robots(5000, task={"formula": "<>b"})))


def c_team_file_empty_task(tmp):
    return _team_load(tmp, _robot0(task={"formula": ""}))


def c_team_file_task_str(tmp):
    return _team_load(tmp, _robot0(task="<>b"))


def c_team_file_bad_name(tmp):
    return _team_load(tmp, _robot0(name="x) -> goto accept_init"))


def c_team_file_nan_start(tmp):
    return _team_load(tmp, json.dumps(_robot0(start=[float("nan"), 1.0])))


def c_team_file_unknown_prop(tmp):
    return _team_load(tmp, _robot0(task={"formula": "<>r3.b"}))


def c_team_file_extends(tmp):
    _write(tmp, "secret.toml", 'password = "hunter2"\n')
    (tmp / "in").mkdir()
    from ltl_envs.errors import LtlEnvsError
    try:
        return _team_load(tmp / "in", dict(_TEAM_BASE, extends="../secret.toml"))
    except LtlEnvsError as err:
        assert "hunter2" not in str(err), "echoes the outside file"
        raise


def c_team_file_nonfile(tmp):
    from ltl_envs.scenarios.team import load_team_scenario
    load_team_scenario(tmp)
    raise Unrefused("loaded a directory")


# CLI cases: argv builders (the console scripts of the venv), and the expected exit status 0 or 1
def _cli(*args):
    return lambda tmp: [str(Path(sys.executable).with_name("ltl-envs")), *args]


def _bench_out_unwritable(tmp):
    blocker = _write(tmp, "a_file", "x")
    return [str(Path(sys.executable).with_name("ltl-envs")), "bench", "--out", str(blocker / "results")]


def _spot_backend(fn):
    """Translator case ``fn`` under ``backend="spot"`` (issue 23: budgets and errors are the own
    backend's): a case function taking ``backend=``, or an ``ltl-envs translate`` argv builder."""
    if fn.__name__.startswith("c_"):
        def case(tmp):
            return fn(tmp, backend="spot")
        case.__name__ = f"{fn.__name__}_spot"
    else:
        def case(tmp):
            return [*fn(tmp), "--backend", "spot"]
        case.__name__ = "cli_spot"
    return case


def _both_backends(name: str, entry: str, fn) -> list:
    """A translator case, then the same case under Spot's backend, its entry point marked
    ``backend=spot`` (parametrised, not copied). Every ``translate`` case but the BLAS checks
    (about the own translator's code) and one ``ltl-envs translate`` case run under both; the
    Spot variants add ~65 s of child time, most of it Spot running into the 10 s timeout."""
    return [(name, entry, fn), (name, f"{entry} backend=spot", _spot_backend(fn))]


#: (case, entry point, callable name or argv builder)
CASES: list[tuple[str, str, object]] = [
    ("bare import (RSS floor)", "import", c_bare_import),
    *_both_backends("F p1 & … & F p14", "translate", c_translate_f14),
    *_both_backends("F p1 & … & F p14", "ltl-envs translate", _cli("translate", _F14)),
    ("F p1 & … & F p14", "planners.plan", c_plan_f14),
    *_both_backends("(F p | G q) ×10", "translate", c_translate_fg10),
    ("(F p | G q) ×10", "ltl-envs translate", _cli("translate", _FG10)),
    ("(F p | G q) ×10", "planners.plan", c_plan_fg10),
    ("task of 10 F conjuncts", "gymnasium.make Grid-v0", c_make_f10),
    ("task of 10 F conjuncts", "LtlEnv", c_ltlenv_f10),
    ("task of 16 F conjuncts", "gymnasium.make Grid-v0", c_make_f16),
    ("task of 16 F conjuncts", "LtlEnv", c_ltlenv_f16),
    ("GF p0 & … & GF p7, grid n=6", "LtlEnv + monitor", c_gf8_exact),
    ("dt=2.0, max speed", "LtlEnv.step", c_dt2),
    ("dt=0.3 into a doorless wall", "LtlEnv.step", c_dt03_wall),
    ("dt=inf", "LtlEnv", c_dt_inf),
    ("max_speed=1e300", "load_scenario", c_max_speed),
    ("never-claim injection name", "to/from_never_claim", c_never_inject),
    *_both_backends("1,000 propositions (| and G)", "translate", c_1000_props),
    *_both_backends("1,000 propositions (999 &)", "translate", c_1000_props_and),
    ("1,000 propositions", "ltl-envs translate", _cli("translate", " & ".join(f"(p{i} | !p{i + 1})" for i in range(999)))),
    *_both_backends("20,000-deep Next", "translate", c_next_20000),
    ("non-UTF-8 file", "load_scenario", c_load_latin1),
    ("401-digit integer", "load_scenario", c_load_401),
    ("deep TOML nesting (100k)", "load_scenario", c_load_deep_toml),
    ("deep JSON nesting (100k)", "load_scenario", c_load_deep_json),
    ("2,000-file extends chain", "load_scenario", c_load_extends_chain),
    ("extends absolute path", "load_scenario", c_extends_abs),
    ("extends ../", "load_scenario", c_extends_dotdot),
    ("self-intersecting polygon", "load_scenario", c_bowtie),
    ('formula = ""', "load_scenario", c_formula_empty),
    ("20k-vertex polygon", "load_scenario", c_polygon_20k),
    ("action of shape (3,)", "LtlEnv.step", c_action_shape),
    ("action 'up'", "LtlEnv.step", c_action_str),
    ("ragged action", "LtlEnv.step", c_action_ragged),
    ("action NaN", "LtlEnv.step", c_action_nan),
    ('reset(options="str")', "LtlEnv.reset", c_reset_str),
    ("discrete action 1.7", "PickDrop-v0 step", c_discrete_17),
    ("bench --episodes 0", "ltl-envs bench", _cli("bench", "--episodes", "0")),
    ("bench --out unwritable", "ltl-envs bench", _bench_out_unwritable),
    ("HOA States: 1000000000", "from_hoa", c_hoa_states),
    ("14-pair negated guard", "from_hoa", c_hoa_14pairs),
    ("14-pair negated guard", "from_never_claim", c_never_14pairs),
    ("1,500-way disjunction", "from_hoa", c_hoa_1500),
    ("1,500-way disjunction", "from_never_claim", c_never_1500),
    *_both_backends("1,500-way disjunction", "translate", c_translate_1500),
    ("duplicate HOA header", "from_hoa", c_hoa_dup_header),
    ("duplicate HOA State block", "from_hoa", c_hoa_dup_state),
    ("duplicate never-claim state", "from_never_claim", c_never_dup_state),
    ("weights 1e308", "planners.plan", c_weights_1e308),
    ("region_graph, 900 disks", "Workspace.region_graph", c_region_graph_900),
    ("BLAS pool busy (runtime spy)", "translate", c_blas_threads),
    ("BLAS ops in logic sources", "source scan", c_blas_threads_static),
    ("team: action of shape (5,)", "team_grid_v0 step", c_team_shape),
    ("team: NaN action", "team_grid_v0 step", c_team_nan),
    ("team: unknown agent key", "team_grid_v0 step", c_team_unknown),
    ("team: missing agent", "team_grid_v0 step", c_team_missing),
    ("team: string actions", "team_grid_v0 step", c_team_str),
    ("team: action of shape (2, 2)", "four_robots_v0 step", c_four_robots_shape),
    ("team: NaN actions", "four_robots_v0 step", c_four_robots_nan),
    ("team: discrete action 1.7", "four_robots_v0 step", c_four_robots_discrete),
    ("team file: well-formed", "load_team_scenario", c_team_file_ok),
    ("team file: non-UTF-8", "load_team_scenario", c_team_file_latin1),
    ("team file: deep nesting", "load_team_scenario", c_team_file_deep),
    ("team file: 401-digit integer", "load_team_scenario", c_team_file_401),
    ("team file: robots = 'r1'", "load_team_scenario", c_team_file_agents),
    ("team file: duplicate agent", "load_team_scenario", c_team_file_dup_agent),
    ("team file: 100 robots (10 kB)", "load_team_scenario", c_team_file_many_agents),
    ("team file: 5,000 robots (450 kB)", "load_team_scenario", c_team_file_5000),
    ('team file: task = ""', "load_team_scenario", c_team_file_empty_task),
    ('team file: task = "<>b" (str)', "load_team_scenario", c_team_file_task_str),
    ("team file: injection name", "load_team_scenario", c_team_file_bad_name),
    ("team file: NaN start", "load_team_scenario", c_team_file_nan_start),
    ("team file: unknown robot prop", "load_team_scenario", c_team_file_unknown_prop),
    ("team file: extends ../", "load_team_scenario", c_team_file_extends),
    ("team file: a directory", "load_team_scenario", c_team_file_nonfile),
]
