"""Headless rendering of a scene's cameras and the pinhole model that matches MuJoCo's cameras.

Set ``MUJOCO_GL=egl`` before MuJoCo creates a GL context (on CPU machines Mesa llvmpipe serves
EGL). Shadows are off by default: robot cameras do not need them and they cost ~8x per frame.

Camera frame (MuJoCo): x right, y up, looking along -z. Image frame: u right, v down [px], origin
at the top-left pixel's corner, so a pixel's centre is at (col + 0.5, row + 0.5).
"""

from __future__ import annotations

import math
import os

import mujoco
import numpy as np

from pgswarm.errors import PgswarmError

__all__ = ["Renderer", "camera_matrix", "project"]


def _camera_id(model: mujoco.MjModel, camera: str | int) -> int:
    if isinstance(camera, int):
        if not 0 <= camera < model.ncam:
            raise PgswarmError(f"camera id {camera} out of range 0..{model.ncam - 1}")
        return camera
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        shown = ", ".join(names[:8]) + (" ..." if len(names) > 8 else "")
        raise PgswarmError(f"no camera '{camera}'; cameras: {shown}")
    return cam


def camera_matrix(model: mujoco.MjModel, camera: str | int, width: int, height: int) -> np.ndarray:
    """(3, 3) intrinsic matrix K [px] of a perspective camera rendered at width x height."""
    cam = _camera_id(model, camera)
    fy = height / 2 / math.tan(math.radians(float(model.cam_fovy[cam])) / 2)
    return np.array([[fy, 0, width / 2], [0, fy, height / 2], [0, 0, 1]])


def project(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: str | int,
    points: np.ndarray,
    width: int,
    height: int,
) -> np.ndarray:
    """Project world points into the camera's image.

    points: (N, 3) [m] -> (N, 2) pixel coordinates (u, v) [px]; NaN for points behind the camera.
    """
    cam = _camera_id(model, camera)
    rotation = data.cam_xmat[cam].reshape(3, 3)
    local = (np.asarray(points, dtype=float) - data.cam_xpos[cam]) @ rotation
    depth = -local[:, 2]
    k = camera_matrix(model, cam, width, height)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = k[0, 2] + k[0, 0] * local[:, 0] / depth
        v = k[1, 2] - k[1, 1] * local[:, 1] / depth
    out = np.stack([u, v], axis=1)
    out[depth <= 0] = np.nan
    return out


class _OnePassRenderer(mujoco.Renderer):
    """``mujoco.Renderer`` plus :meth:`render_rgbd`: colour and depth read from one pass."""

    def render_rgbd(self) -> tuple[np.ndarray, np.ndarray]:
        """The scene as last updated, rendered once (colour mode, no segmentation flags):
        ((H, W, 3) uint8 colour, (H, W) float32 depth along the optical axis [m]), the depth
        buffer converted to metres exactly as ``mujoco.Renderer.render`` converts it."""
        if self._mjr_context is None:
            raise PgswarmError("the renderer is closed")
        if self._gl_context:
            self._gl_context.make_current()
        h, w = self.height, self.width
        rgb = np.empty((h, w, 3), dtype=np.uint8)
        raw = np.empty((h, w), dtype=np.float32)
        mujoco.mjr_render(self._rect, self._scene, self._mjr_context)
        mujoco.mjr_readPixels(rgb, raw, self._rect, self._mjr_context)
        extent = self.model.stat.extent
        zfar = np.float32(self.model.vis.map.zfar * extent)
        znear = np.float32(self.model.vis.map.znear * extent)
        z = raw.astype(np.float64)
        if self._scene.camera[0].orthographic:
            z = zfar - z * (zfar - znear)
        else:  # reversed-Z perspective: undo the projection (float32 coefficients, as glFrustum)
            c_coef = -(zfar + znear) / (zfar - znear)
            d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
            c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
            d_coef = np.float32(-0.5) * d_coef
            z = d_coef / (z + c_coef)
        depth = z.astype(np.float32)
        if self._gl_context:  # EGL, OSMesa and GLFW read the image bottom row first
            rgb, depth = np.flipud(rgb), np.flipud(depth)
        return np.ascontiguousarray(rgb), np.ascontiguousarray(depth)


def _gl_backend() -> str:
    """The GL backend MuJoCo chose when it was imported ('' means its default, GLFW)."""
    from mujoco.rendering.classic import gl_context

    return str(getattr(gl_context, "_MUJOCO_GL", os.environ.get("MUJOCO_GL", ""))).lower()


class Renderer:
    """Offscreen RGB and depth images of a model's cameras.

    width, height: image size [px] (at most the model's offscreen buffer, 1280 x 960 in the arena);
    shadows: render shadow maps (off for robot cameras).
    """

    def __init__(
        self, model: mujoco.MjModel, width: int = 320, height: int = 240, shadows: bool = False
    ):
        backend = _gl_backend()
        if backend in ("", "glfw") and not os.environ.get("DISPLAY"):
            raise PgswarmError(
                f"no display for MuJoCo's GL backend {backend or 'glfw'!r}: set MUJOCO_GL=egl "
                "(or osmesa) in the environment before mujoco is first imported"
            )
        if not (
            0 < width <= model.vis.global_.offwidth and 0 < height <= model.vis.global_.offheight
        ):
            raise PgswarmError(
                f"image {width} x {height} px exceeds the model's offscreen buffer "
                f"{model.vis.global_.offwidth} x {model.vis.global_.offheight}"
            )
        self.model = model
        self.width = width
        self.height = height
        self._renderer = _OnePassRenderer(model, height=height, width=width)
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(shadows)
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False

    def rgb(self, data: mujoco.MjData, camera: str | int) -> np.ndarray:
        """(H, W, 3) uint8 colour image from the camera."""
        self._renderer.disable_depth_rendering()
        self._renderer.update_scene(data, _camera_id(self.model, camera))
        return self._renderer.render().copy()

    def depth(self, data: mujoco.MjData, camera: str | int) -> np.ndarray:
        """(H, W) float32 depth along the optical axis [m]."""
        self._renderer.enable_depth_rendering()
        self._renderer.update_scene(data, _camera_id(self.model, camera))
        out = self._renderer.render().copy()
        self._renderer.disable_depth_rendering()
        return out

    def rgbd(self, data: mujoco.MjData, camera: str | int) -> tuple[np.ndarray, np.ndarray]:
        """((H, W, 3) uint8 colour, (H, W) float32 depth along the optical axis [m]) from one
        render pass: the colour equals :meth:`rgb`'s; the depth is read from the colour pass's
        depth buffer, where :meth:`depth` renders a second, segmented pass (equal to within a
        few mm: tests/sim/test_render.py), so a frame with both costs about one render."""
        self._renderer.disable_depth_rendering()
        self._renderer.update_scene(data, _camera_id(self.model, camera))
        return self._renderer.render_rgbd()

    def segmentation(self, data: mujoco.MjData, camera: str | int) -> np.ndarray:
        """(H, W) int32 id of the geom seen at each pixel, -1 where no geom is (sky, skybox)."""
        self._renderer.enable_segmentation_rendering()
        try:
            self._renderer.update_scene(data, _camera_id(self.model, camera))
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        is_geom = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
        return np.where(is_geom, seg[..., 0], -1).astype(np.int32)

    def close(self) -> None:
        """Free the GL context."""
        self._renderer.close()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
