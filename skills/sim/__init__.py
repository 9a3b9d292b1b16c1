"""robosuite environments of the project. Importing this package registers them with
`robosuite.make` (robosuite registers every `ManipulationEnv` subclass on definition)."""
import importlib.util

# Mesa's software OpenGL (llvmpipe, behind MUJOCO_GL=egl) and triton (which torch imports lazily,
# e.g. from torch.optim) carry different LLVMs: importing triton after an EGL context exists
# segfaults the process. Loading it first is safe, so do that wherever it is installed.
if importlib.util.find_spec("triton") is not None:
    import triton  # noqa: F401
from skills.sim.blocks import TabletopBlocks  # noqa: E402
from skills.sim.pick_place import PickPlaceBins  # noqa: E402

ENVS = {"blocks": TabletopBlocks, "pick-place": PickPlaceBins}


def make_env(env: str, **kwargs):
    """The environment `env` ("blocks" or "pick-place"); keyword arguments go to its constructor."""
    if env not in ENVS:
        raise ValueError(f"unknown env {env!r}; choose from {', '.join(ENVS)}")
    return ENVS[env](**kwargs)
