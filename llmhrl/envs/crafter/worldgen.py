"""crafter's world generator with the noise computed for the whole map at once.

``crafter.worldgen.generate_world`` calls opensimplex's pure-Python ``noise3d`` five to twelve
times per cell, one cell at a time: about 0.2 s per reset here, which dominates training with
short episodes. This module applies the same rules and thresholds to whole-map numpy arrays:
every noise field is evaluated over the cells that reach its test, from the same permutation
tables,

    noise(p) = sum over lattice vertices v of max(0, 2 - |p - v|^2)^4 * <g(v), p - v> / 103

summed over the vertices around ``p`` that can contribute (opensimplex's branchy code leaves
out a few vertices of tiny weight; the values agree to about 1e-4, 7e-5 at most measured), and
each random test of a cell (coal, iron, diamond, tree, cow, zombie, skeleton) gets its own
uniform draw from the world's random state, where crafter draws them one after the other. A
world of a given seed is therefore another sample of the same distribution as crafter's, not
the same map (``tests/test_crafter.py`` compares the two generators' statistics); the same seed
always gives the same world. ``fast_worldgen: false`` in ``conf/env/crafter.yaml`` uses
crafter's own generator.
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
        for i, j, k in _OFFSETS:  # a loop of whole-array operations beats one [K, N] block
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
    """Fill ``world`` by crafter's rules (materials, then creatures), vectorized."""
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

    def field(mask, z, sizes, x=X, y=Y):
        """A noise field evaluated only where ``mask`` (elsewhere -inf: never above a threshold)."""
        out = np.full((w, h), -np.inf)
        out[mask] = _field(noise, x[mask], y[mask], z, sizes)
        return out

    grass = start > 0.5
    hill = ~grass & (mountain > 0.15)
    low = ~grass & ~hill
    # one independent draw per decision and cell, from the world's random state
    u_coal, u_iron, u_diamond, u_tree = (world.random.uniform(size=(w, h)) for _ in range(4))
    cave = hill & (field(hill, 6, 7) > 0.15) & (mountain > 0.3)
    rest = hill & ~cave
    tunnel = rest & ((field(rest, 7, 3, 2 * X, Y / 5) > 0.4) | (field(rest, 7, 3, X / 5, 2 * Y) > 0.4))
    rest &= ~tunnel
    coal = rest & (field(rest, 1, 8) > 0) & (u_coal > 0.85)
    rest &= ~coal
    iron = rest & (field(rest, 2, 6) > 0.4) & (u_iron > 0.75)
    rest &= ~iron
    diamond = rest & (mountain > 0.18) & (u_diamond > 0.994)
    rest &= ~diamond
    lava = rest & (mountain > 0.3) & (field(rest, 6, 5) > 0.35)
    stone = rest & ~lava
    band = low & (0.25 < water) & (water <= 0.35)
    sand = band & (field(band, 4, 9) > -0.2)
    lake = low & ~sand & (0.3 < water)
    land = low & ~sand & ~lake
    tree = land & (field(land, 5, 7) > 0) & (u_tree > 0.8)

    ids = world._mat_ids
    mat = np.full((w, h), ids["grass"], dtype=np.uint8)  # grass and grassland without trees
    for mask, name in ((cave | tunnel, "path"), (coal, "coal"), (iron, "iron"), (diamond, "diamond"),
                       (lava, "lava"), (stone, "stone"), (sand, "sand"), (lake, "water"), (tree, "tree")):
        mat[mask] = ids[name]
    world._mat_map[:, :] = mat

    # creatures, as crafter's _set_object: cows on grass away from the player, zombies further
    # out, skeletons in tunnels
    walk = np.isin(mat, [ids[n] for n in constants.walkable])
    u_cow, u_zombie, u_skeleton = (world.random.uniform(size=(w, h)) for _ in range(3))
    cow = walk & (dist > 3) & (mat == ids["grass"]) & (u_cow > 0.985)
    zombie = walk & ~cow & (dist > 10) & (u_zombie > 0.993)
    skeleton = walk & ~cow & ~zombie & (mat == ids["path"]) & tunnel & (u_skeleton > 0.95)
    for mask, make in ((cow, lambda p: objects.Cow(world, p)),
                       (zombie, lambda p: objects.Zombie(world, p, player)),
                       (skeleton, lambda p: objects.Skeleton(world, p, player))):
        for x, y in zip(*np.nonzero(mask)):
            world.add(make((int(x), int(y))))
