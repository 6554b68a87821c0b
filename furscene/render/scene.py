"""Furry objects as ordinary parts of a pyrender scene graph.

A furry object is one parent :class:`FurNode` (it carries the base mesh,
the fur parameters and an invisible proxy mesh that gives pyrender its
bounds). With ``draw='layers'`` it has one child :class:`FurLayerNode` per
layer (layer 0 the opaque skin, layers 1..N-1 the transparent shells), each
drawn by its own call at its own pose; the other draw paths need no node per
layer, so the scene graph holds none (a scene of many furry objects stays
small). Plain meshes, lights and cameras sit beside it and render exactly as
pyrender renders them.

Nothing here touches GL: the nodes are data, and
:class:`furscene.render.renderer.FurRenderer` draws them.
"""
from __future__ import annotations

import itertools
import math
import operator
import weakref
from typing import Optional, Sequence

import numpy as np

from . import _gl_platform  # noqa: F401  (chooses the GL platform before pyrender loads OpenGL)
import pyrender

from . import _pyrender  # noqa: F401  (NumPy 2 fix for pyrender.Mesh.bounds)
from ..geometry.meshdata import MeshData, mesh_fur_space
from ..fur.params import FurParams, ParameterError
from .surface import NodePose, SurfacePose

_SERIALS = itertools.count(1)

__all__ = ["FurNode", "FurLayerNode", "NodePose", "add_fur", "default_scene", "frame_camera",
           "default_light_pose", "look_at", "sync_all", "params_of", "springy"]


class FurLayerNode(pyrender.Node):
    """One layer of a furry object (a transform-only child of its FurNode).

    Attributes
    ----------
    layer : int
        0 for the skin, 1..N-1 for the shells, from the inside out.
    """

    def __init__(self, layer: int, name: Optional[str] = None):
        super().__init__(name=name)
        self.layer = int(layer)

    def __repr__(self) -> str:
        return f"FurLayerNode(layer={self.layer}, name={self.name!r})"


