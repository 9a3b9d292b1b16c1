"""The Conditioned Object Detector (thesis ch. 2): which box is the commanded object, which the place.

    agent image (B, 3, H, W) --ResNet stages, FiLM after each--> feature map (B, 4w, H/8, W/8)
    demo frames (D, T, 3, h, w) --(2+1)-D conv encoder--> task embedding (D, E) (split: (D, 2E))
    [feature map, tiled embedding] --torchvision Faster R-CNN (RPN + RoI heads)--> boxes, class, score

FiLM: each stage's output x becomes x * (1 + gamma) + beta, with (gamma, beta) a linear map of
the task embedding, so the same image gives other boxes for another demonstration. A linear map
of the embedding is also tiled over the last feature map as `embedding_channels` extra channels,
and the box head FiLM-modulates each RoI's representation with it (`ConditionedBoxHead`): with
FiLM on the backbone alone, a detector trained from scratch on this CPU budget learned to ignore
the demonstration (telling the commanded cube from the others needs colour-selective features
that only the conditioning itself rewards). With `condition` "command" FiLM and the tiled
channels read the command heads' pick and place distributions instead of the embedding
(`condition`): a bottleneck of what the demonstration picks and where it places. With
`condition` "split" the embedding is two side by side: the pick's, of the clip's first
`pick_frames` frames (the grasp, before the place comes into view), and the place's, of all. The
backbone's FiLM and the target classes' logits read the first alone; the place classes read the
second and the pick-modulated backbone (`SplitBoxHead`), so that a pick never seen with a place
in training is read as it was apart (a whole-clip embedding learns that a place seen argues
against the picks it never followed: benchmarks/cod/README.md). The proposals (the RPN reads
every tiled channel) and the softmax over all classes still mix the two. The embedding is
computed once per demonstration (`embed_demo`) and reused for every agent frame conditioned on
it (`detect(images, embedding)`), as an episode does. Images are float in [0, 1].
"""
from __future__ import annotations

import torch
from torch import nn
from torchvision.models.detection import FasterRCNN
from torchvision.models.detection.anchor_utils import AnchorGenerator
from torchvision.models.detection.faster_rcnn import FastRCNNPredictor, TwoMLPHead
from torchvision.ops import MultiScaleRoIAlign

from perception.cod.config import CODConfig

IMAGE_MEAN, IMAGE_STD = (0.5, 0.5, 0.5), (0.25, 0.25, 0.25)
# FiLM's initial weights: a read command is a few entries in [0, 1], not a wide embedding. The tiny
# test's command-conditioned detector (tests/test_cod.py) still ignored it after 200 steps at 0.01
# and after 100 at 0.1 (2 seeds); at 0.3 it followed the demonstration within 100 (2 seeds).
# "split" reads an embedding, as "embedding" does
FILM_INIT_STD = {"embedding": 0.01, "command": 0.3, "split": 0.01}


def norm(channels: int) -> nn.GroupNorm:
    return nn.GroupNorm(min(8, channels), channels)


class ResidualBlock(nn.Module):
    """Two 3x3 convolutions with a skip connection (a 1x1 projection when the shape changes)."""

    def __init__(self, c_in: int, c_out: int, stride: int):
        super().__init__()
        self.body = nn.Sequential(
            nn.Conv2d(c_in, c_out, 3, stride, 1, bias=False), norm(c_out), nn.ReLU(inplace=True),
            nn.Conv2d(c_out, c_out, 3, 1, 1, bias=False), norm(c_out))
        self.skip = (nn.Identity() if stride == 1 and c_in == c_out else
                     nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride, bias=False), norm(c_out)))

    def forward(self, x):
        return torch.relu(self.body(x) + self.skip(x))


class AgentEncoder(nn.Module):
    """Stem (stride 2) and three residual stages of widths w, 2w, 4w (strides 1, 2, 2): stride 8.
    `forward(x, film)` applies FiLM (a list of (gamma, beta) per stage) after every stage."""

    def __init__(self, width: int, blocks: int):
        super().__init__()
        self.widths = (width, 2 * width, 4 * width)
        self.stem = nn.Sequential(nn.Conv2d(3, width, 3, 2, 1, bias=False), norm(width), nn.ReLU(inplace=True))
        stages, c_in = [], width
        for c_out, stride in zip(self.widths, (1, 2, 2)):
            stages.append(nn.Sequential(ResidualBlock(c_in, c_out, stride),
                                        *(ResidualBlock(c_out, c_out, 1) for _ in range(blocks - 1))))
            c_in = c_out
        self.stages = nn.ModuleList(stages)

    def forward(self, x, film):
        x = self.stem(x)
        for stage, (gamma, beta) in zip(self.stages, film):
            x = stage(x) * (1 + gamma[:, :, None, None]) + beta[:, :, None, None]
        return x


