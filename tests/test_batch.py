"""``furscene batch``: manifests, outputs, failures, reruns, Ctrl-C, and Ray and Dask giving local's bytes."""
from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from furscene.app.batch_manifest import BatchItemError, ManifestParser
from furscene.app.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
TINY = {"size": "64x48", "layers": 6}


def furscene(*args, timeout=300):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "furscene.app.cli", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=timeout)


def write_manifest(path: Path, items) -> Path:
    path.write_text("".join((i if isinstance(i, str) else json.dumps(i)) + "\n" for i in items))
    return path


def parse(tmp_path, item, line=1):
    parser = ManifestParser(build_parser, tmp_path / "m.jsonl", tmp_path / "out")
    return parser.parse(json.dumps(item), line)


# ---------------------------------------------------------------- manifest items
@pytest.mark.parametrize("item, words", [
    ({"mesh": "sphere", "lenght": 0.1}, "unknown option 'lenght'"),
    ({"mesh": "sphere", "frames": 4}, "not a batch option"),
    ({"mesh": "sphere", "layers": 0}, "layers must be >= 1"),
    ({"mesh": "sphere", "size": "64by48"}, "size must look like 640x480"),
    ({"mesh": "sphere", "draw": "sideways"}, "invalid choice"),
    ({"mesh": "sphere", "no-wind": 1}, "is a flag"),
    ({"mesh": "sphere", "views": 0}, "views must be an integer"),
    ({"mesh": "sphere", "outputs": ["rgba", "normals"]}, "outputs must be a list of"),
    ({"mesh": "sphere", "out": "../escape.png"}, "inside the output folder"),
    ({"mesh": "sphere", "out": "a.jpg"}, ".jpg"),
    ({"mesh": "missing.glb"}, "missing.glb"),
    ({"mesh": "sphere", "background": [2, 0, 0]}, "background colour must lie in [0, 1]"),
    ({"out": "a.png"}, "no 'mesh'"),
])
def test_a_bad_item_is_refused_in_one_line_naming_the_problem(tmp_path, item, words):
    with pytest.raises(BatchItemError) as exc:
        parse(tmp_path, item)
    msg = str(exc.value)
    assert words in msg and "\n" not in msg


def test_items_take_render_options_by_their_command_line_names(tmp_path):
    job = parse(tmp_path, {"mesh": "sphere", "size": [80, 60], "march_slabs": 3, "draw": "march",
                           "no-wind": True, "base-color": [0.5, 0.25, 0.125], "preset": "report"})
    assert job.args["size"] == (80, 60) and job.args["march_slabs"] == 3 and job.args["wind"] is False
    assert job.args["base_color"] == (0.5, 0.25, 0.125)
    assert job.args["blur"] == "full"          # from the preset
    assert job.args["layers"] == 30


def test_the_item_hash_follows_its_parameters_only(tmp_path):
    a = parse(tmp_path, {"mesh": "sphere", "out": "a.png", "length": 0.1})
    b = parse(tmp_path, {"mesh": "sphere", "out": "b.png", "length": 0.1})
    c = parse(tmp_path, {"mesh": "sphere", "out": "c.png", "length": 0.2})
    d = parse(tmp_path, {"mesh": "sphere", "out": "d.png", "length": 0.1, "outputs": ["rgba", "depth"]})
    again = parse(tmp_path, {"out": "a.png", "length": 0.1, "mesh": "sphere"})
    assert a.hash == again.hash
    assert len({a.hash, c.hash, d.hash}) == 3
    assert a.hash != b.hash                    # the files are part of it


def test_views_and_outputs_name_one_file_each(tmp_path):
    job = parse(tmp_path, {"mesh": "sphere", "out": "sub/x.png", "views": 3,
                           "outputs": ["camera", "rgba", "mask", "depth"]})
    names = [{k: Path(p).relative_to(tmp_path / "out").as_posix() for k, p in v.items()} for v in job.files]
    assert names[2] == {"rgba": "sub/x_002.png", "depth": "sub/x_002_depth.npy", "mask": "sub/x_002_mask.png",
                        "camera": "sub/x_002_camera.json"}
    assert (tmp_path / "out" / "sub").is_dir()


# ---------------------------------------------------------------- one worker's renderer, in this process
def _job_dict(tmp_path, item, line=1):
    from dataclasses import asdict

    return asdict(parse(tmp_path, item, line))


def test_a_worker_renderer_kept_across_items_gives_the_bytes_of_a_fresh_one(tmp_path, gl):
    from furscene.app.batch_render import release_renderers, render_job

    a = _job_dict(tmp_path, {"mesh": "sphere", "out": "a.png", **TINY, "outputs": ["rgba", "depth"]}, 1)
    b = _job_dict(tmp_path, {"mesh": "teapot", "out": "b.png", "size": "80x60", "layers": 9, "blur": "full"}, 2)
    a2 = _job_dict(tmp_path, {"mesh": "sphere", "out": "a2.png", **TINY, "outputs": ["rgba", "depth"]}, 3)
    try:
        for job in (a, b, a2):
            result = render_job(job)
            assert result["ok"], result["error"]
    finally:
        release_renderers()
    out = tmp_path / "out"
    assert (out / "a.png").read_bytes() == (out / "a2.png").read_bytes()
    assert (out / "a_depth.npy").read_bytes() == (out / "a2_depth.npy").read_bytes()


