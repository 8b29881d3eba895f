"""Where the blocks are: the state estimators of the real arm.

The paper reads ``holding``, ``red_location`` and ``green_location`` from a camera image with
CLIP, scoring image patches against text phrases; the arm's own position report gives
``arm_location``. An estimator returns ``(holding, red_zone, green_zone)`` in the block world's
codes (holding: 0 nothing, 1 red, 2 green; a zone 0-2, or 3 when held).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from llmhrl.envs.uarm.blocks import GREEN, HELD, NOTHING, RED, ZONES


class StateEstimator:
    def estimate(self) -> tuple[int, int, int]:  # pragma: no cover - interface
        raise NotImplementedError


class ManualEstimator(StateEstimator):
    """The operator types where each block is (A, B, C, or H when the arm holds it)."""

    def __init__(self, ask: Callable[[str], str] = input):
        self.ask = ask

    def _zone(self, color: str) -> int:
        while True:
            answer = self.ask(f"where is the {color} block? [A/B/C/H=held] ").strip().upper()
            if answer in ZONES:
                return ZONES.index(answer)
            if answer == "H":
                return HELD
            print(f"  please answer A, B, C or H, not {answer!r}")

    def estimate(self) -> tuple[int, int, int]:
        red, green = self._zone("red"), self._zone("green")
        holding = RED if red == HELD else GREEN if green == HELD else NOTHING
        return holding, red, green


class ClipEstimator(StateEstimator):
    """CLIP text-patch matching, as in the paper: each zone's image patch (and the gripper's)
    is scored against "a red block", "a green block" and "an empty table"; the best-scoring
    patch of each color is where that block is. Weights are loaded from a local directory (a
    Hugging Face CLIP checkpoint); nothing is downloaded.

    ``camera()`` returns an RGB image (H, W, 3); ``patches`` maps "A", "B", "C" and "gripper"
    to pixel boxes (top, left, bottom, right) in that image.
    """

    PHRASES = ("a red block", "a green block", "an empty table")

    def __init__(self, weights: str | Path, camera: Callable[[], np.ndarray], patches: dict,
                 scorer: Callable | None = None):
        self.camera, self.patches = camera, patches
        self.score = scorer or self._load(Path(weights))

    @staticmethod
    def _load(path: Path):
        if not (path / "config.json").exists():
            raise FileNotFoundError(
                f"no CLIP checkpoint at {path} (it needs config.json and the weights); download one "
                f"on a machine with network, copy it here, or use the manual estimator")
        import torch
        from transformers import CLIPModel, CLIPProcessor

        model = CLIPModel.from_pretrained(path, local_files_only=True).eval()
        proc = CLIPProcessor.from_pretrained(path, local_files_only=True)

        def score(images: list[np.ndarray], texts: tuple[str, ...]) -> np.ndarray:
            with torch.no_grad():
                inputs = proc(text=list(texts), images=images, return_tensors="pt", padding=True)
                return model(**inputs).logits_per_image.softmax(-1).numpy()

        return score

    def estimate(self) -> tuple[int, int, int]:
        image = self.camera()
        names = ["A", "B", "C", "gripper"]
        crops = [image[t:b, l:r] for t, l, b, r in (self.patches[n] for n in names)]
        p = self.score(crops, self.PHRASES)  # [patch, phrase]
        red, green = (int(np.argmax(p[:, i])) for i in (0, 1))
        red, green = (HELD if z == 3 else z for z in (red, green))
        holding = RED if red == HELD else GREEN if green == HELD else NOTHING
        return holding, red, green
