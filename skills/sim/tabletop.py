"""The tabletop scene both tasks share: a table, one arm, a front camera, objects with 3-D boxes.

`TabletopEnv` is an abstract robosuite `ManipulationEnv`; the two tasks
(`blocks.TabletopBlocks`, `pick_place.PickPlaceBins`) add their objects and
places. Cameras are rendered only when asked (`render`), so a step without
images costs physics only.
"""
from __future__ import annotations

import numpy as np

from skills.sim import load_robosuite

load_robosuite()
import robosuite.macros as macros  # noqa: E402
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv  # noqa: E402
from robosuite.models.arenas import TableArena  # noqa: E402
from robosuite.models.tasks import ManipulationTask  # noqa: E402
from robosuite.utils.camera_utils import get_real_depth_map  # noqa: E402

from domains.blocksworld.tabletop import TABLE_TOP_Z
from skills.sim import camera as cam
from skills.sim import ROBOTS, preload_triton
from skills.sim.objects import FixedPlace

EYE_IN_HAND = "robot0_eye_in_hand"


class TabletopEnv(ManipulationEnv):
    """One arm at a table. Subclasses define `_make_objects()`, `_place_objects()` and `fixed_places`.

    Args: robot ("ur5e" or "panda"), camera_size (square images, pixels),
    eye_in_hand (also render the wrist camera), seed.
    """

    table_full_size = (0.8, 1.0, 0.05)
    front_camera = dict(pos=(0.5, 0.0, 1.3), target=(-0.03, 0.0, 0.8), fovy=50.0)  # facing the robot

    def __init__(self, robot: str = "ur5e", camera_size: int = 128, eye_in_hand: bool = False,
                 seed: int | None = None, control_freq: int = 20, horizon: int = 500):
        if robot not in ROBOTS:
            raise ValueError(f"unknown robot {robot!r}; choose from {', '.join(ROBOTS)}")
        preload_triton()
        self.robot_key = robot
        self.camera_size = int(camera_size)
        self.camera_names = ["front"] + ([EYE_IN_HAND] if eye_in_hand else [])
        self.movable: dict = {}  # name -> robosuite MujocoObject
        self.fixed_places: dict[str, FixedPlace] = {}
        robot_name, gripper = ROBOTS[robot]
        super().__init__(
            robots=robot_name, gripper_types=gripper, use_camera_obs=False,
            has_renderer=False, has_offscreen_renderer=True, render_camera=None,
            control_freq=control_freq, horizon=horizon, ignore_done=True, hard_reset=False,
            camera_names=self.camera_names, camera_heights=self.camera_size,
            camera_widths=self.camera_size, seed=seed,
        )

    # --- model -------------------------------------------------------------------------
    def _load_model(self):
        super()._load_model()
        robot_model = self.robots[0].robot_model
        if self.robot_key == "ur5e":
            _rigid_robotiq_linkage(robot_model, self.robots[0].gripper["right"])
        robot_model.set_base_xpos(robot_model.base_xpos_offset["table"](self.table_full_size[0]))
        arena = TableArena(table_full_size=self.table_full_size, table_friction=(1.0, 5e-3, 1e-4),
                           table_offset=(0, 0, TABLE_TOP_Z))
        arena.set_origin([0, 0, 0])
        front = self.front_camera
        arena.set_camera("front", pos=front["pos"], quat=cam.look_at_quat(front["pos"], front["target"]),
                         camera_attribs={"fovy": str(front["fovy"])})
        self.movable = self._make_objects()
        self._add_fixed_places(arena)
        self.model = ManipulationTask(mujoco_arena=arena, mujoco_robots=[robot_model],
                                      mujoco_objects=list(self.movable.values()))

    def _make_objects(self) -> dict:
        raise NotImplementedError

    def _add_fixed_places(self, arena) -> None:
        raise NotImplementedError

    def _place_objects(self) -> None:
        """Set the free joints of the movable objects for a new episode."""
        raise NotImplementedError

    def _setup_references(self):
        super()._setup_references()
        self.body_ids = {n: self.sim.model.body_name2id(o.root_body) for n, o in self.movable.items()}
        self.joint_names = {n: o.joints[0] for n, o in self.movable.items()}
        gripper = self.robots[0].gripper["right"]
        self._finger_side = {}  # gripper collision geom id -> "left" | "right"
        for geom in gripper.contact_geoms:
            local = geom[len(gripper.naming_prefix):]
            side = "left" if "left" in local else "right" if "right" in local else None
            if side:
                self._finger_side[self.sim.model.geom_name2id(geom)] = side

    def _reset_internal(self):
        super()._reset_internal()
        self._place_objects()
        self.sim.forward()

    def reward(self, action=None):
        return 0.0

    def _check_success(self):
        return False

    # --- state -------------------------------------------------------------------------
    def set_object_pose(self, name: str, pos, yaw: float = 0.0) -> None:
        quat = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        self.sim.data.set_joint_qpos(self.joint_names[name], np.concatenate([pos, quat]))

    def object_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation matrix (3, 3)) of a movable object's body."""
        body = self.body_ids[name]
        return (np.array(self.sim.data.body_xpos[body]),
                np.array(self.sim.data.body_xmat[body]).reshape(3, 3))

    def object_half_size(self, name: str) -> np.ndarray:
        return np.asarray(self.movable[name].size, dtype=float)

    def object_names(self) -> list[str]:
        """Movable objects first, then fixed places: the row order of every box array."""
        return list(self.movable) + list(self.fixed_places)

    def eef_pos(self) -> np.ndarray:
        return np.array(self.sim.data.site_xpos[self.robots[0].eef_site_id["right"]])

    def eef_rot(self) -> np.ndarray:
        return np.array(self.sim.data.site_xmat[self.robots[0].eef_site_id["right"]]).reshape(3, 3)

    def is_grasping(self, name: str) -> bool:
        """Both fingers (any of their collision geoms) touch the object."""
        object_geoms = {self.sim.model.geom_name2id(g) for g in self.movable[name].contact_geoms}
        touching = set()
        for contact in self.sim.data.contact[: self.sim.data.ncon]:
            for mine, other in ((contact.geom1, contact.geom2), (contact.geom2, contact.geom1)):
                if other in object_geoms and mine in self._finger_side:
                    touching.add(self._finger_side[mine])
        return touching == {"left", "right"}

    def proprioception(self) -> dict[str, np.ndarray]:
        """Joint positions and the gripper's finger joint positions, as robosuite names them."""
        robot = self.robots[0]
        grip = robot._ref_gripper_joint_pos_indexes["right"]
        return {"robot0_joint_pos": np.array(self.sim.data.qpos[robot._ref_joint_pos_indexes]),
                "robot0_gripper_qpos": np.array(self.sim.data.qpos[grip]),
                "robot0_eef_pos": self.eef_pos()}

    def flat_state(self) -> np.ndarray:
        return np.array(self.sim.get_state().flatten())

    def restore_state(self, state) -> None:
        self.sim.set_state_from_flattened(np.asarray(state))
        self.sim.forward()

    # --- cameras -----------------------------------------------------------------------
    def camera_model(self, name: str = "front") -> tuple[np.ndarray, np.ndarray]:
        """(intrinsics 3x3, camera-to-world 4x4 in the optical convention) of a camera."""
        cid = self.sim.model.camera_name2id(name)
        fovy = float(self.sim.model.cam_fovy[cid])
        return (cam.intrinsic_matrix(fovy, self.camera_size, self.camera_size),
                cam.extrinsic_matrix(self.sim.data.cam_xpos[cid], self.sim.data.cam_xmat[cid]))

    def camera_image(self, name: str = "front", depth: bool = True, segmentation: bool = False) -> dict:
        """RGB (H, W, 3) uint8 and depth (H, W) float32 metres, row 0 at the top.

        With `segmentation`, also `segmentation` (H, W) int32: the MuJoCo geom id per pixel, -1 for none.
        """
        size = self.camera_size
        context = getattr(self.sim, "_render_context_offscreen", None)
        if context is not None:  # robosuite renders into whichever GL context is current: make it ours
            context.gl_ctx.make_current()  # (another env, e.g. a demonstrator's, may have rendered since)
        rgb, z = self.sim.render(width=size, height=size, camera_name=name, depth=True)
        flip = macros.IMAGE_CONVENTION == "opengl"
        out = {"rgb": np.ascontiguousarray(rgb[::-1] if flip else rgb)}
        if depth:
            metres = get_real_depth_map(self.sim, z).astype(np.float32)
            out["depth"] = np.ascontiguousarray(metres[::-1] if flip else metres)
        if segmentation:
            seg = self.sim.render(width=size, height=size, camera_name=name, segmentation=True)
            geom_ids = np.where(seg[..., 0] == 5, seg[..., 1], -1).astype(np.int32)  # 5 = mjOBJ_GEOM
            out["segmentation"] = np.ascontiguousarray(geom_ids[::-1] if flip else geom_ids)
        return out

    def ground_truth_boxes(self, name: str = "front") -> np.ndarray:
        """(N, 4) [x1, y1, x2, y2] per object in `object_names()` order (eq. 2.4); NaN when out of view."""
        intrinsics, pose = self.camera_model(name)
        boxes = []
        for obj in self.movable:
            center, rot = self.object_pose(obj)
            corners = cam.box_corners(center, self.object_half_size(obj), rot)
            boxes.append(cam.project_box(corners, intrinsics, pose, self.camera_size, self.camera_size))
        for place in self.fixed_places.values():
            boxes.append(cam.project_box(place.corners(), intrinsics, pose,
                                         self.camera_size, self.camera_size))
        return np.array(boxes, dtype=np.float32)

    def object_geom_ids(self, name: str) -> list[int]:
        """MuJoCo geom ids that render a movable object (for segmentation masks)."""
        obj = self.movable[name]
        return [self.sim.model.geom_name2id(g) for g in obj.visual_geoms + obj.contact_geoms]


