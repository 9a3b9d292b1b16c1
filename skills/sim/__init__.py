"""robosuite environments of the project. Importing this package registers them with
`robosuite.make` (robosuite registers every `ManipulationEnv` subclass on definition)."""
from skills.sim.blocks import TabletopBlocks
from skills.sim.pick_place import PickPlaceBins

ENVS = {"blocks": TabletopBlocks, "pick-place": PickPlaceBins}


def make_env(env: str, **kwargs):
    """The environment `env` ("blocks" or "pick-place"); keyword arguments go to its constructor."""
    if env not in ENVS:
        raise ValueError(f"unknown env {env!r}; choose from {', '.join(ENVS)}")
    return ENVS[env](**kwargs)
