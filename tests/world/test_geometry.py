"""Shapes: scalar and vectorised containment against independent numpy references."""

from __future__ import annotations

import numpy as np
import pytest

from ltl_envs.world import Circle, Polygon, Rect, Region, Wall

RNG = np.random.default_rng(7)
POINTS = np.vstack([RNG.uniform(-1, 5, size=(2000, 2)),
                    np.stack(np.meshgrid(np.arange(-1, 5.01, 0.25), np.arange(-1, 5.01, 0.25)), -1).reshape(-1, 2)])


def _ref_circle(p, c, r):
    return (p[:, 0] - c[0]) ** 2 + (p[:, 1] - c[1]) ** 2 <= r * r


def _ref_rect(p, x0, y0, x1, y1):
    return (x0 <= p[:, 0]) & (p[:, 0] <= x1) & (y0 <= p[:, 1]) & (p[:, 1] <= y1)


def _ref_convex(p, pts):
    pts = np.asarray(pts, float)
    ok = np.ones(len(p), bool)
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        cross = (b[0] - a[0]) * (p[:, 1] - a[1]) - (b[1] - a[1]) * (p[:, 0] - a[0])
        ok &= cross >= -1e-12
    return ok


CASES = [
    ("circle", Circle((1.0, 2.0), 1.5), lambda p: _ref_circle(p, (1.0, 2.0), 1.5)),
    ("rect", Rect(0.0, 0.5, 3.0, 2.0), lambda p: _ref_rect(p, 0.0, 0.5, 3.0, 2.0)),
    ("triangle", Polygon(((0, 0), (4, 0), (2, 3))), lambda p: _ref_convex(p, ((0, 0), (4, 0), (2, 3)))),
    ("square-cw", Polygon(((0, 0), (0, 2), (2, 2), (2, 0))), lambda p: _ref_rect(p, 0, 0, 2, 2)),
    # an L: union of two rectangles
    ("L-shape", Polygon(((0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3))),
     lambda p: _ref_rect(p, 0, 0, 3, 1) | _ref_rect(p, 0, 0, 1, 3)),
]


@pytest.mark.parametrize("shape, ref", [(s, r) for _, s, r in CASES], ids=[c[0] for c in CASES])
def test_contains_matches_reference(shape, ref):
    vec = shape.contains_many(POINTS)
    scalar = np.array([shape.contains(float(x), float(y)) for x, y in POINTS])
    np.testing.assert_array_equal(vec, ref(POINTS))
    np.testing.assert_array_equal(scalar, vec)


@pytest.mark.parametrize("shape, ref", [(s, r) for _, s, r in CASES], ids=[c[0] for c in CASES])
def test_distance_is_zero_inside_and_positive_outside(shape, ref):
    d = shape.distance_many(POINTS)
    inside = ref(POINTS)
    assert np.all(d[inside] == 0.0)
    assert np.all(d[~inside] > 0.0)


def test_centroid_and_bounds():
    assert Rect(0, 0, 2, 4).centroid == (1.0, 2.0)
    assert Circle((1, 1), 2).bounds == (-1.0, -1.0, 3.0, 3.0)
    tri = Polygon(((0, 0), (3, 0), (0, 3)))
    assert tri.centroid == pytest.approx((1.0, 1.0))
    assert tri.bounds == (0.0, 0.0, 3.0, 3.0)
    # centroid of the L shape: area-weighted mean of its two rectangles
    ell = CASES[4][1]
    assert ell.centroid == pytest.approx(((3 * 1.5 + 2 * 0.5) / 5, (3 * 0.5 + 2 * 2.0) / 5))


@pytest.mark.parametrize(
    "make",
    [lambda: Circle((0, 0), 0), lambda: Rect(1, 0, 0, 1), lambda: Polygon(((0, 0), (1, 1))),
     lambda: Polygon(((0, 0), (1, 1), (2, 2))), lambda: Wall((0, 0), (1, 0), -0.1)],
    ids=["circle-radius-0", "rect-inverted", "polygon-2-points", "polygon-degenerate", "wall-negative"],
)
def test_invalid_shapes_raise(make):
    with pytest.raises(ValueError):
        make()


def test_region_props_include_name():
    r = Region("r5", Rect(0, 0, 1, 1), frozenset({"rball"}))
    assert r.props == {"r5", "rball"}
    assert Region("c1", Rect(0, 0, 1, 1)).props == {"c1"}


def test_wall_distance():
    w = Wall((0, 0), (2, 0), 0.2)
    d = w.distance_many(np.array([[1.0, 1.0], [1.0, 0.05], [3.0, 0.0]]))
    np.testing.assert_allclose(d, [0.9, 0.0, 0.9])
    assert w.segment_distance((0, 1), (2, 1)) == pytest.approx(0.9)
    assert w.segment_distance((1, -1), (1, 1)) == 0.0