class FurNode(SurfacePose, pyrender.Node):
    """The parent node of a furry object.

    Parameters
    ----------
    mesh : MeshData or trimesh.Trimesh
        The base mesh, with normals, tangents and texture coordinates
        (:func:`furscene.geometry.loading.load_mesh` makes one from anything;
        a ``Trimesh`` is converted with it).
    params : FurParams, optional
        Fur parameters (defaults if omitted).
    name : str, optional
        Node name; the layer nodes (``draw='layers'`` only) are named ``{name}/layer{k}``.
    matrix : (4, 4) float, optional
        Local pose.
    rig : furscene.geometry.rig.Rig, optional
        The mesh's skeleton, skin and animations (:func:`furscene.load_animated` reads them
        from a glTF file); :meth:`play` plays them.

    The mesh is the REST pose: everything that places hairs is evaluated there, while a
    played animation (:meth:`play`) or replaced positions (:meth:`set_positions`) move the
    surface on the GPU, so the fur stays where it grows (that half of the node is
    :class:`furscene.render.surface.SurfacePose`).
    """

    def __init__(self, mesh: MeshData, params: Optional[FurParams] = None,
                 name: Optional[str] = None, matrix: Optional[np.ndarray] = None, rig=None):
        mesh = _mesh_data(mesh)
        if rig is not None and (getattr(rig, "joints", None) is None or len(rig.joints) != mesh.n_vertices):
            raise ParameterError(f"rig must be a furscene Rig with one skin row per vertex ({mesh.n_vertices}), "
                                 f"got {type(rig).__name__}")
        self.serial = next(_SERIALS)
        self._init_pose(rig)
        params = FurParams() if params is None else params
        if not isinstance(params, FurParams):
            raise ParameterError(f"params must be FurParams, got {type(params).__name__}")
        name = name or mesh.name
        self._mesh_data = mesh
        self._params = params
        self._scene_ref = None
        self._dropped_layers: list = []     # layer nodes removed while no scene was known
        super().__init__(name=name, mesh=self._proxy_mesh(mesh, params),
                         matrix=np.eye(4) if matrix is None else matrix)
        self.children = [FurLayerNode(k, f"{name}/layer{k}") for k in range(self._wanted_layers(params))]

    @classmethod
    def from_trimesh(cls, mesh, params: Optional[FurParams] = None, name: Optional[str] = None,
                     matrix: Optional[np.ndarray] = None) -> "FurNode":
        """A FurNode for a ``trimesh.Trimesh`` (converted by :func:`furscene.load_mesh`)."""
        import trimesh

        if not isinstance(mesh, trimesh.Trimesh):
            raise ParameterError(f"mesh must be a trimesh.Trimesh, got {type(mesh).__name__}")
        return cls(mesh, params, name=name, matrix=matrix)

    # -- data -----------------------------------------------------------
    @property
    def mesh_data(self) -> MeshData:
        """The base mesh."""
        return self._mesh_data

    @property
    def params(self) -> FurParams:
        """The fur parameters; assign a new FurParams to change them."""
        return self._params

    @params.setter
    def params(self, value: FurParams) -> None:
        if not isinstance(value, FurParams):
            raise ParameterError(f"params must be FurParams, got {type(value).__name__}")
        old = self._params
        self._params = value
        if self._wanted_layers(value) != self._wanted_layers(old):
            self._set_layer_count(self._wanted_layers(value))
        if value.length != old.length:
            _pyrender.set_points(self.mesh, self._proxy_corners(self._mesh_data, value))

    @property
    def n_layers(self) -> int:
        """Number of layers (``params.layers``; no walk over the children)."""
        return self._params.layers

    @property
    def layer_nodes(self) -> Sequence[FurLayerNode]:
        """The layer nodes, skin first: ``n_layers`` of them with ``draw='layers'``, none otherwise."""
        return [c for c in self.children if isinstance(c, FurLayerNode)]

    @staticmethod
    def _wanted_layers(params: FurParams) -> int:
        """Layer nodes the draw path needs: one per layer for ``draw='layers'`` (a call per node), else none."""
        return params.layers if params.draw == "layers" else 0

    @property
    def fur_space(self) -> str:
        """'uv' or 'solid': where the fur function is evaluated for this mesh."""
        return mesh_fur_space(self._mesh_data, self._params.fur_space)

    @property
    def silhouette(self) -> str:
        """The silhouette fix drawn: ``params.silhouette``, except that the report's polygon, made for
        a sphere's round outline, becomes fins on a mesh that is not sphere-like
        (:attr:`furscene.geometry.meshdata.MeshData.sphere_like`)."""
        s = self._params.silhouette
        return "fins" if s == "polygon" and not self._mesh_data.sphere_like else s

    @property
    def length_object(self) -> float:
        """Fur length in the mesh's own units."""
        return self._params.length * self._mesh_data.radius

    def _set_layer_count(self, n: int) -> None:
        scene = self._scene_ref() if self._scene_ref is not None else None
        layers = self.layer_nodes
        if scene is not None and scene.has_node(self):
            for node in layers[n:]:
                scene.remove_node(node)
            for k in range(len(layers), n):
                scene.add_node(FurLayerNode(k, f"{self.name}/layer{k}"), parent_node=self)
        else:
            # not known to be in a scene (added with scene.add_node, or not at
            # all): change the children; sync() brings a scene up to date
            keep = [c for c in self.children if not isinstance(c, FurLayerNode)]
            self._dropped_layers += layers[n:]
            self.children = keep + layers[:n] + [
                FurLayerNode(k, f"{self.name}/layer{k}") for k in range(len(layers), n)]

    def sync(self, scene) -> None:
        """Adopt ``scene`` as this node's scene and bring its graph up to the layer nodes.

        The renderer calls it every frame: a FurNode added the pyrender way
        (``scene.add_node``) then behaves like one added with :func:`add_fur`.
        """
        if self._scene_ref is None or self._scene_ref() is not scene:
            self._scene_ref = weakref.ref(scene)
        if self._dropped_layers:
            for node in self._dropped_layers:
                if scene.has_node(node):
                    self.children.append(node)   # pyrender's remove_node takes it from the children
                    scene.remove_node(node)
            self._dropped_layers = []
            for node in self.layer_nodes:
                if not scene.has_node(node):
                    scene.add_node(node, parent_node=self)

    @staticmethod
    def _proxy_corners(mesh: MeshData, params: FurParams) -> np.ndarray:
        lo, hi = mesh.bounds
        pad = params.length * mesh.radius
        return np.array([[x, y, z] for x in (lo[0] - pad, hi[0] + pad)
                         for y in (lo[1] - pad, hi[1] + pad)
                         for z in (lo[2] - pad, hi[2] + pad)])

    @classmethod
    def _proxy_mesh(cls, mesh: MeshData, params: FurParams) -> pyrender.Mesh:
        # pyrender needs a mesh for bounds and centroid; it never draws this
        # one (is_visible=False), the fur renderer does the drawing.
        prim = pyrender.Primitive(positions=cls._proxy_corners(mesh, params),
                                  mode=pyrender.constants.GLTF.POINTS)
        return pyrender.Mesh([prim], name=f"{mesh.name}-fur-bounds", is_visible=False)

    def __repr__(self) -> str:
        return (f"FurNode(name={self.name!r}, mesh={self._mesh_data.name!r}, "
                f"layers={len(self.layer_nodes)}, fur_space={self.fur_space!r}, params={self._params!r})")


def _mesh_data(mesh) -> MeshData:
    """``mesh`` as MeshData: converted from a ``trimesh.Trimesh``, refused otherwise."""
    if isinstance(mesh, MeshData):
        return mesh
    import trimesh

    if isinstance(mesh, trimesh.Trimesh):
        from ..geometry.loading import load_mesh

        return load_mesh(mesh)     # a MeshLoadError names what is wrong with it
    raise ParameterError(f"mesh must be a furscene MeshData or a trimesh.Trimesh, got {type(mesh).__name__} "
                         "(use furscene.load_mesh)")


_PARAMS = operator.attrgetter("_params")


