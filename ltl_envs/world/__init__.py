"""The continuous world: geometry, workspace, robots, pymunk simulation, control and drawing.

Geometry (:mod:`.geometry`)
    ``Circle``, ``Rect``, ``Polygon`` — shapes with ``contains``/``contains_many``/``centroid``/``bounds``;
    ``Region`` (name, shape, props), ``Wall`` (thick segment), ``Obstacle`` (name, shape).
Workspace (:mod:`.workspace`)
    ``Workspace`` — labelled regions (Def. 2.2), ``label_at`` (the labelling function) and
    ``region_graph`` (the FTS graph, Def. 2.3) as a ``networkx.DiGraph``.
Robots and simulation (:mod:`.robot`, :mod:`.sim`)
    ``RobotSpec`` — radius, limits and dynamics (single integrator or unicycle, eq. 2.11);
    ``Simulation`` — one pymunk space stepped at a fixed ``dt``.
Control (:mod:`.control`, :mod:`.abstraction`)
    ``navigate`` (eq. 2.12), ``waypoints_between``, ``WaypointFollower``, ``drive_path``;
    ``verify_abstraction`` — simulate every region-graph edge; ``region_abstraction`` — regions (and
    free space) with their adjacency, on which ``feasible_only`` decides satisfiability;
    ``control.free_space_path`` — a route from free space into a region entering no other.
Drawing (:mod:`.render`, :mod:`.plot`; pygame / matplotlib imported lazily)
    ``render_rgb``, ``HumanWindow``, ``plot_trajectory``.

Region graph
------------
Nodes are region names with attributes ``label`` (frozenset of propositions, always including the
region's own name unless ``Region(name_is_prop=False)``) and ``center`` (x, y); edges carry ``weight`` (distance between centers) and
every node has a self-loop of weight ``self_loop_weight``.
"""

from ltl_envs.world.abstraction import region_abstraction, verify_abstraction
from ltl_envs.world.control import WaypointFollower, drive_path, navigate, waypoints_between
from ltl_envs.world.geometry import Circle, Obstacle, Polygon, Rect, Region, Shape, Wall
from ltl_envs.world.plot import plot_trajectory
from ltl_envs.world.render import HumanWindow, render_rgb
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.sim import Simulation
from ltl_envs.world.workspace import Opening, Workspace

__all__ = [
    # geometry
    "Circle",
    "Rect",
    "Polygon",
    "Shape",
    "Region",
    "Wall",
    "Obstacle",
    # workspace
    "Workspace",
    "Opening",
    # robots and simulation
    "RobotSpec",
    "Simulation",
    # control
    "navigate",
    "waypoints_between",
    "WaypointFollower",
    "drive_path",
    "verify_abstraction",
    "region_abstraction",
    # drawing
    "render_rgb",
    "HumanWindow",
    "plot_trajectory",
]
