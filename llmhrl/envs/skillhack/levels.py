"""The SkillHack levels, written with MiniHack's own level generator.

Every random choice (where the sword, the monster and the hero are; wand or horn) is made by
NetHack's level compiler from the episode's seed, so a seed fixes the level.
"""

from __future__ import annotations

import importlib.util
import sys


def _import_minihack():
    """``import minihack`` without its 2-second detour: ``minihack.wiki`` tries ``import inflect``
    then ``import stanza`` for an optional text preprocessor, and disables it when either is
    missing. ``inflect`` resolves to setuptools' vendored copy, whose typeguard decorators
    recompile its functions on import (``import minihack`` took 2.2 s with it, 0.3 s without,
    in every SkillHack run and sweep worker). Where stanza is not installed the preprocessor
    ends up disabled anyway, so ``inflect`` is hidden from that one import (and only from it):
    the same outcome, at once."""
    hide = "inflect" not in sys.modules and importlib.util.find_spec("stanza") is None
    if hide:
        sys.modules["inflect"] = None  # `import inflect` raises ImportError
    try:
        import minihack
    finally:
        if hide and sys.modules.get("inflect", 0) is None:
            del sys.modules["inflect"]
    return minihack


LevelGenerator = _import_minihack().LevelGenerator

# Battle: a lit room with a silver saber, an apple (an item the task does not need) and a
# sleeping monster. The hero starts in the middle column; the saber lies on a random side and
# the apple on the other, so no two things share a cell (MiniHack's skill envs have no menus,
# and picking from a pile needs one).
BATTLE_SIZE = (9, 7)


def battle(monster: str) -> str:
    w, h = BATTLE_SIZE
    gen = LevelGenerator(w=w, h=h, lit=True)
    mid = w // 2
    gen.add_line(f"$left = selection:fillrect (0,0,{mid - 1},{h - 1})")
    gen.add_line(f"$right = selection:fillrect ({mid + 1},0,{w - 1},{h - 1})")
    gen.add_line("IF [50%] {")
    gen.add_line('  OBJECT:(\')\',"silver saber"),rndcoord($left)')
    gen.add_line('  OBJECT:(\'%\',"apple"),rndcoord($right)')
    gen.add_line("} ELSE {")
    gen.add_line('  OBJECT:(\')\',"silver saber"),rndcoord($right)')
    gen.add_line('  OBJECT:(\'%\',"apple"),rndcoord($left)')
    gen.add_line("}")
    gen.add_line(f'MONSTER:"{monster}",random,hostile,asleep')
    gen.add_line(f"BRANCH:({mid},0,{mid},{h - 1}),(0,0,0,0)")
    return gen.get_des()


# FrozenLavaCross: a river of lava between the near bank (hero and the item) and the far bank
# (the staircase). The far bank is wide so that a cold ray zapped across the river dies out
# before it can bounce off the far wall back to the hero (a ray travels 7-13 squares).
LAVA_MAP = """\
------------------
|....L...........|
|....L...........|
|....L...........|
|....L...........|
|....L...........|
------------------"""


def frozen_lava_cross() -> str:
    gen = LevelGenerator(map=LAVA_MAP, lit=True)
    gen.add_line("$near = selection:fillrect (1,1,3,5)")
    gen.add_line("$far = selection:fillrect (10,1,16,5)")
    gen.add_line("IF [50%] {")
    gen.add_line('  OBJECT:(\'/\',"cold"),rndcoord($near),blessed')
    gen.add_line("} ELSE {")
    gen.add_line('  OBJECT:(\'(\',"frost horn"),rndcoord($near),blessed')
    gen.add_line("}")
    gen.add_line("BRANCH:(1,1,3,5),(0,0,0,0)")
    gen.add_line("STAIR:rndcoord($far),down")
    return gen.get_des()
