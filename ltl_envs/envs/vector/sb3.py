"""``SB3VecEnv``: a stable-baselines3 ``VecEnv`` over any Gymnasium 1.x vector env (SB3 issue #1608).

SB3 steps ``VecEnv`` objects: ``reset() -> obs``, ``step(actions) -> (obs, rewards, dones, infos)``
with ``infos`` a list of one dict per env, ``infos[i]["terminal_observation"]`` the last observation
of an episode that ended at this step (the returned ``obs[i]`` is then the next episode's first) and
``infos[i]["TimeLimit.truncated"]`` whether it ended by truncation only. Gymnasium's vector envs
(``SyncVectorEnv``, ``AsyncVectorEnv``, a batched ``vector_entry_point`` env) return batched arrays
and an ``info`` dict of arrays with ``_key`` masks; :class:`SB3VecEnv` translates, reading the
vector env's ``metadata["autoreset_mode"]``:

- ``SameStep`` (preferred): the final observation is ``info["final_obs"][i]`` (mask
  ``info["_final_obs"]``), the ending step's info ``info["final_info"]`` (an info key it lacks is
  taken from the step's ``info``);
- ``NextStep`` (Gymnasium's default) and ``Disabled``: the step's ``obs[i]`` is the final
  observation, and the ended envs are reset at once with ``reset(options={"reset_mask": done})``
  (so the next ``step`` never wastes an action on a NextStep autoreset); a vector env that
  ignores ``reset_mask`` and resets envs that had not ended (Gymnasium's CartPoleVectorEnv does) is
  a :class:`~ltl_envs.errors.ParameterError`, not a silent wrong episode.

Each step builds the info dicts cheaply: one shared read-only empty dict for every env with nothing
to report (a write to it is a ``TypeError``; copy it first), a fresh dict at episode ends
(``terminal_observation``, ``TimeLimit.truncated``) and for the ``info_keys`` whose mask is set
(default ``episode_task`` and ``is_success``, which SB3's success-rate logger and our callbacks
read). Seeds and options follow SB3: ``seed(s)`` seeds the next ``reset()`` with s, s + 1, …; the
vector env's ``reset(seed=[...], options=...)`` receives them. Needs the ``rl`` extra
(``pip install "ltl-envs[rl]"``).

>>> import gymnasium, ltl_envs
>>> from ltl_envs.envs.vector import SB3VecEnv
>>> venv = SB3VecEnv(gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="sync"))
>>> venv.seed(0)
[0, 1]
>>> sorted(venv.reset())
['automaton', 'label', 'marks', 'state']
>>> venv.close()
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode

from ltl_envs.errors import MissingDependencyError, ParameterError

try:
    from stable_baselines3.common.env_util import is_wrapped
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as _exc:
    raise MissingDependencyError(f'ltl_envs.envs.vector.SB3VecEnv needs stable-baselines3 ({_exc}); install the '
                                 f'extra: pip install "ltl-envs[rl]"') from None

__all__ = ["SB3VecEnv", "INFO_KEYS"]

#: info keys copied into the per-env dicts (where their mask is set) unless told otherwise
INFO_KEYS = ("episode_task", "is_success")


class _NoInfo(dict):
    """The info of an env with nothing to report at a step: one empty dict shared by all such envs
    (a list of N fresh dicts costs more than a batched step at N = 4,096), which refuses writes, since a
    write would reach every env sharing it. ``copy()`` gives a fresh, writable dict."""

    def _refuse(self, *args, **kwargs):
        raise TypeError("SB3VecEnv: this env's info is the shared empty info of a step without news for it; "
                        "copy it (info = dict(info)) before writing")

    __setitem__ = __delitem__ = __ior__ = update = setdefault = pop = popitem = clear = _refuse


_NO_INFO = _NoInfo()


def _row(batch: Any, i: int) -> Any:
    """Env ``i``'s part of a batched observation, or of an object array of per-env observations
    (``info["final_obs"]``), as a copy: SB3 keeps terminal observations."""
    if isinstance(batch, dict):
        return {k: _row(v, i) for k, v in batch.items()}
    if isinstance(batch, tuple):
        return tuple(_row(v, i) for v in batch)
    return _copy(batch[i])


def _copy(obs: Any) -> Any:
    """A copy of an observation (the vector env may hand out its own buffers)."""
    if isinstance(obs, dict):
        return {k: _copy(v) for k, v in obs.items()}
    if isinstance(obs, tuple):
        return tuple(_copy(v) for v in obs)
    return obs.copy() if isinstance(obs, np.ndarray) else obs


def _rows_equal(a: Any, b: Any, rows: np.ndarray) -> bool:
    """Whether the batched observations ``a`` and ``b`` agree on ``rows`` (a mask)."""
    if isinstance(a, dict):
        return all(_rows_equal(a[k], b[k], rows) for k in a)
    if isinstance(a, tuple):
        return all(_rows_equal(x, y, rows) for x, y in zip(a, b))
    return np.array_equal(np.asarray(a)[rows], np.asarray(b)[rows], equal_nan=True)


def _item(value: Any, i: int) -> Any:
    """Env ``i``'s entry of a vector info value: a nested ``dict`` of arrays with ``_key`` masks
    (how Gymnasium batches dict-valued infos) becomes env i's dict again; numpy scalars become
    Python ones."""
    if isinstance(value, dict):
        return {k: _item(v, i) for k, v in value.items()
                if not k.startswith("_") and (f"_{k}" not in value or value[f"_{k}"][i])}
    item = value[i]
    if isinstance(item, np.generic) or (isinstance(item, np.ndarray) and item.ndim == 0 and item.dtype == object):
        return item.item()  # numpy scalars, and the 0-d object cells of EpisodeTaskObject
    return item


def _resolve_mode(vector_env: gymnasium.vector.VectorEnv) -> AutoresetMode:
    mode = vector_env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)  # Gymnasium's default
    try:
        return AutoresetMode(mode)
    except ValueError:
        raise ParameterError(f"SB3VecEnv: the vector env's metadata['autoreset_mode'] is {mode!r}, not one of "
                             f"{[m.value for m in AutoresetMode]}") from None


class SB3VecEnv(VecEnv):
    """A ``stable_baselines3.common.vec_env.VecEnv`` over ``vector_env`` (a ``gymnasium.vector.VectorEnv``).

    ``info_keys``: the info keys copied into SB3's per-env info dicts where their ``_key`` mask is
    set (default ``episode_task``, ``is_success``); ``terminal_observation`` and
    ``TimeLimit.truncated`` are added at every episode end. See :mod:`ltl_envs.envs.vector.sb3`.
    """

    def __init__(self, vector_env: gymnasium.vector.VectorEnv, info_keys: Iterable[str] = INFO_KEYS) -> None:
        if not isinstance(vector_env, gymnasium.vector.VectorEnv):
            raise ParameterError(f"SB3VecEnv takes a gymnasium.vector.VectorEnv (gymnasium.make_vec(...)), got "
                                 f"{type(vector_env).__name__}; for one gymnasium.Env use SB3's DummyVecEnv")
        self.vector_env = vector_env
        self.autoreset_mode = _resolve_mode(vector_env)
        self.info_keys = tuple(info_keys)
        self._actions: Any = None
        self._all = np.arange(vector_env.num_envs)
        super().__init__(vector_env.num_envs, vector_env.single_observation_space,
                         vector_env.single_action_space)

    # ---- stepping
    def reset(self):
        seeds = self._seeds
        if all(s is None for s in seeds):
            seed = None
        elif all(s is not None and int(s) == int(seeds[0]) + k for k, s in enumerate(seeds)):
            seed = int(seeds[0])  # SB3's seed(s): s, s + 1, ... is Gymnasium's reset(seed=s)
        else:
            seed = [None if s is None else int(s) for s in seeds]
        obs, info = self.vector_env.reset(seed=seed, options=self._common_options())
        self.reset_infos = [_item(info, i) if info else {} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return _copy(obs)

    def _common_options(self) -> dict | None:
        """The one options dict of the vector env's ``reset`` (Gymnasium passes one to every env)."""
        first = self._options[0]
        if any(o != first for o in self._options[1:]):
            raise ParameterError("SB3VecEnv.set_options: a Gymnasium vector env resets every env with the same "
                                 "options; pass one dict (set_options({...})), not a different dict per env")
        return dict(first) if first else None

    def step_async(self, actions) -> None:
        self._actions = actions

    def step_wait(self):
        venv = self.vector_env
        obs, rewards, terminated, truncated, info = venv.step(self._actions)
        self._actions = None
        terminated = np.asarray(terminated, dtype=bool)
        truncated = np.asarray(truncated, dtype=bool)
        dones = terminated | truncated
        infos: list[dict] = [_NO_INFO] * self.num_envs  # a fresh dict only where an env has news
        ended = np.flatnonzero(dones)
        for i in ended:
            infos[i] = {}
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            if ended.size:
                final_obs, final_info = info["final_obs"], info.get("final_info", {})
                for i in ended:
                    infos[i]["terminal_observation"] = _row(final_obs, i)
                self._copy_keys(final_info, infos, dones)
            # an ended env's top-level info is its reset info: a key from there only if final_info lacks it
            self._copy_keys(info, infos, None, keep=True)
        else:
            self._copy_keys(info, infos, None)
            if ended.size:
                for i in ended:
                    infos[i]["terminal_observation"] = _row(obs, i)
                before = _copy(obs)
                obs, reset_info = venv.reset(options={"reset_mask": dones.copy()})
                if not _rows_equal(before, obs, ~dones):
                    raise ParameterError(f"SB3VecEnv: {type(venv.unwrapped).__name__} in {self.autoreset_mode.value} "
                                         f"autoreset ignored reset(options={{'reset_mask': ...}}) and reset envs "
                                         f"that had not ended; give SB3VecEnv a vector env in SameStep autoreset")
                for i in ended:
                    self.reset_infos[i] = _item(reset_info, i) if reset_info else {}
        for i in ended:
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return _copy(obs), np.asarray(rewards, dtype=np.float32), dones, infos

    def _copy_keys(self, info: dict, infos: list[dict], where: np.ndarray | None, keep: bool = False) -> None:
        """``info_keys`` of the vector ``info`` into the per-env dicts, for the envs whose mask is set
        (and ``where``); ``keep``: not over a key an env's dict already has."""
        for key in self.info_keys:
            if key not in info:
                continue
            mask = info.get(f"_{key}")
            mask = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
            if where is not None:
                mask = mask & where
            value = info[key]
            for i in np.flatnonzero(mask):
                if infos[i] is _NO_INFO:
                    infos[i] = {}
                elif keep and key in infos[i]:
                    continue
                infos[i][key] = _item(value, i)

    def close(self) -> None:
        self.vector_env.close()

    # ---- attributes and methods of the envs
    def _indices(self, indices) -> list[int]:
        return [int(i) for i in self._all[list(self._get_indices(indices))]]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        """``attr_name`` of the envs of ``indices``: of the sub-envs of a SyncVectorEnv, else through the
        vector env's ``get_attr`` (AsyncVectorEnv); a batched env without one answers only ``render_mode``
        (one for all envs)."""
        idx = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            return [envs[i].get_wrapper_attr(attr_name) for i in idx]
        getter = getattr(self.vector_env, "get_attr", None)
        if getter is not None:
            values = getter(attr_name)
            return [values[i] for i in idx]
        if attr_name == "render_mode":
            return [self.vector_env.render_mode] * len(idx)
        raise AttributeError(f"SB3VecEnv.get_attr({attr_name!r}): {type(self.vector_env.unwrapped).__name__} "
                             f"has no per-env attributes (no get_attr)")

    def _sub_envs(self) -> list | None:
        """The sub-envs of a SyncVectorEnv (reachable in this process), else None."""
        inner = self.vector_env.unwrapped
        return list(inner.envs) if isinstance(inner, gymnasium.vector.SyncVectorEnv) else None

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        """Set ``attr_name`` on the envs of ``indices``: on the sub-envs of a SyncVectorEnv, else through the
        vector env's ``set_attr`` (AsyncVectorEnv), which sets every env (then ``indices`` must be all)."""
        idx = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            for i in idx:
                setattr(envs[i], attr_name, value)
            return
        setter = getattr(self.vector_env, "set_attr", None)
        if setter is None:
            raise ParameterError(f"SB3VecEnv.set_attr({attr_name!r}): {type(self.vector_env.unwrapped).__name__} "
                                 f"has no per-env attributes (no set_attr)")
        if sorted(idx) != list(range(self.num_envs)):
            raise ParameterError(f"SB3VecEnv.set_attr({attr_name!r}, indices={indices!r}): "
                                 f"{type(self.vector_env.unwrapped).__name__}.set_attr sets every env; a subset "
                                 f"of envs is not supported")
        setter(attr_name, [value] * self.num_envs)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        """``method_name(*args, **kwargs)`` of the envs of ``indices``: on the sub-envs of a SyncVectorEnv,
        else through the vector env's ``call`` (AsyncVectorEnv), which runs on every env (then
        ``indices`` must be all)."""
        idx = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            return [envs[i].get_wrapper_attr(method_name)(*method_args, **method_kwargs) for i in idx]
        call = getattr(self.vector_env, "call", None)
        if call is None:
            raise ParameterError(f"SB3VecEnv.env_method({method_name!r}): "
                                 f"{type(self.vector_env.unwrapped).__name__} has no per-env methods (no call)")
        if sorted(idx) != list(range(self.num_envs)):
            raise ParameterError(f"SB3VecEnv.env_method({method_name!r}, indices={indices!r}): "
                                 f"{type(self.vector_env.unwrapped).__name__}.call runs on every env; a subset "
                                 f"of envs is not supported")
        values = call(method_name, *method_args, **method_kwargs)
        return [values[i] for i in idx]

    def env_is_wrapped(self, wrapper_class: type[gymnasium.Wrapper], indices=None) -> list[bool]:
        """Whether each env is wrapped in ``wrapper_class``: the sub-envs of a ``SyncVectorEnv`` are
        inspected; a batched env (one kernel, no sub-envs) has no per-env wrappers (False); the
        sub-envs of an ``AsyncVectorEnv`` live in other processes (a ParameterError)."""
        idx = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            return [is_wrapped(envs[i], wrapper_class) for i in idx]
        if isinstance(self.vector_env.unwrapped, gymnasium.vector.AsyncVectorEnv):
            raise ParameterError("SB3VecEnv.env_is_wrapped: the sub-envs of an AsyncVectorEnv live in other "
                                 "processes and cannot be inspected")
        return [False] * len(idx)

    def get_images(self) -> Sequence[np.ndarray | None]:
        """The frames of a ``SyncVectorEnv``/``AsyncVectorEnv`` in ``render_mode="rgb_array"`` (one per env)."""
        if self.render_mode != "rgb_array":
            raise ParameterError(f"SB3VecEnv.get_images needs render_mode='rgb_array', got {self.render_mode!r}")
        frames = self.vector_env.render()
        if not isinstance(frames, (tuple, list)) or len(frames) != self.num_envs:
            raise ParameterError(f"SB3VecEnv.get_images: {type(self.vector_env.unwrapped).__name__}.render() "
                                 f"returns no frame per env")
        return list(frames)
