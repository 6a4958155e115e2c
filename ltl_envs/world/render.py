"""Headless RGB rendering of a workspace and its robots with pygame Surfaces.

:func:`render_rgb` draws into an off-screen ``pygame.Surface`` (no display is opened, so it works
on servers); :class:`HumanWindow` shows such frames in a window for ``render_mode="human"``.
pygame is imported inside the functions: a missing pygame raises
``gymnasium.error.DependencyNotInstalled`` naming the ``render`` extra.
"""

from __future__ import annotations

import colorsys
import math
import weakref
from typing import Sequence

import numpy as np

from ltl_envs.world.geometry import Circle, Polygon, Rect
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["render_rgb", "HumanWindow", "EnvRenderer", "region_colors"]

_MISSING = 'pygame is needed for rendering: pip install "ltl-envs[render]"'
WALL_COLOR = (40, 40, 48)
OBSTACLE_COLOR = (70, 70, 80)
FREE_COLOR = (250, 250, 250)
ROBOT_COLORS = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14), (23, 190, 207)]
_MARGIN = 8

# static background layers, keyed by workspace (weakly) and frame size
_backgrounds: "weakref.WeakKeyDictionary[Workspace, dict]" = weakref.WeakKeyDictionary()


def _import_pygame():
    try:
        import os

        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame
    except ImportError as exc:  # pragma: no cover - exercised only without pygame
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled(_MISSING) from exc
    return pygame


def region_colors(n: int) -> list[tuple[int, int, int]]:
    """``n`` distinct light colours (golden-ratio hue steps, low saturation)."""
    out = []
    for k in range(n):
        r, g, b = colorsys.hls_to_rgb((k * 0.618033988749895) % 1.0, 0.85, 0.55)
        out.append((int(r * 255), int(g * 255), int(b * 255)))
    return out


class _Transform:
    def __init__(self, ws: Workspace, size: tuple[int, int]) -> None:
        xmin, ymin, xmax, ymax = ws.bounds
        w, h = size
        self.scale = min((w - 2 * _MARGIN) / (xmax - xmin), (h - 2 * _MARGIN) / (ymax - ymin))
        self.ox = (w - self.scale * (xmax - xmin)) / 2 - self.scale * xmin
        self.oy = (h + self.scale * (ymax - ymin)) / 2 + self.scale * ymin

    def __call__(self, x: float, y: float) -> tuple[int, int]:
        return (int(round(self.ox + self.scale * x)), int(round(self.oy - self.scale * y)))


def _draw_shape(pygame, surf, tf: _Transform, shape, color, width: int = 0) -> None:
    if isinstance(shape, Circle):
        pygame.draw.circle(surf, color, tf(*shape.center), max(1, int(round(shape.radius * tf.scale))), width)
    elif isinstance(shape, (Rect, Polygon)):
        pygame.draw.polygon(surf, color, [tf(*p) for p in shape.vertices()], width)


