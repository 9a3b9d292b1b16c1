"""The per-dataset frame cache (skills/render_cache.py): what a cached render is keyed on."""
import numpy as np

from skills.render_cache import cached_all


def test_a_dataset_renders_again_only_for_a_setting_its_render_depends_on(tmp_path):
    agent, demo = tmp_path / "agent.hdf5", tmp_path / "demo.hdf5"
    agent.write_bytes(b"a")
    demo.write_bytes(b"d")
    rendered = []

    def render(path, size, frames, progress=None):
        rendered.append(path.name)
        return {"x": np.full(2, size if path == agent else frames)}

    depends = lambda path: ("size",) if path == agent else ("frames",)
    load = lambda **settings: cached_all([agent, demo], tmp_path / "cache", settings, render, {"v": 1},
                                         depends=depends)
    assert [a["x"][0] for a in load(size=3, frames=4)] == [3, 4]
    assert [a["x"][0] for a in load(size=3, frames=5)] == [3, 5]  # the agent's from the cache
    assert rendered == ["agent.hdf5", "demo.hdf5", "demo.hdf5"]
    load(size=3, frames=4)  # both cached
    assert rendered == ["agent.hdf5", "demo.hdf5", "demo.hdf5"]
    assert len(list((tmp_path / "cache").iterdir())) == 3
    # without `depends`, every setting keys every dataset
    cached_all([agent], tmp_path / "cache", dict(size=3, frames=6), render, {"v": 1})
    assert rendered[-1] == "agent.hdf5"


def test_every_setting_a_renderer_takes_keys_the_datasets_of_one_robot_or_both():
    """A new render setting left out of a RENDER_DEPENDS would serve stale frames: it fails here."""
    import inspect

    from perception.cod import data as cod_data
    from skills.policy.occp import data as policy_data

    for render, depends in ((policy_data.render_steps, policy_data.RENDER_DEPENDS),
                            (cod_data.render_dataset, cod_data.RENDER_DEPENDS)):
        takes = set(inspect.signature(render).parameters) - {"path", "progress"}
        assert set(depends.agent) | set(depends.demonstrator) == takes
        assert "image_size" in depends.agent and "image_size" in depends.demonstrator  # the camera's size