def test_depth_mask_and_camera_describe_the_view(tmp_path, gl):
    from furscene.app.batch_render import release_renderers, render_job
    from furscene.io.imageio import read_image
    from PIL import Image

    job = _job_dict(tmp_path, {"mesh": "sphere", "out": "v.png", **TINY, "views": 4,
                               "outputs": ["rgba", "depth", "mask", "camera"]})
    opaque = _job_dict(tmp_path, {"mesh": "sphere", "out": "o.png", **TINY, "views": 4, "background": [0.2, 0.3, 0.4],
                                  "outputs": ["mask"]}, 2)
    try:
        assert render_job(job)["ok"] and render_job(opaque)["ok"]
    finally:
        release_renderers()
    out = tmp_path / "out"
    poses = []
    for k in range(4):
        rgba = read_image(out / f"v_{k:03d}.png")
        mask = np.asarray(Image.open(out / f"v_{k:03d}_mask.png"))
        depth = np.load(out / f"v_{k:03d}_depth.npy")
        cam = json.loads((out / f"v_{k:03d}_camera.json").read_text())
        assert mask.dtype == np.uint8 and mask.shape == (48, 64)
        assert np.array_equal(mask, np.rint(rgba[..., 3] * 255).astype(np.uint8))
        # the coverage is the object's, whatever the background
        assert np.array_equal(mask, np.asarray(Image.open(out / f"o_{k:03d}_mask.png")))
        assert depth.dtype == np.float32 and np.all(np.isfinite(depth))
        skin = depth > 0
        assert skin.any() and np.all(mask[skin] > 0) and not skin.all()
        # the sphere's centre projects onto the principal point, at the distance the depth image shows
        c = np.array(cam["world_to_camera"]) @ np.array([0.0, 0.0, 0.0, 1.0])
        K = np.array(cam["K"])
        u, v = (K @ np.array([c[0], -c[1], -c[2]]))[:2] / -c[2]
        assert abs(u - 32) < 1e-6 and abs(v - 24) < 1e-6
        assert abs(float(depth[24, 32]) - (-c[2] - 1.0)) < 0.1      # the unit sphere's near surface
        poses.append(np.array(cam["camera_to_world"]))
    # turntable: the same distance, 90 degrees apart about the vertical axis
    eyes = np.array([p[:3, 3] for p in poses])
    assert np.allclose(np.linalg.norm(eyes, axis=1), np.linalg.norm(eyes[0]))
    assert np.allclose(eyes[:, 1], eyes[0, 1])
    ang = np.degrees(np.arctan2(eyes[:, 0], eyes[:, 2]))
    assert np.allclose(np.diff(np.unwrap(np.radians(ang))), np.radians(90.0))


# ---------------------------------------------------------------- the command
@pytest.fixture(scope="module")
def local_batch(tmp_path_factory):
    """A small batch run once on local workers: two good items, one bad."""
    base = tmp_path_factory.mktemp("batch")
    manifest = write_manifest(base / "m.jsonl", [
        {"mesh": "sphere", "out": "sphere.png", **TINY, "views": 2, "outputs": ["rgba", "depth", "mask", "camera"]},
        {"mesh": "teapot", "out": "pot/teapot.png", **TINY, "background": [0.2, 0.3, 0.4], "blur": "full"},
        {"mesh": "sphere", "out": "bad.png", "length": -3},
    ])
    out = base / "out"
    p = furscene("batch", manifest, "--out", out, "--workers", "2")
    return manifest, out, p


def test_one_bad_item_is_recorded_and_the_batch_goes_on(local_batch):
    manifest, out, p = local_batch
    assert p.returncode == 1, p.stderr
    assert "1 of 3 items failed" in p.stderr
    failures = [json.loads(line) for line in (out / "failures.jsonl").read_text().splitlines()]
    assert len(failures) == 1 and failures[0]["line"] == 3 and "length" in failures[0]["error"]
    for name in ("sphere_000.png", "sphere_001.png", "sphere_001_depth.npy", "sphere_001_mask.png",
                 "sphere_001_camera.json", "pot/teapot.png"):
        assert (out / name).is_file(), name
    state = json.loads((out / "batch.json").read_text())
    assert set(state["items"]) == {"sphere.png", "pot/teapot.png"}
    run = state["run"]
    assert run["images"] == 3 and run["images_per_s"] > 0 and run["ms_per_image"] > 0
    assert list(run)[-2:] == ["images_per_s", "ms_per_image"]
    assert not list(out.rglob("*.tmp"))


