"""From a camera's view to BlocksWorld facts: boxes + depth -> 3-D cube centres -> facts.

Each box is named by the colour inside it (the cube colours of `domains.blocksworld.tabletop`;
boxes of grey slots or of no known colour are ignored), lifted to 3-D with the depth image and
the camera model (intrinsics K, camera-to-world pose in the optical convention: x right, y down,
z forward; depth is the distance along z), and the centres go through the same geometry as the
ground truth (`facts_from_positions`). A cube's visible surface lies up to half a cube in front
of its centre, so the centre is taken half a cube further along the horizontal view direction,
and its height is snapped to the resting level (table + k cube edges) nearest its top face.
From one view a tower can hide the lower cubes of a tower behind it; one hidden cube is filled
in where the seen cubes make its place certain (`facts_with_hidden`).
"""
from __future__ import annotations

import numpy as np

from domains.blocksworld.tabletop import COLOURS, CUBE_HALF, TABLE_TOP_Z, facts_from_positions, rests_on

MIN_COLOUR_PIXELS = 4
COLOUR_DISTANCE = 0.28  # largest RGB distance (0-1 scale) of a pixel from a cube's colour, lit or shaded


def colour_masks(image: np.ndarray, colours=COLOURS) -> dict[str, np.ndarray]:
    """Per colour name, the pixels whose chromaticity is near that colour's (robust to shading)."""
    rgb = image.astype(np.float32) / 255
    chroma = rgb / np.maximum(rgb.max(axis=2, keepdims=True), 1e-3)
    bright = rgb.max(axis=2) > 0.15
    masks = {}
    for name, rgba in colours.items():
        ref = np.asarray(rgba[:3], np.float32)
        ref = ref / ref.max()
        masks[name] = bright & (np.linalg.norm(chroma - ref, axis=2) < COLOUR_DISTANCE)
    return masks


def box_pixels(box, mask: np.ndarray) -> int:
    """How many pixels of `mask` lie inside `box` [x1, y1, x2, y2]."""
    x1, y1, x2, y2 = (max(int(round(v)), 0) for v in box)
    return int(mask[y1:y2, x1:x2].sum())


def name_boxes(boxes, masks: dict[str, np.ndarray]) -> dict[int, str]:
    """Box index -> colour, each colour and box used at most once, by the assignment with the most
    pixels of the assigned colours inside their boxes in total (a box also holds pixels of the
    cubes it overlaps, e.g. the one above it in a tower, so a box is not simply named by its
    commonest colour, nor greedily); pairs under MIN_COLOUR_PIXELS are not named."""
    from scipy.optimize import linear_sum_assignment

    colours = list(masks)
    if not len(boxes) or not colours:
        return {}
    counts = np.array([[box_pixels(box, masks[c]) for c in colours] for box in boxes])
    rows, cols = linear_sum_assignment(counts, maximize=True)
    return {int(i): colours[j] for i, j in zip(rows, cols) if counts[i, j] >= MIN_COLOUR_PIXELS}


def backproject(pixels: np.ndarray, depth: np.ndarray, intrinsics: np.ndarray, camera_to_world: np.ndarray):
    """World points (N, 3) of pixel centres (N, 2) [column, row] at their depths (N,)."""
    uv1 = np.column_stack([pixels + 0.5, np.ones(len(pixels))])
    rays = uv1 @ np.linalg.inv(intrinsics).T
    camera = rays * depth[:, None]
    return camera @ camera_to_world[:3, :3].T + camera_to_world[:3, 3]


def cube_centre(box, mask: np.ndarray, depth: np.ndarray, intrinsics, camera_to_world) -> np.ndarray | None:
    """The centre of the cube whose visible pixels are `mask` inside `box`, or None if none are."""
    x1, y1, x2, y2 = (int(round(v)) for v in box)
    inside = np.zeros_like(mask)
    inside[max(y1, 0):max(y2, 0), max(x1, 0):max(x2, 0)] = True
    rows, cols = np.nonzero(mask & inside)
    if len(rows) < MIN_COLOUR_PIXELS:
        return None
    points = backproject(np.column_stack([cols, rows]).astype(float), depth[rows, cols], intrinsics, camera_to_world)
    surface = np.median(points, axis=0)
    view = surface - camera_to_world[:3, 3]
    view[2] = 0.0
    centre = surface + CUBE_HALF * view / max(np.linalg.norm(view), 1e-6)
    top = np.percentile(points[:, 2], 90)  # the top face, which the elevated camera sees
    level = max(0, round((top - TABLE_TOP_Z - 2 * CUBE_HALF) / (2 * CUBE_HALF)))
    centre[2] = TABLE_TOP_Z + CUBE_HALF + level * 2 * CUBE_HALF
    return centre


def cube_positions(boxes, image: np.ndarray, depth: np.ndarray, intrinsics, camera_to_world,
                   cubes=None) -> dict[str, np.ndarray]:
    """3-D centres of the cubes in `boxes`, each named by its colour (only `cubes` if given)."""
    masks = colour_masks(image, {c: COLOURS[c] for c in (cubes or COLOURS)})
    positions = {}
    for i, name in name_boxes(boxes, masks).items():
        centre = cube_centre(boxes[i], masks[name], depth, intrinsics, camera_to_world)
        if centre is not None:
            positions[name] = centre
    return positions


def missing_supports(positions: dict[str, np.ndarray]) -> list[np.ndarray]:
    """Centres where a cube must be but none was seen: under every seen cube above the table with no
    seen cube below it, and so on down to the table."""
    gaps = []
    for pos in positions.values():
        below = pos - np.array([0.0, 0.0, 2 * CUBE_HALF])
        while below[2] > TABLE_TOP_Z and not any(rests_on(pos, p) for p in [*positions.values(), *gaps]):
            gaps.append(below)
            pos, below = below, below - np.array([0.0, 0.0, 2 * CUBE_HALF])
    return gaps


def facts_with_hidden(positions: dict[str, np.ndarray], cubes) -> set[str]:
    """BlocksWorld facts of the cubes at `positions`, and of the one cube of `cubes` not seen when
    there is exactly one (a tower in front hides a tower behind it from a single view) and where
    it is is certain: under the one seen cube that lacks a support, or, when none lacks one, on
    the table with nothing on it. With more cubes unseen, they are left out."""
    unseen = [c for c in cubes if c not in positions]
    gaps = missing_supports(positions) if len(unseen) == 1 else []
    if len(unseen) == 1 and len(gaps) == 1:
        positions = {**positions, unseen[0]: gaps[0]}
    facts = facts_from_positions(positions)
    if len(unseen) == 1 and not gaps:
        facts |= {f"(on-table {unseen[0]})", f"(clear {unseen[0]})"}
    return facts


def scene_facts(boxes, image, depth, intrinsics, camera_to_world, cubes=None) -> set[str]:
    """BlocksWorld facts (hand empty) of the cubes seen in `boxes`, and of a hidden one where
    `facts_with_hidden` can place it (given `cubes`)."""
    positions = cube_positions(boxes, image, depth, intrinsics, camera_to_world, cubes)
    return facts_with_hidden(positions, cubes) if cubes else facts_from_positions(positions)