def _background(pygame, ws: Workspace, size: tuple[int, int]):
    cache = _backgrounds.setdefault(ws, {})
    if size in cache:
        return cache[size]
    tf = _Transform(ws, size)
    surf = pygame.Surface(size)
    surf.fill(FREE_COLOR if ws.boundary is None else (200, 200, 205))
    if ws.boundary is not None:
        _draw_shape(pygame, surf, tf, ws.boundary, FREE_COLOR)
    for region, color in zip(ws.regions, region_colors(len(ws.regions))):
        _draw_shape(pygame, surf, tf, region.shape, color)
    for o in ws.obstacles:
        _draw_shape(pygame, surf, tf, o.shape, OBSTACLE_COLOR)
    for w in ws.all_walls:
        pygame.draw.line(surf, WALL_COLOR, tf(*w.a), tf(*w.b), max(2, int(round(w.thickness * tf.scale))))
    if not pygame.font.get_init():
        pygame.font.init()
    font = pygame.font.Font(None, max(12, min(22, size[1] // 24)))
    for region, c in zip(ws.regions, ws.centers):
        extra = sorted(region.props - {region.name})
        text = region.name + (f" {{{','.join(extra)}}}" if extra else "")
        img = font.render(text, True, (30, 30, 30))
        px, py = tf(*c)
        surf.blit(img, (px - img.get_width() // 2, py - img.get_height() // 2))
    cache[size] = (surf, tf)
    return cache[size]


def render_rgb(
    workspace: Workspace,
    states: np.ndarray,
    robots: Sequence[RobotSpec],
    *,
    size: tuple[int, int] = (480, 480),
    trail: np.ndarray | None = None,
) -> np.ndarray:
    """Draw the workspace and robots; returns a fresh ``uint8`` array of shape (H, W, 3).

    ``states`` is (n_robots, 3) of x, y, heading; ``trail`` an optional (T, 2) array of past
    positions (or (T, n_robots, 2)) drawn as polylines. ``size`` is (width, height) in pixels.
    """
    pygame = _import_pygame()
    size = (int(size[0]), int(size[1]))
    bg, tf = _background(pygame, workspace, size)
    surf = bg.copy()
    if trail is not None:
        tr = np.asarray(trail, dtype=float)
        tracks = [tr] if tr.ndim == 2 else [tr[:, k, :] for k in range(tr.shape[1])]
        for k, track in enumerate(tracks):
            if len(track) >= 2:
                pygame.draw.lines(surf, ROBOT_COLORS[k % len(ROBOT_COLORS)], False, [tf(x, y) for x, y in track[:, :2]], 2)
    st = np.asarray(states, dtype=float).reshape(-1, 3)
    for k, ((x, y, th), spec) in enumerate(zip(st, robots)):
        color = ROBOT_COLORS[k % len(ROBOT_COLORS)]
        r = max(2, int(round(spec.radius * tf.scale)))
        c = tf(x, y)
        pygame.draw.circle(surf, color, c, r)
        pygame.draw.circle(surf, (0, 0, 0), c, r, 1)
        tip = tf(x + spec.radius * math.cos(th), y + spec.radius * math.sin(th))
        pygame.draw.line(surf, (255, 255, 255), c, tip, 2)
    return np.ascontiguousarray(np.transpose(pygame.surfarray.array3d(surf), (1, 0, 2)), dtype=np.uint8)


class HumanWindow:
    """A lazily opened pygame window that shows RGB frames at ``fps`` (render_mode ``"human"``)."""

    def __init__(self, title: str = "ltl-envs", fps: int = 30) -> None:
        self.title = title
        self.fps = fps
        self._screen = None
        self._clock = None

    def show(self, frame: np.ndarray) -> None:
        """Blit an (H, W, 3) uint8 frame, pump events and wait for the frame rate."""
        pygame = _import_pygame()
        h, w = frame.shape[:2]
        if self._screen is None:
            pygame.display.init()
            pygame.display.set_caption(self.title)
            self._screen = pygame.display.set_mode((w, h))
            self._clock = pygame.time.Clock()
        surf = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._screen.blit(surf, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        if self.fps:
            self._clock.tick(self.fps)

    def close(self) -> None:
        """Close the window; safe to call more than once."""
        if self._screen is not None:
            import pygame

            pygame.display.quit()
            self._screen = None
            self._clock = None


class EnvRenderer:
    """An env's ``render()`` for ``render_mode`` ``"rgb_array"`` (returns the frame) or ``"human"``
    (shows it in a lazily opened :class:`HumanWindow`, returns None); one for the Gymnasium and the
    PettingZoo envs. Raises ``gymnasium.error.DependencyNotInstalled`` without pygame."""

    def __init__(self, mode: str, *, title: str, fps: int, size: tuple[int, int]) -> None:
        self.mode = mode
        self.title = title
        self.fps = fps
        self.size = size
        self._window: HumanWindow | None = None
        _import_pygame()  # fail here, before any other check of the caller's

    def render(self, workspace: Workspace, states: np.ndarray, robots: Sequence[RobotSpec],
               trail: Sequence[np.ndarray] | None = None) -> np.ndarray | None:
        """Draw ``states``; ``trail`` (past positions, oldest first) is drawn when it has two or more."""
        track = np.array(trail) if trail is not None and len(trail) > 1 else None
        frame = render_rgb(workspace, states, robots, size=self.size, trail=track)
        if self.mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = HumanWindow(title=self.title, fps=self.fps)
        self._window.show(frame)
        return None

    def close(self) -> None:
        """Close the window, if any; safe to call more than once."""
        if self._window is not None:
            self._window.close()
            self._window = None
