"""PDDL domains bundled with the project, and their problem generators."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent
BLOCKSWORLD_DOMAIN = ROOT / "blocksworld" / "domain.pddl"
DEFAULT_SCENE_PROBLEM = ROOT / "blocksworld" / "scene-default.pddl"
