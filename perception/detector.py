"""The `cod` perception: the scene's facts from the Conditioned Object Detector's boxes.

The detector is conditioned on a demonstration clip, made once per set of cubes by the run's
`demonstration(variation, cubes, frames, size)` (the scripted Panda moving the scene's first cube
onto its second), so every cube gets a target, no-target or target-place box. The boxes (all but
the no-target-place slots) go with the depth image and the camera model through
`perception.scene_state` to 3-D centres and facts.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

MIN_SCORE = 0.3  # a cube's probability is split over its classes; colour naming drops stray boxes
CAMERA = "front"
DEFAULT_MODEL = Path("checkpoints/cod-blocks")


class CODPerception:
    name = "cod"

    def __init__(self, model: str | Path = DEFAULT_MODEL, demonstration=None):
        from perception.cod.checkpoint import load_detector

        self.model, self.config = load_detector(model, "blocks")
        self.demonstration = demonstration
        self._embeddings: dict[tuple, object] = {}
        self.last_boxes, self.last_classes = np.zeros((0, 4)), []

    def embedding(self, cubes):
        """The task embedding the detector is conditioned on for a scene of `cubes` (made once)."""
        import torch

        from perception.pixels import channels_first

        key = tuple(cubes)
        if key not in self._embeddings:
            if self.demonstration is None:
                raise ValueError("the cod perception needs a demonstration maker to condition on")
            c = self.model.config
            clip = self.demonstration(f"blocks/{cubes[0]}/{cubes[1]}", list(cubes), c.demo_frames, c.demo_size)
            clip = channels_first(np.asarray(clip))[None]
            with torch.inference_mode():
                self._embeddings[key] = self.model.embed_demo(clip)[0]
        return self._embeddings[key]

    def boxes(self, image: np.ndarray, cubes) -> tuple[np.ndarray, list[str]]:
        """(object boxes (K, 4) in pixels, their classes): detections above MIN_SCORE that are not
        other places."""
        from perception.pixels import channels_first

        tensor = channels_first(image)[None]
        det = self.model.detect(tensor, self.embedding(cubes))[0]
        classes = self.model.config.classes
        keep = [i for i, (label, score) in enumerate(zip(det["labels"], det["scores"]))
                if score >= MIN_SCORE and classes[int(label) - 1] != "no-target-place"]
        return det["boxes"][keep].numpy(), [classes[int(det["labels"][i]) - 1] for i in keep]

    def __call__(self, env) -> set[str]:
        from perception.scene_state import scene_facts

        frame = env.camera_image(CAMERA, depth=True)
        intrinsics, pose = env.camera_model(CAMERA)
        self.last_boxes, self.last_classes = self.boxes(frame["rgb"], env.cubes)
        return scene_facts(self.last_boxes, frame["rgb"], frame["depth"], intrinsics, pose, env.cubes)
