"""HDF5 datasets of episodes in robomimic's layout, written so that a crash loses at most one episode.

Final file::

    data/                     attrs: env_args (JSON), total (steps), episodes, format
      demo_<i>/               attrs: num_samples, variation, command (JSON), success,
                                     outcome (JSON), seed, sim_errors, object_names, labels, phase_names,
                                     camera_intrinsics (JSON: camera -> 3x3 K)
        actions   (T, 7)      float32, the arm's normalised OSC_POSE deltas + gripper
        states    (T, S)      float64, flattened MuJoCo state for exact replay
        rewards, dones (T,)
        phases    (T,)        int8, index into phase_names
        obs/<key> (T, ...)    <camera>_image uint8 (H, W, 3), <camera>_depth float32 metres,
                              <camera>_extrinsics float32 (4, 4) camera-to-world (optical axes:
                              x right, y down, z forward), robot0_joint_pos, robot0_gripper_qpos,
                              robot0_eef_pos
        boxes/<camera> (T, N, 4) float32 ground-truth [x1, y1, x2, y2] per object_names
    mask/<variation>          names of the episodes of one command variation (robomimic filter keys;
                              the variation's "/" written as ".")

While collecting, each finished episode is its own file `<out>.parts/demo_<i>.hdf5`
(written to a temporary name, then renamed); the final file is assembled from
them (again via a temporary name) once all are there.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np

from planner.files import atomic_path, write_atomic
from skills.errors import DatasetError  # noqa: F401  (raised here; callers catch it from either module)

FORMAT = "tamp-vcil-episodes/1"
IMAGE_COMPRESSION = {"compression": "gzip", "compression_opts": 4}


def parts_dir(out: Path) -> Path:
    return Path(str(out) + ".parts")


def write_part(out: Path, index: int, episode, seed: int, sim_errors: int = 0) -> Path:
    """Write one episode atomically as `<out>.parts/demo_<index>.hdf5`.

    `seed` is the seed the episode ran with; `sim_errors` how many earlier tries MuJoCo aborted."""
    from skills.scripted import PHASES

    folder = parts_dir(out)
    folder.mkdir(parents=True, exist_ok=True)
    final = folder / f"demo_{index}.hdf5"
    arrays = episode.arrays()
    with atomic_path(final) as tmp, h5py.File(tmp, "w") as f:
        g = f.create_group(f"demo_{index}")
        n = len(arrays["actions"])
        g.attrs.update(num_samples=n, variation=episode.command.variation, seed=seed, sim_errors=sim_errors,
                       command=json.dumps(episode.command.to_dict()), success=bool(episode.outcome.success),
                       outcome=json.dumps(episode.outcome.to_dict()),
                       object_names=json.dumps(episode.object_names), labels=json.dumps(episode.labels),
                       camera_intrinsics=json.dumps(episode.intrinsics),
                       phase_names=json.dumps(list(PHASES)))
        g.create_dataset("actions", data=arrays["actions"].astype(np.float32))
        g.create_dataset("states", data=arrays["states"])
        g.create_dataset("phases", data=arrays["phases"].astype(np.int8))
        g.create_dataset("rewards", data=np.zeros(n, dtype=np.float32))
        g.create_dataset("dones", data=(np.arange(n) == n - 1).astype(np.uint8))
        for key, value in arrays.items():
            if key.startswith(("obs/", "boxes/")):
                opts = IMAGE_COMPRESSION if value.ndim >= 3 and key.startswith("obs/") else {}
                g.create_dataset(key, data=value, **opts)
        g.attrs["complete"] = True
    return final


def _changed(earlier: dict, settings: dict) -> list[str]:
    """The keys of `settings` whose values differ from `earlier`'s (compared as JSON)."""
    return sorted(k for k in settings if earlier.get(k) != json.loads(json.dumps(settings[k])))


def claim_parts(out: Path, settings: dict) -> None:
    """Record the settings of a collection in its parts folder, or check that a resumed run uses the same."""
    folder = parts_dir(out)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "settings.json"
    if path.exists():
        changed = _changed(json.loads(path.read_text()), settings)
        if changed:
            raise DatasetError(f"{folder}: started with other settings ({', '.join(changed)} differ); "
                               "rerun with the same options or remove the folder")
        return
    write_atomic(path, json.dumps(settings, indent=1))