class VideoEncoder(nn.Module):
    """(2+1)-D convolutions over (D, 3, T, h, w) demonstration frames and their differences to the
    first frame (what moved): per block a spatial 1x3x3 conv (stride 2 in space) then a temporal
    3x1x1 conv; global pool over time and space (`pool`: "mean" or "max"); MLP to `embedding`.

    Where a command places a cube shows in a few positions of the last frames only (the picked
    cube now standing on it); a mean over all positions dilutes that among every other cube, a max
    keeps it: trained alike on 1,157 blocks demonstrations, the command head names the place of
    92% of 140 demonstrations on other cube sets with "max", 49% with "mean" (benchmarks/cod/README.md)."""

    def __init__(self, width: int, embedding: int, pool: str = "mean"):
        super().__init__()
        self.pool = pool
        layers, c_in = [], 6
        for c_out in (width, 2 * width, 4 * width):
            layers += [nn.Conv3d(c_in, c_out, (1, 3, 3), (1, 2, 2), (0, 1, 1)), nn.ReLU(inplace=True),
                       nn.Conv3d(c_out, c_out, (3, 1, 1), 1, (1, 0, 0)), nn.ReLU(inplace=True)]
            c_in = c_out
        self.convs = nn.Sequential(*layers)
        self.head = nn.Sequential(nn.Linear(c_in, embedding), nn.ReLU(inplace=True), nn.Linear(embedding, embedding))

    def forward(self, frames):
        motion = frames - frames[:, :, :1]  # what the demonstration moved
        features = self.convs(torch.cat([frames, motion], dim=1))
        pooled = features.amax(dim=(2, 3, 4)) if self.pool == "max" else features.mean(dim=(2, 3, 4))
        return self.head(pooled)


