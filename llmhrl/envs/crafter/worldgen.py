"""crafter's world generator with the noise computed for the whole map at once.

``crafter.worldgen.generate_world`` calls opensimplex's pure-Python ``noise3d`` five to twelve
times per cell, one cell at a time: about 0.2 s per reset here, which dominates training with
short episodes. This module runs the same generator (the same rules, thresholds, cell order
and draws from the world's random state) with every noise field evaluated over the map in
numpy, from the same permutation tables:

    noise(p) = sum over lattice vertices v of max(0, 2 - |p - v|^2)^4 * <g(v), p - v> / 103

summed over the vertices around ``p`` that can contribute. opensimplex's branchy code leaves out
a few vertices of tiny weight, so the values agree to about 1e-4 (measured: 7e-5 at most). Where
a threshold falls in between, a cell comes out differently, and from there on the world's
random draws fall on other cells: a world of a given seed is another sample of the same
distribution as crafter's (``tests/test_crafter.py`` compares the two generators' statistics),
not the same map. Reset takes about a third of crafter's time; seeded worlds are exactly
reproducible. ``fast_worldgen: false`` in ``conf/env/crafter.yaml`` uses crafter's own.
"""

from __future__ import annotations

import numpy as np
from crafter import constants, objects
from opensimplex import OpenSimplex
from opensimplex.opensimplex import GRADIENTS_3D, NORM_CONSTANT_3D, SQUISH_CONSTANT_3D, STRETCH_CONSTANT_3D

_GRAD = np.array(GRADIENTS_3D, dtype=np.float64)
# Offsets (from the stretched base cell) of every lattice vertex that ever has weight.
_OFFSETS = (
    (-1, 0, 1), (-1, 1, 0), (-1, 1, 1), (0, -1, 1), (0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 1, -1),
    (0, 1, 0), (0, 1, 1), (0, 1, 2), (0, 2, 0), (0, 2, 1), (1, -1, 0), (1, -1, 1), (1, 0, -1),
    (1, 0, 0), (1, 0, 1), (1, 0, 2), (1, 1, -1), (1, 1, 0), (1, 1, 1), (1, 2, 0), (2, 0, 0),
    (2, 0, 1), (2, 1, 0),
)


class Noise3:
    """OpenSimplex 3D noise of one seed, evaluated on arrays."""

    def __init__(self, seed: int):
        s = OpenSimplex(seed=seed)
        self.perm = np.array(s._perm, dtype=np.int64)
        self.grad_index = np.array(s._perm_grad_index_3D, dtype=np.int64)

    def __call__(self, x: np.ndarray, y: np.ndarray, z: float) -> np.ndarray:
        z = np.full_like(x, float(z))
        so = (x + y + z) * STRETCH_CONSTANT_3D
        xsb = np.floor(x + so).astype(np.int64)
        ysb = np.floor(y + so).astype(np.int64)
        zsb = np.floor(z + so).astype(np.int64)
        perm, gi = self.perm, self.grad_index
        value = np.zeros_like(x)
        for i, j, k in _OFFSETS:
            xv, yv, zv = xsb + i, ysb + j, zsb + k
            sq = (xv + yv + zv) * SQUISH_CONSTANT_3D
            dx, dy, dz = x - (xv + sq), y - (yv + sq), z - (zv + sq)
            attn = 2 - dx * dx - dy * dy - dz * dz
            idx = gi[(perm[(perm[xv & 0xFF] + yv) & 0xFF] + zv) & 0xFF]
            ext = _GRAD[idx] * dx + _GRAD[idx + 1] * dy + _GRAD[idx + 2] * dz
            a2 = attn * attn
            value += np.where(attn > 0, a2 * a2 * ext, 0.0)
        return value / NORM_CONSTANT_3D


