"""``render()`` and ``close()`` shared by the Gymnasium and the PettingZoo envs (one drawing path).

A public internal module: :class:`WorldRendering` is the base of :class:`~ltl_envs.envs.ltl_env.LtlEnv`
and :class:`~ltl_envs.multiagent.team_env.TeamEnv`.
"""

from __future__ import annotations

from collections import deque
from typing import Sequence

import numpy as np

__all__ = ["WorldRendering", "ENV_METADATA"]

#: the single-agent env's ``metadata`` (:class:`~ltl_envs.envs.ltl_env.LtlEnv` and its registered entry point)
ENV_METADATA = {"render_modes": ["human", "rgb_array"], "render_fps": 10}


class WorldRendering:
    """Draws an env's pymunk world through :class:`ltl_envs.world.render.EnvRenderer`.

    The env sets ``render_mode``, ``render_size``, ``metadata["render_fps"]``, ``scenario`` (its
    ``name`` and ``workspace``), ``sim`` (None before reset), ``_trail`` and ``_renderer = None``,
    and says which robots to draw in :meth:`_render_robots`.
    """

    def _render_robots(self) -> Sequence:
        raise NotImplementedError

    def render(self) -> np.ndarray | None:
        """An RGB frame (``"rgb_array"``) or a window update (``"human"``); None without a mode."""
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' "
                                  "or 'human' to the constructor (gymnasium.make and parallel_env take it too)")
            return None
        if self._renderer is None:
            from ltl_envs.world.render import EnvRenderer

            self._renderer = EnvRenderer(self.render_mode, title=f"ltl_envs {self.scenario.name}",
                                         fps=self.metadata["render_fps"], size=self.render_size)
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        return self._renderer.render(self.scenario.workspace, self.sim.states(), self._render_robots(),
                                     self._trail)

    def _frames_reset(self) -> None:
        """At reset: a fresh trail (the last 1,000 positions) when rendering, and a frame in ``"human"`` mode."""
        if self.render_mode is not None:
            self._trail = deque(maxlen=1000)
            self._trail.append(self.sim.states()[:, :2].copy())
        if self.render_mode == "human":
            self.render()

    def _frames_step(self) -> None:
        """After a step: the positions onto the trail, and a frame in ``"human"`` mode."""
        if self._trail is not None:
            self._trail.append(self.sim.states()[:, :2].copy())
        if self.render_mode == "human":
            self.render()

    def _close_renderer(self) -> None:
        """Close the window, if any; safe to call more than once."""
        if self._renderer is not None:
            self._renderer.close()
