"""The ``corridors`` family: a network of corridors cut into solid ground, test3's kind of difficulty.

Corridors join nodes of a coarse lattice: a random tree over part of the lattice (bends, junctions and
dead ends at its leaves), a few extra links that close loops, blind stubs off the nodes, and pockets
(niches) in the corridor sides.  Each corridor has its own width.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Set, Tuple

import numpy as np

from .base import (
    Drawing,
    FamilyConfig,
    FamilyConfigError,
    Range,
    Sketch,
    check_passable,
    check_probability,
    check_range,
    draw,
    make_scenario,
)

Node = Tuple[int, int]


@dataclass(frozen=True)
class CorridorsConfig(FamilyConfig):
    """A corridor network; one world draws one lattice spacing per axis and one width per corridor."""

    width_range: Range = (1.0, 2.5)
    """Free width of a corridor, m."""
    node_spacing_range: Range = (3.0, 5.0)
    """Distance between neighbouring lattice nodes (corridor junctions and bends), m."""
    node_share_range: Range = (0.5, 0.9)
    """Share of the lattice nodes the network reaches."""
    loop_probability: float = 0.15
    """Probability that two neighbouring nodes of the network, not yet linked, get a corridor (a loop)."""
    stub_probability: float = 0.15
    """Probability, per node and free direction, of a blind stub (a short dead end)."""
    stub_length_range: Range = (1.0, 2.5)
    """Length of a stub, m."""
    pocket_probability: float = 0.3
    """Probability that a corridor has a pocket (a niche) in one side."""
    pocket_width_range: Range = (0.8, 1.5)
    """Width of a pocket along the corridor, m."""
    pocket_depth_range: Range = (0.6, 1.5)
    """Depth of a pocket into the wall, m."""
    steps_per_m: float = 30.0
    """Episode step limit per m of the map's half perimeter."""

    def validate(self, family: str, robot_radius: float) -> None:
        FamilyConfig.validate(self, family, robot_radius)
        check_range(family, "width_range", self.width_range)
        check_passable(family, "width_range", self.width_range[0], robot_radius, self.resolution)
        check_range(family, "node_spacing_range", self.node_spacing_range, low=1e-3)
        if self.node_spacing_range[0] < self.width_range[1] + self.wall_thickness:
            raise FamilyConfigError("%s.node_spacing_range must start at >= the widest corridor plus a wall (%.2f m)"
                                    % (family, self.width_range[1] + self.wall_thickness))
        check_range(family, "node_share_range", self.node_share_range, high=1.0)
        for name in ("stub_length_range", "pocket_width_range", "pocket_depth_range"):
            check_range(family, name, getattr(self, name))
        for name in ("loop_probability", "stub_probability", "pocket_probability"):
            check_probability(family, name, getattr(self, name))


