"""01: a furry sphere rendered headless to a PNG.

    python examples/01_sphere_png.py [OUT.png]
"""
import sys

import furscene

out = sys.argv[1] if len(sys.argv) > 1 else "sphere.png"
mesh = furscene.load_mesh("sphere")
scene, fur = furscene.default_scene(mesh, furscene.FurParams(layers=30, frequency=300.0),
                                    640, 480, bg_color=(0.1, 0.12, 0.15, 1.0))
with furscene.OffscreenRenderer(640, 480) as renderer:
    image = renderer.render_rgba(scene, time=0.0)
furscene.write_image(out, image)
print(f"wrote {out}: {image.shape[1]}x{image.shape[0]}, {fur!r}")
