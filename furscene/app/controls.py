"""The viewer's input: keys through the key table, drags and scrolls to the trackball or the
object, and the camera that follows the trackball.

Window code (it reads pyglet's key and mouse constants), kept apart from
:class:`furscene.app.viewer.Viewer` so the viewer reads as state and drawing;
every event here counts as input for the adaptive quality.
"""
from __future__ import annotations

import numpy as np

from ..fur.scope import inert
from .keys import COLOR_PRESETS, KEY_BINDINGS
from .trackball import turn_object

__all__ = ["Controls"]


class Controls:
    """The viewer's pyglet input handlers, the keys' own state (what a drag turns, the colour
    preset), and the camera's pose and clip planes from the trackball (made once the viewer's
    camera is)."""

    def __init__(self, viewer):
        self.viewer = viewer
        self.turn_object = False
        """A drag turns the object instead of orbiting the camera (key O)."""
        self._keys = {b.key: b for b in KEY_BINDINGS}
        p = viewer.params
        self._preset = next((i for i, (_, b, t) in enumerate(COLOR_PRESETS)
                             if b == p.base_color and t == p.tip_color), -1)
        cam = viewer.camera
        self._home_clip = (cam.znear, cam.zfar, viewer.params.length)
        self._shown_pose = viewer.scene.get_pose(viewer.camera_node).copy()

    def next_color_preset(self) -> str:
        """Switch to the next of :data:`~furscene.app.keys.COLOR_PRESETS`; returns its name."""
        self._preset = (self._preset + 1) % len(COLOR_PRESETS)
        name, base, tip = COLOR_PRESETS[self._preset]
        self.viewer.set_params(base_color=base, tip_color=tip)
        return name

    @property
    def color_preset(self) -> str:
        """The name of the colour preset shown; "custom" for colours that are none of them."""
        return COLOR_PRESETS[self._preset][0] if self._preset >= 0 else "custom"

    def toggle_turn_object(self) -> bool:
        """Switch what a drag turns: the camera (orbit, the default) or the object (its fur lags
        with secondary motion, ``FurParams(stiffness=...)``)."""
        self.turn_object = not self.turn_object
        self.viewer.capture.say("drag turns the object" if self.turn_object else "drag orbits the camera", 2.0)
        return self.turn_object

    def reset_view(self) -> None:
        """The camera home and the object back to its own pose."""
        v = self.viewer
        v.trackball.reset()
        v.scene.set_pose(v.fur, np.eye(4))
        v.adaptive.note_input()

    def sync_camera(self) -> None:
        """Put the trackball's pose and clip planes on the scene's camera (only what changed)."""
        v = self.viewer
        pose = v.trackball.pose
        if not np.array_equal(pose, self._shown_pose):
            v.scene.set_pose(v.camera_node, pose)
            self._shown_pose = pose.copy()
        near, far = v.trackball.clip_planes(v.mesh.center, v.mesh.radius, v.params.length, self._home_clip)
        if (v.camera.znear, v.camera.zfar) != (near, far):
            v.camera.znear, v.camera.zfar = near, far

    # -- pyglet events --------------------------------------------------------
    def on_key_press(self, symbol, modifiers):
        from pyglet.window import key

        binding = self._keys.get(key.symbol_string(symbol))
        if binding is None:
            return None
        binding.action(self.viewer)
        idle = inert(self.viewer.params, binding.params)
        if idle:   # a key that cannot act here says so instead of doing nothing
            name, scope = idle[0]
            self.viewer.capture.say(f"{binding.label}: {name} does nothing with {scope.now(self.viewer.params)} "
                                    f"(only with {scope.where})", 3.0)
        return True  # handled: stops pyglet's default (Escape closes without cleanup)

    def on_mouse_drag(self, x, y, dx, dy, buttons, modifiers):
        from pyglet.window import key, mouse

        v = self.viewer
        if buttons & (mouse.RIGHT | mouse.MIDDLE) or (buttons & mouse.LEFT and modifiers & key.MOD_SHIFT):
            v.trackball.pan(dx, dy)
        elif buttons & mouse.LEFT and self.turn_object:
            R = v.trackball.drag_rotation(x - dx, y - dy, x, y)
            pose = v.scene.get_pose(v.fur)
            center = (pose @ np.append(v.mesh.center, 1.0))[:3]
            v.scene.set_pose(v.fur, turn_object(pose, center, v.scene.get_pose(v.camera_node), R))
        elif buttons & mouse.LEFT:
            v.trackball.rotate(x - dx, y - dy, x, y)
        v.adaptive.note_input()
        return True

    def on_mouse_scroll(self, x, y, scroll_x, scroll_y):
        self.viewer.trackball.scroll(scroll_y)
        self.viewer.adaptive.note_input()
        return True