def _rigid_robotiq_linkage(robot_model, gripper) -> None:
    """Make robosuite's Robotiq 2F-85 a parallel-jaw four-bar linkage.

    robosuite 1.5.2 couples the links with soft tendons only; on MuJoCo 3.9 the
    links then collide with each other and the fingers stall about 6 cm apart,
    too wide for a 5 cm cube. Joint equalities tie the inner knuckle to the
    driven knuckle and keep the finger pads parallel; the links' self-contacts
    are excluded.
    """
    import xml.etree.ElementTree as ET

    prefix = gripper.naming_prefix
    equality = robot_model.root.find("equality")
    if equality is None:
        equality = ET.SubElement(robot_model.root, "equality")
    for side, driver in (("left", "finger_joint"), ("right", "right_outer_knuckle_joint")):
        for joint, sign in ((f"{side}_inner_knuckle_joint", 1), (f"{side}_inner_finger_joint", -1)):
            equality.append(ET.Element("joint", joint1=prefix + joint, joint2=prefix + driver,
                                       polycoef=f"0 {sign} 0 0 0", solref="0.005 1"))
        links = [f"{prefix}{side}_{link}" for link in
                 ("outer_knuckle", "inner_knuckle", "inner_finger")]
        for i, first in enumerate(links):
            for second in links[i + 1:]:
                robot_model.contact.append(ET.Element("exclude", body1=first, body2=second))