def _field(noise, x, y, z, sizes, normalize=True):
    """crafter's ``_simplex`` over arrays (same octave order and normalization)."""
    if not isinstance(sizes, dict):
        sizes = {sizes: 1}
    value = 0
    for size, weight in sizes.items():
        value = value + weight * noise(x / size, y / size, z)
    if normalize:
        value = value / sum(sizes.values())
    return value


def generate_world(world, player) -> None:
    """Fill ``world`` like ``crafter.worldgen.generate_world`` (materials, then creatures)."""
    noise = Noise3(world.random.randint(0, 2**31 - 1))
    w, h = world.area
    X, Y = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64), indexing="ij")
    px, py = float(player.pos[0]), float(player.pos[1])
    dist = np.sqrt((X - px) ** 2 + (Y - py) ** 2)
    start = 4 - dist
    start = start + 2 * _field(noise, X, Y, 8, 3)
    start = 1 / (1 + np.exp(-start))
    water = _field(noise, X, Y, 3, {15: 1, 5: 0.15}, False) + 0.1
    water = water - 2 * start
    mountain = _field(noise, X, Y, 0, {15: 1, 5: 0.3})
    mountain = mountain - (4 * start + 0.3 * water)
    cave = _field(noise, X, Y, 6, 7)
    tunnel_h = _field(noise, 2 * X, Y / 5, 7, 3)
    tunnel_v = _field(noise, X / 5, 2 * Y, 7, 3)
    coal = _field(noise, X, Y, 1, 8)
    iron = _field(noise, X, Y, 2, 6)
    lava = _field(noise, X, Y, 6, 5)
    sand = _field(noise, X, Y, 4, 9)
    tree = _field(noise, X, Y, 5, 7)

    uniform = world.random.uniform
    ids = world._mat_ids
    mat = np.empty((w, h), dtype=np.uint8)
    tunnels = np.zeros((w, h), dtype=bool)
    # The same decisions as crafter's _set_material, cell by cell in its order, so that the
    # world's random state is drawn exactly as often and where crafter draws it.
    lists = [a.tolist() for a in (start, water, mountain, cave, tunnel_h, tunnel_v, coal, iron, lava, sand, tree)]
    GRASS, PATH, COAL, IRON, DIAMOND, LAVA, STONE, SAND, WATER, TREE = (
        ids[n] for n in ("grass", "path", "coal", "iron", "diamond", "lava", "stone", "sand", "water", "tree"))
    for x in range(w):
        rows = [a[x] for a in lists]
        for y in range(h):
            s, wa, mo, ca, th, tv, co, ir, la, sa, tr = (r[y] for r in rows)
            if s > 0.5:
                m = GRASS
            elif mo > 0.15:
                if ca > 0.15 and mo > 0.3:
                    m = PATH
                elif th > 0.4 or tv > 0.4:
                    m = PATH
                    tunnels[x, y] = True
                elif co > 0 and uniform() > 0.85:
                    m = COAL
                elif ir > 0.4 and uniform() > 0.75:
                    m = IRON
                elif mo > 0.18 and uniform() > 0.994:
                    m = DIAMOND
                elif mo > 0.3 and la > 0.35:
                    m = LAVA
                else:
                    m = STONE
            elif 0.25 < wa <= 0.35 and sa > -0.2:
                m = SAND
            elif 0.3 < wa:
                m = WATER
            elif tr > 0 and uniform() > 0.8:
                m = TREE
            else:
                m = GRASS
            mat[x, y] = m
    world._mat_map[:, :] = mat

    walkable = {ids[n] for n in constants.walkable}
    d = dist.tolist()
    for x in range(w):
        for y in range(h):
            m = int(mat[x, y])
            if m not in walkable:
                continue
            if d[x][y] > 3 and m == GRASS and uniform() > 0.985:
                world.add(objects.Cow(world, (x, y)))
            elif d[x][y] > 10 and uniform() > 0.993:
                world.add(objects.Zombie(world, (x, y), player))
            elif m == PATH and tunnels[x, y] and uniform() > 0.95:
                world.add(objects.Skeleton(world, (x, y), player))
