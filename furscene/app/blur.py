"""The viewer's blur: the ``B`` key's mode, its radius, and the post pass that draws it.

The pass itself is :class:`furscene.render.post.BlurPass`, the same as
``furscene render --blur``'s; this only keeps the viewer's choice and makes the
pass on first use.
"""
from __future__ import annotations

from typing import Optional

__all__ = ["BlurControl", "BLUR_CYCLE", "BLUR_RADIUS"]

BLUR_CYCLE = (None, "full", "edges")
"""What ``B`` cycles through: no post pass, then :class:`furscene.render.post.BlurPass` modes."""
BLUR_RADIUS = None
"""Blur radius of the viewer's blur pass, pixels (3 sigma); None: :func:`furscene.render.post.default_radius`."""


class BlurControl:
    """The blur the viewer shows; called as its post pass, ``blur(renderer, target)``.

    ``renderer`` gives the program cache the pass is made with, ``scene`` the
    background the edges blur over.
    """

    def __init__(self, renderer, scene):
        self.mode: Optional[str] = None
        """The mode shown: None (off) or a :class:`furscene.render.post.BlurPass` mode."""
        self.radius: Optional[float] = BLUR_RADIUS
        """Pixels (3 sigma); None: furscene render's default for the mode and height shown."""
        self.blur_pass = None
        """The :class:`furscene.render.post.BlurPass`, made the first time a mode is chosen."""
        self._renderer, self._scene = renderer, scene

    def cycle(self) -> Optional[str]:
        """Next of :data:`BLUR_CYCLE`; returns the mode."""
        mode = BLUR_CYCLE[(BLUR_CYCLE.index(self.mode) + 1) % len(BLUR_CYCLE)]
        if mode is not None and self.blur_pass is None:
            from ..render.post import BlurPass   # GL: made on first use, in the viewer's context

            self.blur_pass = BlurPass(self._renderer.program_cache)
        self.mode = mode
        return mode

    def __call__(self, renderer, target) -> None:
        """Blur ``renderer``'s frame into the framebuffer ``target`` (the viewer's post-pass hook)."""
        from ..render.post import default_radius

        # None: the same default as furscene render's, for the mode and size shown
        radius = self.radius if self.radius is not None else default_radius(self.mode, renderer.height)
        self.blur_pass.apply(renderer.color_texture, renderer.depth_texture, renderer.width, renderer.height,
                             self.mode, radius, target.id, background=self._scene.bg_color)

    def delete(self) -> None:
        """Free the pass's GL objects (the viewer's context current)."""
        if self.blur_pass is not None:
            self.blur_pass.delete()
            self.blur_pass = None
