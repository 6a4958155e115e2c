"""A small partially-known team scenario shared by the sensing and transfer tests.

Four 2 m × 2 m regions in a row, a — b — c — d; b and d carry ``goal``, c ``obs``; a wall closes
b | c. Every robot believes b and d unlabelled ([knowledge]); r2 knows b's goal and senses only
``goal``; r3 believes there is no wall (so it believes b–c passable until it senses the wall).
"""

from __future__ import annotations

import copy

STRIP = {
    "name": "Strip",
    "max_episode_steps": 400,
    "dt": 0.1,
    "workspace": {"bounds": [0.0, 0.0, 8.0, 2.0], "partition": True,
                  "regions": [{"name": "a", "rect": [0.0, 0.0, 2.0, 2.0]},
                              {"name": "b", "rect": [2.0, 0.0, 4.0, 2.0], "props": ["goal"]},
                              {"name": "c", "rect": [4.0, 0.0, 6.0, 2.0], "props": ["obs"]},
                              {"name": "d", "rect": [6.0, 0.0, 8.0, 2.0], "props": ["goal"]}],
                  "walls": [{"a": [4.0, 0.0], "b": [4.0, 2.0]}]},
    "team": {"collisions": False},
    "knowledge": {"labels": {"b": [], "d": []}},
    "robots": [
        {"name": "r1", "start": [0.5, 1.0], "radius": 0.2, "max_speed": 1.0, "sensing_radius": 0.8,
         "comm_range": 2.5, "task": {"formula": "[]<>goal && []!obs"}},
        {"name": "r2", "start": [3.0, 1.0], "radius": 0.2, "max_speed": 1.0, "sensing_radius": 0.8,
         "comm_range": 2.5, "task": {"formula": "[]<>goal"},
         "knowledge": {"labels": {"b": ["goal"]}, "senses": ["goal"]}},
        {"name": "r3", "start": [7.0, 1.0], "radius": 0.2, "max_speed": 1.0, "sensing_radius": 1.5,
         "comm_range": 3.0, "task": {"formula": "[]<>d && []<>goal"},
         "knowledge": {"walls": []}},
    ],
}


def strip(**changes):
    """A deep copy of :data:`STRIP` with top-level keys replaced."""
    data = copy.deepcopy(STRIP)
    data.update(copy.deepcopy(changes))
    return data
