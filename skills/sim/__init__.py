"""robosuite environments of the project, made by name: `make_env("blocks", ...)`.

This package is the one place that prepares the simulator's process: importing it sets
`MUJOCO_GL=egl` (headless rendering) unless already set and keeps robosuite's start-up
warnings (private macro file, robosuite_models, mink, gym) out of the output unless `VERBOSE`
(the CLI's `--verbose`). robosuite itself loads only with an env (`make_env`, `env_class`);
importing `skills.sim.blocks` / `skills.sim.pick_place` registers its env with `robosuite.make`.
"""
from __future__ import annotations

import importlib
import importlib.util
import logging
import os

os.environ.setdefault("MUJOCO_GL", "egl")
VERBOSE = False
ROBOTS = {"ur5e": ("UR5e", "Robotiq85Gripper"), "panda": ("Panda", "PandaGripper")}  # agent, demonstrator
ENVS = {"blocks": ("skills.sim.blocks", "TabletopBlocks"), "pick-place": ("skills.sim.pick_place", "PickPlaceBins")}


def _quiet_robosuite(record: logging.LogRecord) -> bool:
    return VERBOSE or record.levelno >= logging.ERROR


logging.getLogger("robosuite_logs").addFilter(_quiet_robosuite)  # robosuite's own logger


def preload_triton() -> None:
    """Import triton, if installed, before the first rendering context exists.

    Mesa's software OpenGL (llvmpipe, behind MUJOCO_GL=egl) and triton (which torch imports
    lazily, e.g. from torch.optim) carry different LLVMs: importing triton after an EGL context
    exists segfaults the process; importing it first is safe."""
    if importlib.util.find_spec("triton") is not None:
        import triton  # noqa: F401


def load_robosuite() -> None:
    """Import robosuite (with the env base class, which pulls in its wrappers) once, its start-up
    prints (gym / gymnasium) kept off stdout unless `VERBOSE`. The env modules call this before
    their own robosuite imports, so no import order lets the prints through."""
    import contextlib
    import io
    import sys

    if "robosuite.environments.manipulation.manipulation_env" in sys.modules:
        return
    with contextlib.nullcontext() if VERBOSE else contextlib.redirect_stdout(io.StringIO()):
        import robosuite.environments.manipulation.manipulation_env  # noqa: F401
        import robosuite.utils.camera_utils  # noqa: F401  (imports robosuite.wrappers, which prints)


def env_class(env: str):
    """The env class of `env` ("blocks" or "pick-place"); ValueError for another name."""
    if env not in ENVS:
        raise ValueError(f"unknown env {env!r}; choose from {', '.join(ENVS)}")
    module, name = ENVS[env]
    return getattr(importlib.import_module(module), name)


def make_env(env: str, **kwargs):
    """The environment `env`; keyword arguments go to its constructor."""
    preload_triton()
    return env_class(env)(**kwargs)
