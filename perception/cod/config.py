"""Configuration of the Conditioned Object Detector (COD) and its target-only variant (CTOD).

Every hyper-parameter of the network lives here and is written to the checkpoint's config.json.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

COD_CLASSES = ("target", "no-target", "target-place", "no-target-place")
CTOD_CLASSES = ("target", "no-target")
VARIANTS = {"cod": COD_CLASSES, "ctod": CTOD_CLASSES}
VIDEO_POOLS = ("mean", "max")
CONDITIONS = ("embedding", "command", "split")


@dataclass
class CODConfig:
    """A FiLM-conditioned detector: agent encoder of three residual stages (widths w, 2w, 4w,
    stride 8), a (2+1)-D encoder of `demo_frames` demonstration frames giving the task embedding,
    FiLM (gamma, beta from the embedding) after every stage, and torchvision's two-stage
    Faster R-CNN head (RPN + RoI heads) on the last feature map."""

    variant: str = "cod"
    width: int = 32
    blocks_per_stage: int = 1
    image_size: int = 128
    demo_frames: int = 4
    demo_size: int = 64
    embedding: int = 128
    video_pool: str = "mean"  # over time and space: "mean", or "max" (reads where a command places, see VideoEncoder)
    embedding_channels: int = 16  # the embedding, tiled over the last feature map (0: FiLM only)
    anchor_sizes: tuple[int, ...] = (12, 24, 48)
    aspect_ratios: tuple[float, ...] = (0.5, 1.0, 2.0)
    roi_size: int = 7
    box_head: int = 128
    rpn_train: tuple[int, int] = (300, 100)  # proposals before / after NMS, training
    rpn_test: tuple[int, int] = (150, 50)
    rois_per_image: int = 64  # RoIs sampled per training image (torchvision's default 512: RoIAlign's backward dominates)
    detections_per_image: int = 20
    picks: tuple[str, ...] = ()  # names a command can pick / place: an auxiliary head predicts them
    places: tuple[str, ...] = ()  # from the task embedding, so that it encodes the command
    # what FiLM and the tiled channels are computed from: the task embedding, or "command": the
    # command heads' two distributions (over picks, over places) side by side, so that a pick and a
    # place never seen together still condition the detector as the sum of what each did apart
    # (on the held-out pick-place pairs it did not help: benchmarks/cod/README.md, "Why: ...")
    # "split": two demonstration encoders, the pick's on the first `pick_frames` frames only (up to
    # the grasp: no place in view yet) and the place's on all; the target classes' logits, the
    # backbone's FiLM and the pick command head read the pick embedding alone, the place classes'
    # logits the place embedding (and the pick-modulated backbone), so that a pick is never read
    # from where it goes (model.SplitBoxHead)
    condition: str = "embedding"
    pick_frames: int = 2

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise ValueError(f"unknown variant {self.variant!r}; choose from {', '.join(VARIANTS)}")
        if self.video_pool not in VIDEO_POOLS:
            raise ValueError(f"unknown video_pool {self.video_pool!r}; choose from {', '.join(VIDEO_POOLS)}")
        if self.condition not in CONDITIONS:
            raise ValueError(f"unknown condition {self.condition!r}; choose from {', '.join(CONDITIONS)}")
        if self.condition == "split" and (self.variant != "cod" or not self.embedding_channels
                                          or not 1 <= self.pick_frames <= self.demo_frames):
            raise ValueError(f"condition 'split' needs variant cod, embedding_channels > 0 and "
                             f"1 <= pick_frames <= demo_frames ({self.demo_frames})")
        self.anchor_sizes, self.aspect_ratios = tuple(self.anchor_sizes), tuple(self.aspect_ratios)
        self.rpn_train, self.rpn_test = tuple(self.rpn_train), tuple(self.rpn_test)
        self.picks, self.places = tuple(self.picks), tuple(self.places)

    @property
    def classes(self) -> tuple[str, ...]:
        """Box classes in label order (label 0 is torchvision's background, so class i is label i + 1)."""
        return VARIANTS[self.variant]

    def to_dict(self) -> dict:
        return asdict(self)