def sync_all(scene, nodes: Sequence["FurNode"]) -> None:
    """:meth:`FurNode.sync` for each of ``nodes`` that needs it (no call for the others: a frame of
    many objects pays a test each, not a method call each)."""
    for node in [n for n in nodes if n._scene_ref is None or n._scene_ref() is not scene or n._dropped_layers]:
        node.sync(scene)


def params_of(nodes: Sequence["FurNode"]) -> list:
    """Each node's :attr:`FurNode.params`, read without a Python call per node."""
    return list(map(_PARAMS, nodes))


def springy(nodes: Sequence["FurNode"]) -> list:
    """The nodes whose fur has secondary motion (``params.stiffness > 0``)."""
    return [n for n in nodes if n._params.stiffness > 0.0]


def add_fur(scene: pyrender.Scene, mesh, params: Optional[FurParams] = None,
            pose: Optional[np.ndarray] = None, name: Optional[str] = None,
            parent_node: Optional[pyrender.Node] = None, rig=None) -> FurNode:
    """Add a furry object to a pyrender scene and return its :class:`FurNode`.

    Parameters
    ----------
    scene : pyrender.Scene
    mesh : MeshData or trimesh.Trimesh
        From :func:`furscene.load_mesh` (``"sphere"``, ``"teapot"``, a file
        path), or a ``trimesh.Trimesh`` (converted with it).
    params : FurParams, optional
    pose : (4, 4) float, optional
        World pose of the object.
    rig : furscene.geometry.rig.Rig, optional
        The mesh's skin and animations (an :class:`furscene.AnimatedMesh` passed as ``mesh``
        brings its own).
    """
    if rig is None and hasattr(mesh, "rig") and hasattr(mesh, "mesh") and not isinstance(mesh, MeshData):
        mesh, rig = mesh.mesh, mesh.rig      # an AnimatedMesh
    node = FurNode(mesh, params, name=name, matrix=pose, rig=rig)
    scene.add_node(node, parent_node=parent_node)
    node._scene_ref = weakref.ref(scene)
    return node


# ------------------------------------------------------------------ framing
def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """(4, 4) camera pose at ``eye`` looking at ``target`` (OpenGL: -Z forward)."""
    eye = np.asarray(eye, float)
    target = np.asarray(target, float)
    f = target - eye
    f /= np.linalg.norm(f)
    up = np.asarray(up, float)
    if abs(np.dot(f, up / np.linalg.norm(up))) > 0.999:
        up = np.array([0.0, 0.0, 1.0])
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = r, u, -f, eye
    return pose


VIEW_DIRECTION = (0.0, 0.35, 1.0)
"""Default direction from the object to the camera: front, a little above."""
LIGHT_DIRECTION = (0.5, 0.9, 0.8)
"""Default direction from the object to the light: upper front right."""


NEAR_FRACTION = 0.01
"""The framing camera's near plane, as a fraction of the framed radius."""


def frame_camera(center, radius, width, height, yfov=math.radians(40.0),
                 direction=VIEW_DIRECTION):
    """A camera and pose that frame a bounding sphere.

    Returns
    -------
    camera : pyrender.PerspectiveCamera
    pose : (4, 4) float
    """
    aspect = width / height
    half = min(yfov, 2.0 * math.atan(math.tan(yfov / 2.0) * aspect)) / 2.0
    dist = radius / math.sin(half) * 1.08
    d = np.asarray(direction, float)
    d /= np.linalg.norm(d)
    center = np.asarray(center, float)
    # near and far scale with the object, so depth is as precise at any scale; the near plane sits
    # at 1 % of the radius, not just in front of the object, so a camera moved up close to the fur
    # still sees it (24-bit depth then resolves ~1e-4 radii at the framing distance, far finer
    # than the layers' spacing)
    camera = pyrender.PerspectiveCamera(yfov=yfov, aspectRatio=aspect, znear=NEAR_FRACTION * radius,
                                        zfar=dist + 2.0 * radius)
    return camera, look_at(center + dist * d, center)


def default_light_pose(direction=LIGHT_DIRECTION) -> np.ndarray:
    """Pose of a directional light shining from ``direction`` onto the origin."""
    d = np.asarray(direction, float)
    d /= np.linalg.norm(d)
    return look_at(d, np.zeros(3))


def default_scene(mesh: MeshData, params: Optional[FurParams] = None, width: int = 640,
                  height: int = 480, light_intensity: float = 3.0,
                  bg_color=(0.0, 0.0, 0.0, 0.0)):
    """A scene with one furry object, a framing camera and a light from the upper front
    (``mesh``: a MeshData, or an :class:`furscene.AnimatedMesh` whose rig the object gets).

    Returns
    -------
    scene : pyrender.Scene
    fur : FurNode
    """
    scene = pyrender.Scene(bg_color=bg_color, ambient_light=(0.0, 0.0, 0.0))
    fur = add_fur(scene, mesh, params)      # an AnimatedMesh brings its rig
    mesh = fur.mesh_data
    radius = mesh.radius * (1.0 + fur.params.length)
    camera, pose = frame_camera(mesh.center, radius, width, height)
    scene.add(camera, pose=pose, name="camera")
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=light_intensity),
              pose=default_light_pose(), name="light")
    return scene, fur
