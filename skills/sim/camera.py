"""Pinhole camera model of a MuJoCo camera and the thesis' ground-truth boxes (eq. 2.4).

Images use the top-left origin: row 0 is the top of the picture, x grows to the
right and y downwards. MuJoCo cameras look along their local -z with +y up.
"""
from __future__ import annotations

import numpy as np


def look_at_quat(position, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) of a camera at `position` looking at `target`."""
    position, target, up = (np.asarray(v, dtype=float) for v in (position, target, up))
    back = position - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    cam_up = np.cross(back, right)
    return _matrix_to_quat(np.stack([right, cam_up, back], axis=1))


def _matrix_to_quat(m: np.ndarray) -> np.ndarray:
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = np.copysign(np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0, m[2, 1] - m[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0, m[0, 2] - m[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0, m[1, 0] - m[0, 1])
    return np.array([w, x, y, z])


def focal_length(fovy_degrees: float, height: int) -> float:
    """f = 0.5 h / tan(fov_y / 2) for MuJoCo's full vertical field of view."""
    return 0.5 * height / np.tan(np.radians(fovy_degrees) / 2.0)


def intrinsic_matrix(fovy_degrees: float, height: int, width: int) -> np.ndarray:
    """3x3 K in the top-left image convention (x right, y down, optical axis +z)."""
    f = focal_length(fovy_degrees, height)
    return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])


def extrinsic_matrix(cam_pos, cam_xmat) -> np.ndarray:
    """4x4 camera-to-world pose in the optical convention (x right, y down, z forward)."""
    rot = np.asarray(cam_xmat, dtype=float).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    pose = np.eye(4)
    pose[:3, :3] = rot
    pose[:3, 3] = cam_pos
    return pose


def project(points_world: np.ndarray, intrinsics: np.ndarray, camera_to_world: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points (N, 3); points behind the camera give NaN."""
    world_to_camera = np.linalg.inv(camera_to_world)
    homogeneous = np.concatenate([points_world, np.ones((len(points_world), 1))], axis=1)
    p_cam = (world_to_camera @ homogeneous.T)[:3]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (intrinsics @ p_cam)[:2] / p_cam[2]
    uv[:, p_cam[2] <= 1e-6] = np.nan
    return uv.T


def box_corners(center, half_size, rotation) -> np.ndarray:
    """The 8 corners (8, 3) of an oriented 3-D box in world coordinates."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return np.asarray(center) + (signs * np.asarray(half_size)) @ np.asarray(rotation).reshape(3, 3).T


def project_box(corners_world, intrinsics, camera_to_world, height: int, width: int) -> np.ndarray:
    """[x1, y1, x2, y2] in pixels: min / max of the projected corners, clipped to the image.

    A box wholly outside the image (or behind the camera) is all NaN.
    """
    uv = project(np.asarray(corners_world, dtype=float), intrinsics, camera_to_world)
    if np.isnan(uv).any():
        return np.full(4, np.nan)
    x1, y1 = uv.min(axis=0)
    x2, y2 = uv.max(axis=0)
    if x2 < 0 or y2 < 0 or x1 > width or y1 > height:
        return np.full(4, np.nan)
    return np.array([max(x1, 0.0), max(y1, 0.0), min(x2, float(width)), min(y2, float(height))])


def box_iou(a, b) -> float:
    """Intersection over union of two [x1, y1, x2, y2] boxes."""
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return float(inter / union) if union > 0 else 0.0
