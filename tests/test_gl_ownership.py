"""A renderer belongs to the process and the thread that made it: another thread, or a child
forked after the parent rendered, gets one clear line at once instead of an EGL error or a hang.

Each case runs in its own Python process with a hard timeout (the process group is killed), so a
regression hangs nothing but that process."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT_S = 90

PRELUDE = textwrap.dedent("""
    import multiprocessing as mp, sys, threading
    import numpy as np
    import furscene
    from furscene import OffscreenRenderer, FurParams, load_mesh
    from furscene.render.scene import default_scene

    def render(r=None):
        own = r is None
        r = OffscreenRenderer(32, 24) if own else r
        scene, _ = default_scene(load_mesh("sphere"), FurParams(layers=4), 32, 24)
        img = r.render_rgba(scene)
        if own:
            r.delete()
        return float(img[..., 3].mean())

    R = None     # a renderer the parent made, which a forked child inherits

    def render_inherited():
        return render(R)

    def first_line(fn, *args):
        try:
            return "ok %.3f" % fn(*args)
        except Exception as exc:
            return type(exc).__name__ + ": " + str(exc)
""")


def run_script(body: str, folder: Path):
    """(returncode, stdout, stderr) of PRELUDE + body run as a script file (spawned workers import it)
    in a fresh process, killed whole at the timeout."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    script = folder / "case.py"
    script.write_text(PRELUDE + textwrap.dedent(body))
    p = subprocess.Popen([sys.executable, str(script)], env=env, text=True, cwd=folder,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        out, err = p.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)     # the script and any pool workers it forked
        p.communicate()
        pytest.fail(f"hung for {TIMEOUT_S} s (killed)")
    return p.returncode, out, err


def test_a_child_forked_after_the_parent_rendered_is_refused_at_once(tmp_path):
    rc, out, err = run_script("""
        parent = OffscreenRenderer(32, 24)
        render(parent)
        ctx = mp.get_context("fork")
        with ctx.Pool(1) as pool:
            new = pool.apply_async(first_line, (render,)).get(60)
        parent.delete()
        with ctx.Pool(1) as pool:       # the parent's renderers all deleted: still refused
            after_delete = pool.apply_async(first_line, (render,)).get(60)
        print(new)
        print(after_delete)
    """, tmp_path)
    assert rc == 0, err
    lines = out.splitlines()
    assert len(lines) == 2
    for line in lines:
        assert line.startswith("GLOwnershipError: the GL cannot be used in process "), line
        assert "forked from process" in line and "'spawn'" in line and "\n" not in line


def test_a_renderer_inherited_by_a_forked_child_is_refused_not_hung(tmp_path):
    rc, out, err = run_script("""
        R = OffscreenRenderer(32, 24)
        render(R)
        ctx = mp.get_context("fork")
        with ctx.Pool(1) as pool:
            print(pool.apply_async(first_line, (render_inherited,)).get(60))
        print(first_line(render, R))      # the parent's own renderer still works in the parent
    """, tmp_path)
    assert rc == 0, err
    child, parent = out.splitlines()
    assert child.startswith("GLOwnershipError: ") and "'spawn'" in child
    assert parent.startswith("ok ")


def test_spawned_workers_render_and_a_fork_before_any_rendering_works(tmp_path):
    rc, out, err = run_script("""
        if __name__ == "__main__":
            with mp.get_context("fork").Pool(1) as pool:    # the parent has not rendered yet
                print(pool.apply_async(first_line, (render,)).get(60))
            render()
            with mp.get_context("spawn").Pool(1) as pool:
                print(pool.apply_async(first_line, (render,)).get(120))
    """, tmp_path)
    assert rc == 0, err
    assert [line.split()[0] for line in out.splitlines()] == ["ok", "ok"], out


def test_a_renderer_cannot_be_pickled_to_a_worker():
    import pickle

    from furscene import OffscreenRenderer

    r = OffscreenRenderer(16, 16)
    try:
        with pytest.raises(TypeError, match="make one in each worker"):
            pickle.dumps(r)
    finally:
        r.delete()


def test_a_renderer_used_from_another_thread_says_it_belongs_to_its_thread(tmp_path):
    rc, out, err = run_script("""
        r = OffscreenRenderer(32, 24)
        render(r)
        result = []
        t = threading.Thread(target=lambda: result.append(first_line(render, r)), name="worker")
        t.start(); t.join(60)
        print(result[0])
        own = []
        t = threading.Thread(target=lambda: own.append(first_line(render)), name="worker2")
        t.start(); t.join(60)
        print(own[0])                      # a renderer made in the thread works there
        print(first_line(render, r))       # and the first still works in its own thread
    """, tmp_path)
    assert rc == 0, err
    other, own, back = out.splitlines()
    assert other == ("GLOwnershipError: this OffscreenRenderer belongs to the thread that made it "
                     "('MainThread'), not 'worker': its GL context is current there; make one renderer per thread")
    assert own.startswith("ok ") and back.startswith("ok ")
