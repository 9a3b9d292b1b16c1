"""Configuration of the MOSAIC-style policies; every hyper-parameter is written to config.json.

Variants (the thesis' names): `mosaic` (no boxes), `mosaic-ctod` (one control module fed the
target box), `mosaic-cod` (OCCP: a reaching module fed the target box and a placing module fed
the place box). Suffixes: `-gt-bb`, ground-truth boxes instead of the detector's (the ideal
system); `-p`, proprioception into the control modules. E.g. `mosaic-cod-gt-bb-p`.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

BASES = ("mosaic", "mosaic-ctod", "mosaic-cod")
ACTION_DIM = 7  # OSC_POSE deltas (3 position, 3 rotation), normalised to [-1, 1], and the gripper
PROPRIO_DIM = 15  # joint positions (6), gripper joint positions (6), end-effector position (3)
STRIDE = 16  # the frame encoder's downsampling: a frame of side S gives (S / STRIDE)^2 tokens


def parse_variant(name: str) -> tuple[str, bool, bool]:
    """'mosaic-cod-gt-bb-p' -> ('mosaic-cod', ground-truth boxes, proprioception); ValueError
    for a name that is none of the variants."""
    rest, proprio = (name[:-2], True) if name.endswith("-p") else (name, False)
    rest, gt_boxes = (rest[:-6], True) if rest.endswith("-gt-bb") else (rest, False)
    if rest not in BASES or (gt_boxes and rest == "mosaic"):
        raise ValueError(f"unknown policy variant {name!r}: one of {', '.join(BASES)}, with -gt-bb "
                         "(not for mosaic) and/or -p")
    return rest, gt_boxes, proprio


def default_embedding_norm(variant: str) -> str:
    """The embedding norm a new network of `variant` gets: "batch" where the control embedding is
    the control module's only input (`mosaic`: trained with a LayerNorm, its embedding's spread
    over samples fell from 0.27 to 0.003 and its actions ignored every input; with a BatchNorm it
    stayed varied and its actions followed its image: benchmarks/skills/README.md), "layer" where
    boxes or proprioception enter beside it (the shipped policies)."""
    base, _, proprio = parse_variant(variant)
    return "batch" if base == "mosaic" and not proprio else "layer"


def saved_model_config(model: dict) -> dict:
    """A config.json "model" section with the fields added since it was saved set to what those
    networks had (`embedding_norm`: a LayerNorm)."""
    return {"embedding_norm": "layer", **model}


VARIANTS = tuple(b + g + p for b in BASES for g in ("", "-gt-bb") for p in ("", "-p")
                 if not (b == "mosaic" and g))
# how a detector-fed policy's place box is chosen (skills.policy.occp.boxes), in training and at test;
# "truth" (the simulator's place box) only at test, as a diagnosis
PLACE_BOX_RULES = ("each-step", "held")
EMBEDDING_NORMS = ("layer", "batch")  # how the control embedding is normalised (PolicyConfig.embedding_norm)
TEST_PLACE_BOX_RULES = PLACE_BOX_RULES + ("truth",)


@dataclass
class PolicyConfig:
    """A MOSAIC backbone: one residual encoder for agent and demonstration frames (stride 16),
    their tokens related by `layers` self-attention layers, the agent tokens read out flattened
    into the control embedding; per control module an MLP to a mixture of `mixtures` discretised
    logistics per action dimension. The policy acts every `action_repeat` control steps. With
    `demo_in_control` the demonstration's last frame's tokens after the attention layers, projected
    as the agent's are and read out by a linear map of their own, are concatenated to the control
    embedding, so the control modules see the demonstration directly as well as through the
    attention: MOSAIC's `concat_demo_act` (its VideoImitation takes the last frame's embedding
    unless `demo_mean`), which the thesis author's MOSAIC run scripts (Multi-Task-LFD-Framework)
    set. `embedding_norm` normalises the control embedding per sample ("layer", a LayerNorm) or
    per feature over the batch ("batch", a BatchNorm: running statistics at test): with a
    LayerNorm, `mosaic`'s embedding, its control module's only input, collapsed to one vector
    for every input in training (`default_embedding_norm`, the default). A configuration saved
    before the field existed had a LayerNorm (`saved_model_config`)."""

    variant: str = "mosaic-cod"
    image_size: int = 128
    demo_frames: int = 4
    demo_size: int = 64
    width: int = 32
    embedding: int = 128
    layers: int = 2
    heads: int = 4
    hidden: int = 256
    mixtures: int = 3
    bins: int = 256
    action_repeat: int = 4
    demo_in_control: bool = False
    embedding_norm: str | None = None  # None: `default_embedding_norm(variant)`

    def __post_init__(self):
        parse_variant(self.variant)
        if self.embedding_norm is None:
            self.embedding_norm = default_embedding_norm(self.variant)
        if self.embedding_norm not in EMBEDDING_NORMS:
            raise ValueError(f"unknown embedding norm {self.embedding_norm!r}: one of {', '.join(EMBEDDING_NORMS)}")
        if self.image_size % STRIDE or self.demo_size % STRIDE:
            raise ValueError(f"frame sides {self.image_size} and {self.demo_size} must be multiples of {STRIDE}")

    @property
    def base(self) -> str:
        return parse_variant(self.variant)[0]

    @property
    def gt_boxes(self) -> bool:
        return parse_variant(self.variant)[1]

    @property
    def proprio(self) -> bool:
        return parse_variant(self.variant)[2]

    @property
    def detector_fed(self) -> bool:
        """Whether the detector's boxes feed the control modules (not mosaic's, which sees no
        boxes, nor -gt-bb's, fed the simulator's)."""
        return self.base != "mosaic" and not self.gt_boxes

    @property
    def control_dim(self) -> int:
        """The size of the control embedding the control modules take."""
        return self.embedding * (2 if self.demo_in_control else 1)

    @property
    def modules(self) -> tuple[str, ...]:
        """The control modules: `reach` and `place` for mosaic-cod, else one `control`."""
        return ("reach", "place") if self.base == "mosaic-cod" else ("control",)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class PolicyTrainConfig:
    """Behaviour-cloning settings (`skills.policy.occp.train`). A batch is `demos_per_batch`
    demonstrations with `steps_per_demo` samples each. The learning rate and batch were chosen on
    the pick-place data: with 5e-4 and 32 samples a batch, the mixture's NLL fell so slowly that
    after 3 epochs the policy's action barely depended on its inputs (benchmarks/skills/README.md).
    With `modules` (e.g. ["place"]) only those control modules of a trained policy are trained (or
    all of them fresh, on another policy's backbone), on control embeddings of the frozen backbone
    computed once (`skills.policy.occp.feeds.EmbeddingFeed`); a batch is then
    `demos_per_batch * steps_per_demo` samples. `inverse_weight` and `contrastive_weight` add
    MOSAIC's auxiliary losses (`skills.policy.occp.auxiliary`; whole-network training only), its
    batches then windows of consecutive steps."""

    epochs: int = 10
    demos_per_batch: int = 8
    steps_per_demo: int = 8
    lr: float = 2e-3
    weight_decay: float = 1e-4
    warmup_steps: int = 100
    grad_clip: float = 1.0
    val_fraction: float = 0.1
    holdout_variations: list[str] = field(default_factory=list)
    seed: int = 0
    modules: list[str] = field(default_factory=list)  # train only these control modules (backbone frozen)
    demos_per_sample: int = 2  # with `modules`: demonstrations each sample's control embedding is made with
    inverse_weight: float = 0.0  # MOSAIC's inverse-dynamics loss (skills.policy.occp.auxiliary); MOSAIC: 1
    contrastive_weight: float = 0.0  # MOSAIC's temporal contrastive loss; MOSAIC: 1

    @property
    def auxiliary(self) -> bool:
        """Whether either auxiliary loss is on (whole-network training, window batches)."""
        return bool(self.inverse_weight or self.contrastive_weight)