def draw_corridors(config: CorridorsConfig, rng: np.random.Generator, width: float, height: float) -> Drawing:
    sketch = Sketch(width, height, config.resolution, solid=True)
    width, height = sketch.width, sketch.height
    margin = config.width_range[1] / 2 + config.wall_thickness
    # At least three nodes a side, as long as the corridors stay a wall apart.
    closest = config.width_range[1] + config.wall_thickness
    spacing = (max(min(draw(rng, config.node_spacing_range), (width - 2 * margin) / 2), closest),
               max(min(draw(rng, config.node_spacing_range), (height - 2 * margin) / 2), closest))
    nx = max(2, int((width - 2 * margin) // spacing[0]) + 1)
    ny = max(2, int((height - 2 * margin) // spacing[1]) + 1)
    # Spread the lattice over the map: the spacing grows to fill what the whole nodes leave over.
    xs = np.linspace(margin, width - margin, nx)
    ys = np.linspace(margin, height - margin, ny)
    share = draw(rng, config.node_share_range)
    links = _grow_tree(nx, ny, max(4, int(round(share * nx * ny))), rng)
    nodes = {n for link in links for n in link}
    loops = 0
    for a in sorted(nodes):
        for b in _neighbours(a, nx, ny):
            if b in nodes and a < b and (a, b) not in links and rng.random() < config.loop_probability:
                links.add((a, b))
                loops += 1
    widths: Dict[Tuple[Node, Node], float] = {}
    for link in sorted(links):
        widths[link] = draw(rng, config.width_range)
    for (a, b), w in widths.items():
        (xa, ya), (xb, yb) = (xs[a[0]], ys[a[1]]), (xs[b[0]], ys[b[1]])
        # Half a width past each end, so that bends and junctions have full corners.
        sketch.carve(min(xa, xb) - w / 2, min(ya, yb) - w / 2, max(xa, xb) + w / 2, max(ya, yb) + w / 2)
    stubs = 0
    for n in sorted(nodes):
        for m in _neighbours(n, nx, ny):
            if _link(n, m) in links or rng.random() >= config.stub_probability:
                continue
            w, length = draw(rng, config.width_range), draw(rng, config.stub_length_range)
            length = min(length, 0.6 * (abs(xs[m[0]] - xs[n[0]]) + abs(ys[m[1]] - ys[n[1]])))
            x, y = xs[n[0]], ys[n[1]]
            dx, dy = np.sign(m[0] - n[0]), np.sign(m[1] - n[1])
            ex, ey = x + dx * length, y + dy * length
            sketch.carve(min(x, ex) - w / 2, min(y, ey) - w / 2, max(x, ex) + w / 2, max(y, ey) + w / 2)
            stubs += 1
    pockets = 0
    for (a, b), w in sorted(widths.items()):
        if rng.random() >= config.pocket_probability:
            continue
        pw, depth = draw(rng, config.pocket_width_range), draw(rng, config.pocket_depth_range)
        (xa, ya), (xb, yb) = (xs[a[0]], ys[a[1]]), (xs[b[0]], ys[b[1]])
        t = float(rng.uniform(0.25, 0.75))
        side = 1.0 if rng.random() < 0.5 else -1.0
        if ya == yb:  # horizontal corridor: the pocket opens up or down
            cx, cy = xa + t * (xb - xa), ya + side * (w / 2 + depth / 2)
            sketch.carve(cx - pw / 2, cy - depth / 2, cx + pw / 2, cy + depth / 2)
        else:
            cx, cy = xa + side * (w / 2 + depth / 2), ya + t * (yb - ya)
            sketch.carve(cx - depth / 2, cy - pw / 2, cx + depth / 2, cy + pw / 2)
        pockets += 1
    sketch.border(config.wall_thickness)
    dead_ends = sum(1 for n in nodes if sum(1 for link in links if n in link) == 1)
    params = {"width": width, "height": height, "lattice": [nx, ny], "nodes": len(nodes), "corridors": len(links),
              "loops": loops, "stubs": stubs, "pockets": pockets, "dead_ends": dead_ends,
              "corridor_widths": [round(w, 3) for w in widths.values()]}
    text = ("corridors world, %.1f x %.1f m: %d corridors %.2f-%.2f m wide, %d loops, %d dead ends, %d stubs, "
            "%d pockets" % (width, height, len(links), min(widths.values()), max(widths.values()), loops,
                            dead_ends, stubs, pockets))
    return Drawing(sketch, make_scenario(config, width, height), params, text)


def _grow_tree(nx: int, ny: int, target: int, rng: np.random.Generator) -> Set[Tuple[Node, Node]]:
    """A random tree (randomised Prim) over ``target`` nodes of the lattice."""
    start = (int(rng.integers(nx)), int(rng.integers(ny)))
    inside = {start}
    links: Set[Tuple[Node, Node]] = set()
    while len(inside) < min(target, nx * ny):
        frontier: List[Tuple[Node, Node]] = sorted(
            (a, b) for a in inside for b in _neighbours(a, nx, ny) if b not in inside)
        a, b = frontier[int(rng.integers(len(frontier)))]
        links.add(_link(a, b))
        inside.add(b)
    return links


def _neighbours(node: Node, nx: int, ny: int) -> List[Node]:
    i, j = node
    return [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)) if 0 <= a < nx and 0 <= b < ny]


def _link(a: Node, b: Node) -> Tuple[Node, Node]:
    return (a, b) if a < b else (b, a)