def check_finished(out: Path, settings: dict) -> None:
    """DatasetError unless `out` is a finished dataset collected with `settings` (datasets written
    before the settings were stored are checked on their env settings and episode count)."""
    if Path(out).is_dir():
        raise DatasetError(f"{out}: a folder, not a dataset file")
    with open_dataset(out) as f:
        stored = f["data"].attrs.get("settings")
        earlier = json.loads(stored) if stored is not None else {
            "env_args": json.loads(f["data"].attrs["env_args"]), "episodes": int(f["data"].attrs["episodes"])}
    changed = _changed(earlier, {k: v for k, v in settings.items() if k in earlier})
    if changed:
        raise DatasetError(f"{out}: a finished dataset collected with other settings ({', '.join(changed)} differ); "
                           "choose another --out or remove it")


def finished_parts(out: Path) -> set[int]:
    """Indices of the episodes already written; unreadable leftovers are removed."""
    done = set()
    folder = parts_dir(out)
    if not folder.is_dir():
        return done
    for path in folder.glob("demo_*.hdf5"):
        index = int(path.stem.split("_")[1])
        try:
            with h5py.File(path, "r") as f:
                if f[f"demo_{index}"].attrs.get("complete"):
                    done.add(index)
                    continue
        except (OSError, KeyError):
            pass
        path.unlink()
    for stale in folder.glob(".demo_*.tmp"):
        stale.unlink()
    return done


def assemble(out: Path, count: int, env_args: dict, settings: dict | None = None) -> Path:
    """Merge the `count` parts into `out` (atomically, recording the collection's `settings`) and
    remove the parts folder."""
    folder = parts_dir(out)
    masks: dict[str, list[str]] = {}
    total = 0
    with atomic_path(out) as tmp, h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        for index in range(count):
            with h5py.File(folder / f"demo_{index}.hdf5", "r") as part:
                name = f"demo_{index}"
                part.copy(part[name], data, name=name)
                total += int(part[name].attrs["num_samples"])
                masks.setdefault(part[name].attrs["variation"], []).append(name)
        data.attrs.update(env_args=json.dumps(env_args), total=total, episodes=count, format=FORMAT)
        if settings is not None:
            data.attrs["settings"] = json.dumps(settings)
        for variation, names in masks.items():
            f.create_dataset(f"mask/{variation.replace('/', '.')}", data=np.array(names, dtype="S"))
    shutil.rmtree(folder)
    return out


def open_dataset(path: Path) -> h5py.File:
    """Open a finished dataset for reading, or raise DatasetError naming what is wrong."""
    if not Path(path).exists():
        raise DatasetError(f"{path}: no such dataset")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise DatasetError(f"{path}: not a readable HDF5 file ({e})")
    if f.get("data") is None or f["data"].attrs.get("format") != FORMAT:
        f.close()
        raise DatasetError(f"{path}: not a {FORMAT} dataset (no data group with that format attribute)")
    return f


def summary(path: Path) -> dict:
    """Episodes, steps, success rate, variations and observation keys of a dataset."""
    with open_dataset(path) as f:
        data = f["data"]
        demos = [data[k] for k in data]
        lengths = [int(d.attrs["num_samples"]) for d in demos]
        first = demos[0] if demos else None
        return {
            "path": str(path),
            "env_args": json.loads(data.attrs["env_args"]),
            "episodes": len(demos),
            "steps": int(data.attrs["total"]),
            "mean_length": float(np.mean(lengths)) if lengths else 0.0,
            "success_rate": float(np.mean([bool(d.attrs["success"]) for d in demos])) if demos else 0.0,
            "variations": {k.replace(".", "/"): len(f["mask"][k]) for k in f.get("mask", {})},
            "obs": {k: list(first["obs"][k].shape[1:]) for k in first["obs"]} if first else {},
        }


def read_episode(path: Path, index: int) -> dict:
    """Every array and attribute of episode `index` (arrays as numpy, JSON attributes decoded)."""
    with open_dataset(path) as f:
        name = f"demo_{index}"
        if name not in f["data"]:
            raise DatasetError(f"{path}: no episode {index} (it has {len(f['data'])})")
        g = f["data"][name]
        out = {"attrs": {k: _decode(v) for k, v in g.attrs.items()},
               "env_args": json.loads(f["data"].attrs["env_args"])}
        g.visititems(lambda key, item: out.__setitem__(key, item[()]) if isinstance(item, h5py.Dataset) else None)
        return out


def _decode(value):
    if isinstance(value, str) and value[:1] in "[{":
        return json.loads(value)
    return value.item() if isinstance(value, np.generic) else value
