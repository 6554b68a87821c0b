"""furscene: real-time procedural shell fur for any mesh, on pyrender and pyglet 2.

Headless use::

    import furscene
    mesh = furscene.load_mesh("teapot")            # or "sphere", a file, a trimesh.Trimesh
    scene, fur = furscene.default_scene(mesh, furscene.FurParams(layers=30))
    with furscene.OffscreenRenderer(640, 480) as r:
        image = r.render_rgba(scene, time=0.0)          # (480, 640, 4) float32
    furscene.write_image("teapot.png", image)
    furscene.render_animation(scene, "teapot.gif", frames=60, fps=30, turntable=360)

Importing furscene imports nothing but its version (not numpy, not OpenGL): the GL platform is chosen (EGL
for headless rendering, see :mod:`furscene.render._gl_platform`) when the first
GL-using name below is touched.
"""
from ._version import __version__

__all__ = ["__version__", "FurParams", "ParameterError", "load_mesh", "MeshData", "MeshLoadError",
           "FurNode", "add_fur", "default_scene", "FurRenderer", "OffscreenRenderer",
           "write_image", "read_image", "render_animation", "load_animated", "AnimatedMesh"]

_LAZY = {
    "FurParams": "fur.params", "ParameterError": "fur.params",
    "load_mesh": "geometry.loading", "MeshLoadError": "geometry.loading", "MeshData": "geometry.meshdata",
    "FurNode": "render.scene", "add_fur": "render.scene", "default_scene": "render.scene",
    "FurRenderer": "api", "OffscreenRenderer": "api",
    "load_animated": "geometry.gltf_rig", "AnimatedMesh": "geometry.gltf_rig",
    "write_image": "io.imageio", "read_image": "io.imageio", "render_animation": "api",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'furscene' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value