def test_batch_images_are_those_of_furscene_render(local_batch, tmp_path):
    _, out, _ = local_batch
    ref = tmp_path / "ref.png"
    p = furscene("render", "teapot", "-o", ref, "--size", "64x48", "--layers", "6", "--background", "0.2,0.3,0.4",
                 "--blur", "full")
    assert p.returncode == 0, p.stderr
    assert ref.read_bytes() == (out / "pot" / "teapot.png").read_bytes()


def test_a_rerun_skips_the_items_done_and_redoes_a_changed_one(local_batch, tmp_path):
    manifest, out, _ = local_batch
    import shutil

    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    stamp = {p: p.stat().st_mtime_ns for p in copy.rglob("*.png")}
    p = furscene("batch", manifest, "--out", copy, "--workers", "1")
    assert p.returncode == 1 and "1 of 3 items failed" in p.stderr
    run = json.loads((copy / "batch.json").read_text())["run"]
    assert run["skipped"] == 2 and run["rendered"] == 0 and run["images"] == 0
    assert {p: p.stat().st_mtime_ns for p in copy.rglob("*.png")} == stamp
    # one item changed, one output deleted: those two run again, the third stays skipped
    items = [json.loads(line) for line in manifest.read_text().splitlines()]
    items[1]["length"] = 0.12
    items[2]["length"] = 0.1      # the bad item fixed
    changed = write_manifest(tmp_path / "m.jsonl", items)
    p = furscene("batch", changed, "--out", copy, "--workers", "1")
    assert p.returncode == 0, p.stderr
    run = json.loads((copy / "batch.json").read_text())["run"]
    assert run["skipped"] == 1 and run["rendered"] == 2 and run["failed"] == 0
    assert (copy / "pot" / "teapot.png").stat().st_mtime_ns != stamp[copy / "pot" / "teapot.png"]
    assert (copy / "failures.jsonl").read_text() == ""


def test_ctrl_c_stops_cleanly_and_a_rerun_completes(tmp_path):
    items = [{"mesh": "sphere", "out": f"s{k:02d}.png", **TINY, "seed": k, "outputs": ["rgba", "depth"]}
             for k in range(40)]
    manifest = write_manifest(tmp_path / "m.jsonl", items)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "furscene.app.cli", "batch", str(manifest), "--out", str(out),
                             "--workers", "1"], env=env, stderr=subprocess.PIPE, text=True)
    journal = out / ".batch-journal.jsonl"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_text().count("\n") >= 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the batch ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    state = json.loads((out / "batch.json").read_text())
    assert state["run"]["interrupted"] is True
    done = set(state["items"])
    assert 2 <= len(done) < 40
    for key in done:         # what the record says is done is on disk, whole
        assert (out / key).is_file() and (out / key.replace(".png", "_depth.npy")).is_file()
    assert not list(out.rglob("*.tmp")) and not journal.exists()
    p = furscene("batch", manifest, "--out", out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    run = json.loads((out / "batch.json").read_text())["run"]
    assert run["skipped"] == len(done) and run["rendered"] == 40 - len(done)
    assert all((out / f"s{k:02d}.png").is_file() for k in range(40))


# ---------------------------------------------------------------- Ray and Dask
def _needs(module: str, extra: str):
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} is not installed (pip install 'furscene[{extra}]')")


@pytest.mark.parametrize("engine, module", [("ray", "ray"), ("dask", "distributed")])
def test_a_local_cluster_gives_the_local_workers_bytes(local_batch, tmp_path, engine, module):
    _needs(module, engine)
    manifest, out, _ = local_batch
    other = tmp_path / engine
    p = furscene("batch", manifest, "--out", other, "--workers", "2", "--engine", engine)
    assert p.returncode == 1 and "1 of 3 items failed" in p.stderr, p.stderr
    files = sorted(f.relative_to(out) for f in out.rglob("*") if f.suffix in (".png", ".npy", ".json")
                   and f.name != "batch.json")
    assert len(files) == 9
    for f in files:
        assert (other / f).read_bytes() == (out / f).read_bytes(), f
    assert json.loads((other / "batch.json").read_text())["run"]["engine"] == engine


def test_the_readme_manifest_is_a_valid_manifest(tmp_path):
    text = (ROOT / "README.md").read_text()
    section = text.split("## Batches", 1)[1].split("\n## ", 1)[0]
    lines = [line.strip() for line in section.splitlines() if line.strip().startswith('{"mesh"')]
    assert len(lines) >= 2
    parser = ManifestParser(build_parser, tmp_path / "manifest.jsonl", tmp_path / "renders")
    jobs = [parser.parse(line, k + 1) for k, line in enumerate(lines)]
    assert jobs[0].views == 8 and jobs[0].outputs == ["rgba", "depth", "mask", "camera"]
