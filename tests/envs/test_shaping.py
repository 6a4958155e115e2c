"""AutomatonShaping (issue 10 item 3a): Φ against brute force; shaped return = raw return +
telescoped potential terms on random trajectories (raw and shaped envs run in lockstep)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs import AutomatonShaping
from ltl_envs.envs.shaping import automaton_distances
from ltl_envs.errors import LtlEnvsError
from ltl_envs.logic.guards import satisfies
from tests.logic.strategies import buchis


def _brute_distances(buchi, letters=None) -> list[float]:
    """Boolean matrix powers over *all* states: live = reaches an accepting state that reaches
    itself; d(q) = least k with a k-step walk (through live states) into such a state."""
    n = buchi.n_states
    a = np.zeros((n, n), dtype=bool)
    for q, out in enumerate(buchi.edges):
        for t, guard in out:
            ok = (any(p & m == 0 for p, m in guard) if letters is None
                  else any(satisfies(x, guard) for x in letters))
            a[q, t] |= ok
    reach = np.zeros((n, n), dtype=bool)  # walks of length >= 1
    power = a.copy()
    for _ in range(n):
        reach |= power
        power = (power.astype(int) @ a.astype(int)) > 0
    cyc = [q for q in buchi.accepting if reach[q, q]]
    if letters is None:
        live = {q for q in range(n) if any(q == f or reach[q, f] for f in cyc)}
    else:  # live is the automaton's own notion (any satisfiable guard), as the wrapper uses it
        live = set(buchi.live)
    cyc = [f for f in cyc if f in live]
    al = a.copy()
    for q in range(n):
        if q not in live:
            al[q, :] = False
            al[:, q] = False
    out = []
    for q in range(n):
        if q not in live:
            out.append(np.inf)
            continue
        frontier = np.zeros(n, dtype=bool)
        frontier[q] = True
        for k in range(n + 1):
            if frontier[cyc].any():
                out.append(float(k))
                break
            frontier = (frontier.astype(int) @ al.astype(int)) > 0
        else:
            out.append(np.inf)
    return out


@settings(max_examples=150, deadline=None)
@given(buchis(props=("a", "b"), max_states=5), st.sets(st.integers(0, 3)))
def test_distances_match_brute_force(buchi, letters):
    assert automaton_distances(buchi).tolist() == _brute_distances(buchi)
    got = automaton_distances(buchi, sorted(letters)).tolist()
    assert got == _brute_distances(buchi, sorted(letters))


def _lockstep(env_id, shaped_kwargs, seed, steps, **make):
    raw = gymnasium.make(env_id, **make)
    shaped = AutomatonShaping(gymnasium.make(env_id, **make), **shaped_kwargs)
    o1, i1 = raw.reset(seed=seed)
    o2, i2 = shaped.reset(seed=seed)
    rng = np.random.default_rng(seed)
    space = raw.action_space
    space.seed(int(rng.integers(2**31)))
    infos, raw_r, shaped_r = [i1], [], []
    terminated = truncated = False
    for _ in range(steps):
        a = space.sample()
        _, r1, t1, u1, i1 = raw.step(a)
        _, r2, t2, u2, i2 = shaped.step(a)
        assert (t1, u1) == (t2, u2)
        infos.append(i1)
        raw_r.append(r1)
        shaped_r.append(r2)
        terminated, truncated = t1, u1
        if t1 or u1:
            break
    d = shaped.distances()
    raw.close()
    shaped.close()
    return infos, np.array(raw_r), np.array(shaped_r), terminated, d


@pytest.mark.parametrize("letters", ["any", "scenario"])
@pytest.mark.parametrize("env_id,make", [
    ("ltl_envs/Grid-v0", {}),
    ("ltl_envs/Surveillance-v0", {}),
    ("ltl_envs/OfficeDeliver-v0", {"task": "<> r1 && <> c1"}),
    ("ltl_envs/PickDrop-v0", {}),
])
@pytest.mark.parametrize("seed", [0, 1])
def test_shaped_return_telescopes(env_id, make, seed, letters):
    gamma = 0.9
    infos, raw, shaped, terminated, d = _lockstep(env_id, {"gamma": gamma, "scale": 2.0, "letters": letters},
                                                  seed, 400, **make)
    ref = _brute_distances(gymnasium.make(env_id, **make).unwrapped.buchi, None) if letters == "any" else None
    if ref is not None:
        assert d.tolist() == ref

    def phi(info):
        s = info["automaton_states"]
        return -2.0 * min(d[q] for q in s) if s else 0.0

    T = len(raw)
    disc = gamma ** np.arange(T)
    phi_T = 0.0 if terminated else phi(infos[-1])
    assert float(disc @ shaped) == pytest.approx(float(disc @ raw) + gamma**T * phi_T - phi(infos[0]), abs=1e-9)


def test_terminal_potential_is_zero():
    # starts in s9, which the task forbids: violation at the first step
    env = AutomatonShaping(gymnasium.make("ltl_envs/Surveillance-v0", task="[]<>a1 && []!s9"), gamma=0.5)
    _, info = env.reset(seed=0)
    phi0 = info["potential"]
    _, r, terminated, _, info = env.step(np.zeros(2, np.float32))
    assert terminated and info["violation"]
    assert info["potential"] == 0.0 and r == pytest.approx(-1.0 - phi0)
    env.close()


@pytest.mark.parametrize("kw", [{"gamma": 0.0}, {"gamma": 1.5}, {"scale": -1.0}, {"letters": "all"}])
def test_bad_parameters(kw):
    with pytest.raises(LtlEnvsError):
        AutomatonShaping(gymnasium.make("ltl_envs/Grid-v0"), **kw)