class ConditionedDetector(nn.Module):
    def __init__(self, config: CODConfig):
        super().__init__()
        self.config = config
        c = config
        self.encoder = AgentEncoder(c.width, c.blocks_per_stage)
        self.video = VideoEncoder(c.width, c.embedding, c.video_pool)
        if c.condition == "command" and not (c.picks and c.places):
            raise ValueError("condition 'command' needs the command heads' vocabulary (picks and places)")
        inputs = len(c.picks) + len(c.places) if c.condition == "command" else c.embedding
        self.film = nn.ModuleList(nn.Linear(inputs, 2 * w) for w in self.encoder.widths)
        for layer in self.film:  # start near the identity modulation, with gradients into the video encoder
            nn.init.normal_(layer.weight, std=FILM_INIT_STD[c.condition])
            nn.init.zeros_(layer.bias)
        self.tile = nn.Linear(inputs, c.embedding_channels) if c.embedding_channels else None
        self.aux_pick, self.aux_place = self._command_heads()  # created in this order: a seed gives the same weights
        tiles = c.embedding_channels
        if c.condition == "split":  # created after the others: an "embedding" detector's weights stay as they were
            self.video_pick = VideoEncoder(c.width, c.embedding, c.video_pool)
            self.tile_place = nn.Linear(c.embedding, c.embedding_channels)  # (CODConfig requires tiles for split)
            tiles *= 2
        self.head = _faster_rcnn(c, self.encoder.widths[-1], tiles)

    def reset_video(self) -> None:
        """Fresh weights (from torch's global seed) for the video encoder(s) and the command heads,
        the rest kept: to relearn the task embedding, e.g. with another `video_pool`."""
        c = self.config
        self.video = VideoEncoder(c.width, c.embedding, c.video_pool)
        self.aux_pick, self.aux_place = self._command_heads()
        if c.condition == "split":
            self.video_pick = VideoEncoder(c.width, c.embedding, c.video_pool)

    def video_parameters(self) -> list[nn.Parameter]:
        """The parameters of the demonstration encoder(s) and the command heads."""
        parts = [self.video, self.aux_pick, self.aux_place] + ([self.video_pick] if self.config.condition == "split" else [])
        return [p for part in parts for p in part.parameters()]

    def _command_heads(self) -> tuple[nn.Linear | None, nn.Linear | None]:
        c = self.config
        return (nn.Linear(c.embedding, len(c.picks)) if c.picks else None,
                nn.Linear(c.embedding, len(c.places)) if c.places else None)

    def embed_demo(self, frames: torch.Tensor) -> torch.Tensor:
        """Task embeddings (D, E) of demonstrations (D, T, 3, h, w) in [0, 1]; (D, 2E) with
        `condition` "split": the pick's embedding, then the place's (`pick_and_place`)."""
        clips = ((frames - 0.5) / 0.25).permute(0, 2, 1, 3, 4)
        if self.config.condition != "split":
            return self.video(clips)
        return torch.cat([self.video_pick(clips[:, :, :self.config.pick_frames]), self.video(clips)], dim=1)

    def pick_and_place(self, embedding: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """What the pick and what the place are read from: the two halves of a split embedding,
        else the embedding (D, E) twice."""
        return embedding.chunk(2, dim=1) if self.config.condition == "split" else (embedding, embedding)

    def command_loss(self, embedding: torch.Tensor, picks: torch.Tensor, places: torch.Tensor) -> torch.Tensor:
        """Auxiliary loss: cross-entropy of the commanded pick and place (indices into config.picks /
        config.places) predicted from demonstration embeddings (`embed_demo`'s); 0 without the heads."""
        if self.aux_pick is None:
            return embedding.new_zeros(())
        pick, place = self.pick_and_place(embedding)
        return (nn.functional.cross_entropy(self.aux_pick(pick), picks)
                + nn.functional.cross_entropy(self.aux_place(place), places))

    def read_command(self, embedding: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The (pick, place) indices into config.picks / config.places that the command heads name
        for demonstration embeddings (`embed_demo`'s)."""
        pick, place = self.pick_and_place(embedding)
        return self.aux_pick(pick).argmax(1), self.aux_place(place).argmax(1)

    def condition(self, embedding: torch.Tensor) -> torch.Tensor:
        """What FiLM and the (first) tiled channels read (B, inputs): the task embeddings (B, E)
        themselves, (`condition` "command") the command heads' pick and place distributions,
        concatenated, or ("split") the pick's embedding (the place's tiles read the place's)."""
        if self.config.condition == "command":
            return torch.cat([self.aux_pick(embedding).softmax(1), self.aux_place(embedding).softmax(1)], dim=1)
        return self.pick_and_place(embedding)[0]

    def features(self, images: torch.Tensor, embedding: torch.Tensor) -> torch.Tensor:
        """The FiLM-conditioned feature map of normalised images (B, 3, H, W), one embedding row each,
        with the tiled channels (split: the pick's, then the place's) after the visual ones."""
        condition = self.condition(embedding)
        film = [layer(condition).chunk(2, dim=1) for layer in self.film]
        features = self.encoder(images, film)
        if self.tile is None:
            return features
        tiles = [self.tile(condition)]
        if self.config.condition == "split":
            tiles.append(self.tile_place(self.pick_and_place(embedding)[1]))
        tiled = torch.cat(tiles, dim=1)[:, :, None, None].expand(-1, -1, *features.shape[-2:])
        return torch.cat([features, tiled], dim=1)

    def forward(self, images: torch.Tensor, embedding: torch.Tensor, targets: list[dict] | None = None):
        """Training (with `targets`, torchvision's list of {"boxes", "labels"}): the loss dict.
        Inference: per image {"boxes" (K, 4) pixels, "labels" (K,) in 1..classes, "scores" (K,)}."""
        head = self.head
        sizes = [tuple(images.shape[-2:])] * len(images)
        batch, targets = head.transform(list(images), targets)
        maps = {"0": self.features(batch.tensors, embedding)}
        proposals, rpn_losses = head.rpn(batch, maps, targets)
        detections, roi_losses = head.roi_heads(maps, proposals, batch.image_sizes, targets)
        if self.training:
            return {**rpn_losses, **roi_losses}
        return head.transform.postprocess(detections, batch.image_sizes, sizes)

    @torch.inference_mode()
    def detect(self, images: torch.Tensor, embedding: torch.Tensor) -> list[dict]:
        """Detections of images (B, 3, H, W) in [0, 1]; `embedding` one row of `embed_demo`'s, or one per image."""
        if embedding.dim() == 1:
            embedding = embedding.expand(len(images), -1)
        return self(images, embedding)


class _FeatureMapBackbone(nn.Module):
    """What torchvision's FasterRCNN constructor needs of a backbone (its channel count); the
    conditioned features are computed by ConditionedDetector.features, not here."""

    def __init__(self, channels: int):
        super().__init__()
        self.out_channels = channels

    def forward(self, x):  # never called
        raise RuntimeError("the conditioned detector computes its features itself")


class ConditionedBoxHead(nn.Module):
    """torchvision's TwoMLPHead with FiLM on its hidden layer: pooled RoI features (R, C + K, r, r)
    whose last K channels hold the tiled task embedding; the embedding (their mean) gives
    (gamma, beta) for the RoI's representation, so the classifier can tell the commanded object
    from the others by what the demonstration shows."""

    def __init__(self, channels: int, embedding_channels: int, roi_size: int, hidden: int):
        super().__init__()
        self.visual = channels
        self.fc6 = nn.Linear(channels * roi_size ** 2, hidden)
        self.fc7 = nn.Linear(hidden, hidden)
        self.film = nn.Linear(embedding_channels, 2 * hidden)

    def forward(self, x):
        h = torch.relu(self.fc6(x[:, :self.visual].flatten(1)))
        return _modulated(self.fc7, h, self.film, x[:, self.visual:])


def _modulated(fc7: nn.Linear, h: torch.Tensor, film: nn.Linear, tiles: torch.Tensor) -> torch.Tensor:
    """relu(fc7(h * (1 + gamma) + beta)), (gamma, beta) = film(the mean of the RoI's tiled channels)."""
    gamma, beta = film(tiles.mean(dim=(2, 3))).chunk(2, dim=1)
    return torch.relu(fc7(h * (1 + gamma) + beta))


class SplitBoxHead(nn.Module):
    """The box head of `condition` "split": pooled RoI features (R, C + 2K, r, r), the visual
    channels, then K tiled from the pick's embedding and K from the place's. One hidden layer of
    the visual features, then three representations side by side (R, 3 * hidden): unmodulated
    (background and the box regression), FiLM-modulated by the pick (target / no-target) and by
    the place (target-place / no-target-place); `SplitPredictor` reads each class off its own."""

    def __init__(self, channels: int, embedding_channels: int, roi_size: int, hidden: int):
        super().__init__()
        self.visual, self.tiles = channels, embedding_channels
        self.fc6 = nn.Linear(channels * roi_size ** 2, hidden)
        self.fc7 = nn.Linear(hidden, hidden)
        self.film_pick = nn.Linear(embedding_channels, 2 * hidden)
        self.film_place = nn.Linear(embedding_channels, 2 * hidden)

    def forward(self, x):
        v, k = self.visual, self.tiles
        h = torch.relu(self.fc6(x[:, :v].flatten(1)))
        return torch.cat([torch.relu(self.fc7(h)), _modulated(self.fc7, h, self.film_pick, x[:, v:v + k]),
                          _modulated(self.fc7, h, self.film_place, x[:, v + k:])], dim=1)


class SplitPredictor(nn.Module):
    """Class logits and box deltas of `SplitBoxHead`'s three representations (R, 3 * hidden):
    background from the unmodulated one, COD_CLASSES' two target classes from the pick's, its two
    place classes from the place's, every class's box deltas from the unmodulated one."""

    def __init__(self, hidden: int, classes: int):
        super().__init__()
        self.hidden = hidden
        self.background, self.target, self.place = nn.Linear(hidden, 1), nn.Linear(hidden, 2), nn.Linear(hidden, 2)
        self.bbox_pred = nn.Linear(hidden, 4 * classes)

    def forward(self, x):
        visual, pick, place = x.split(self.hidden, dim=1)
        logits = torch.cat([self.background(visual), self.target(pick), self.place(place)], dim=1)
        return logits, self.bbox_pred(visual)


def _box_head(c: CODConfig, channels: int, embedding_channels: int) -> tuple[nn.Module, nn.Module]:
    """(box head, box predictor): conditioned when the feature map carries tiled channels, split
    by command part with `condition` "split" (then `embedding_channels` counts both parts' tiles)."""
    classes = len(c.classes) + 1  # + background
    if c.condition == "split":
        return SplitBoxHead(channels, embedding_channels // 2, c.roi_size, c.box_head), SplitPredictor(c.box_head, classes)
    head = (ConditionedBoxHead(channels, embedding_channels, c.roi_size, c.box_head) if embedding_channels
            else TwoMLPHead(channels * c.roi_size ** 2, c.box_head))
    return head, FastRCNNPredictor(c.box_head, classes)


def _faster_rcnn(c: CODConfig, channels: int, embedding_channels: int) -> FasterRCNN:
    """torchvision's Faster R-CNN parts sized for small images: one feature map, a small box head
    (`_box_head`)."""
    anchors = AnchorGenerator(sizes=(c.anchor_sizes,), aspect_ratios=(c.aspect_ratios,))
    roi_pool = MultiScaleRoIAlign(featmap_names=["0"], output_size=c.roi_size, sampling_ratio=2)
    box_head, box_predictor = _box_head(c, channels, embedding_channels)
    return FasterRCNN(
        _FeatureMapBackbone(channels + embedding_channels), num_classes=None, min_size=c.image_size, max_size=c.image_size,
        image_mean=list(IMAGE_MEAN), image_std=list(IMAGE_STD), rpn_anchor_generator=anchors,
        box_roi_pool=roi_pool, box_head=box_head, box_predictor=box_predictor,
        rpn_pre_nms_top_n_train=c.rpn_train[0], rpn_post_nms_top_n_train=c.rpn_train[1],
        rpn_pre_nms_top_n_test=c.rpn_test[0], rpn_post_nms_top_n_test=c.rpn_test[1],
        box_detections_per_img=c.detections_per_image, box_score_thresh=0.01,
        box_batch_size_per_image=c.rois_per_image)
