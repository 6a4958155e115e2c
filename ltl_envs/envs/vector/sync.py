"""``EpisodeTaskObject``: the single env's ``info["episode_task"]`` as one object per env, for
Gymnasium's ``SyncVectorEnv``/``AsyncVectorEnv``.

Those batch a dict-valued info field by field, each field into an array typed by the first env
that reports it at that step (``VectorEnv._add_info``). ``episode_task`` has fields that are an
int or None (``first_accept_step``) and a float or None (``suffix_steps``, ``task_cost_*``): when
two envs end an episode at the same step, one with a number and one with None, the int array
refuses the None (``TypeError``) and a float array silently turns it into NaN. This wrapper puts
the summary into a 0-d object array, which the vector env keeps whole per env
(``info["episode_task"][i]``, an object array of such cells; ``cell.item()`` is the dict, and
:class:`~ltl_envs.envs.vector.SB3VecEnv` unwraps it).

>>> import gymnasium, ltl_envs, numpy as np
>>> from ltl_envs.envs.vector import EpisodeTaskObject
>>> venv = gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="sync", task="F c1_0",
...                           max_episode_steps=6, wrappers=[EpisodeTaskObject])
>>> _ = venv.reset(seed=[0, 0])
>>> for _ in range(6):
...     _, _, terminated, truncated, info = venv.step(np.array([[1, 0], [-1, 0]], dtype=np.float32))
>>> [info["episode_task"][i].item()["first_accept_step"] for i in range(2)]
[6, None]
>>> venv.close()
"""

from __future__ import annotations

import gymnasium
import numpy as np

__all__ = ["EpisodeTaskObject"]


class EpisodeTaskObject(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """``info["episode_task"]`` (when present) as a 0-d object array holding the summary dict
    (module docstring: why Gymnasium's Sync/AsyncVectorEnv need it)."""

    def __init__(self, env: gymnasium.Env) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.Wrapper.__init__(self, env)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        summary = info.get("episode_task")
        if isinstance(summary, dict):
            cell = np.empty((), dtype=object)
            cell[()] = summary
            info = dict(info, episode_task=cell)
        return obs, reward, terminated, truncated, info
