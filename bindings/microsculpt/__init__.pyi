"""Type stubs of the microsculpt package (the native module microsculpt._core)."""

from __future__ import annotations

import os
from typing import Callable, Iterator, Mapping, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

# The scale-out submodules (they need the dask extra), imported on first access:
# microsculpt.dask (render on a cluster) and microsculpt.batch (sculpt + bake many assets).
from . import batch as batch
from . import dask as dask

__version__: str

# The limits every call checks its arguments against.
MAX_IMAGE_SIDE: int
MAX_THREADS: int
MAX_SPP: int
MAX_DEPTH: int

Vec2 = Sequence[float]
Vec3 = Sequence[float]
Vec4 = Sequence[float]
PathLike = Union[str, os.PathLike[str]]
FloatArray = npt.NDArray[np.float32]

class Error(RuntimeError):
    """An error of the library (bad file, JSON, option); the message names the input."""

class MicrosculptWarning(UserWarning):
    """A warning of the library (loader, brush, ...), raised when the call returns."""

class Camera:
    """A perspective pinhole camera; pixel (0, 0) is the top-left."""
    def __init__(
        self,
        eye: Vec3 = (0.0, 0.0, 3.0),
        target: Vec3 = (0.0, 0.0, 0.0),
        up: Vec3 = (0.0, 1.0, 0.0),
        yfov_deg: float = 40.0,
        name: str = "",
    ) -> None: ...
    @staticmethod
    def look_at(
        eye: Vec3, target: Vec3, up: Vec3 = (0.0, 1.0, 0.0), yfov_deg: float = 40.0
    ) -> Camera: ...
    name: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    yfov: float
    """Vertical field of view, radians."""
    yfov_deg: float
    @property
    def in_scene(self) -> bool: ...
    def basis(
        self,
    ) -> tuple[
        tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]
    ]: ...
    def project(self, p: Vec3, width: int, height: int) -> Optional[tuple[float, float, float]]:
        """Film position (x, y) in pixels and the depth along the view axis of world point p, or
        None when p is behind the eye.
        """
    def generate_ray(
        self, film: Vec2, width: int, height: int
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
    def copy(self) -> Camera: ...

def frame_bounds(bmin: Vec3, bmax: Vec3, yfov_deg: float = 40.0) -> Camera: ...

class Environment:
    """A lat-long environment map, rotated about +Y and scaled by intensity."""
    def __init__(
        self,
        path: PathLike,
        rotation_deg: float = 0.0,
        intensity: float = 1.0,
        mis_compensation: bool = False,
    ) -> None: ...
    @staticmethod
    def from_array(
        image: FloatArray,
        rotation_deg: float = 0.0,
        intensity: float = 1.0,
        mis_compensation: bool = False,
    ) -> Environment: ...
    @staticmethod
    def constant(radiance: Vec3) -> Environment: ...
    @property
    def rotation(self) -> float: ...
    @property
    def rotation_deg(self) -> float: ...
    @property
    def intensity(self) -> float: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def power(self) -> float: ...
    @property
    def image(self) -> FloatArray: ...
    def eval(self, d: Vec3) -> tuple[float, float, float]: ...
    def pdf(self, d: Vec3) -> float: ...
    def sample(
        self, u: Vec2
    ) -> Optional[tuple[tuple[float, float, float], tuple[float, float, float], float]]: ...
    def direction_to_uv(self, d: Vec3) -> tuple[float, float]: ...
    def uv_to_direction(self, uv: Vec2) -> tuple[float, float, float]: ...

class Mesh:
    """One glTF primitive (local space) with its direction field.

    Arrays read back as read-only float32 copies; assign a whole array to change one.
    """
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int: ...
    @property
    def gltf_mesh(self) -> int: ...
    @property
    def gltf_primitive(self) -> int: ...
    material: int
    @property
    def vertex_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    positions: FloatArray
    """(N, 3) float32."""
    normals: FloatArray
    """(N, 3) float32, normalised on assignment."""
    uvs: Optional[FloatArray]
    """TEXCOORD_0, (N, 2) float32, or None."""
    @property
    def uv1(self) -> Optional[FloatArray]: ...
    @property
    def tangents(self) -> Optional[FloatArray]: ...
    @property
    def indices(self) -> npt.NDArray[np.uint32]: ...
    direction: FloatArray
    """Groove direction per vertex, (N, 3) float32 (a line field). Assigned vectors that
    are not unit and tangent (to 1e-5) are projected and normalised; sets field_edited."""
    strength: FloatArray
    """Anisotropy strength multiplier per vertex, (N,) float32 >= 0; sets field_edited."""
    @property
    def loaded_direction(self) -> FloatArray: ...
    @property
    def loaded_strength(self) -> FloatArray: ...
    @property
    def field_source(self) -> str: ...
    @property
    def field_edited(self) -> bool: ...
    @property
    def had_normals(self) -> bool: ...
    @property
    def had_tangents(self) -> bool: ...
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...

class Material:
    """glTF metallic-roughness + KHR_materials_anisotropy; fields are range-checked."""

    name: str
    @property
    def index(self) -> int: ...
    base_color_factor: tuple[float, float, float, float]
    metallic_factor: float
    roughness_factor: float
    normal_scale: float
    emissive_factor: tuple[float, float, float]
    emissive_strength: float
    has_anisotropy: bool
    anisotropy_strength: float
    anisotropy_rotation: float
    """Radians, CCW from the tangent."""
    specular_factor: float
    double_sided: bool
    base_color_texture: int
    metallic_roughness_texture: int
    normal_texture: int
    emissive_texture: int
    anisotropy_texture: int

class Light:
    """A punctual light (point/spot: W/sr; directional: irradiance W/m^2; linear RGB)."""
    @staticmethod
    def point(p: Vec3, intensity: Vec3) -> Light: ...
    @staticmethod
    def directional(toward_light: Vec3, irradiance: Vec3) -> Light: ...
    @staticmethod
    def spot(p: Vec3, dir: Vec3, inner_rad: float, outer_rad: float, intensity: Vec3) -> Light: ...
    @property
    def type(self) -> str: ...
    name: str
    position: tuple[float, float, float]
    direction: tuple[float, float, float]
    intensity: tuple[float, float, float]
    cos_inner: float
    cos_outer: float
    @property
    def in_scene(self) -> bool: ...
    def copy(self) -> Light: ...

def parse_light_spec(spec: str) -> Light: ...

class MeshList(Sequence[Mesh]):
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, index: int) -> Mesh: ...
    @overload
    def __getitem__(self, name: str) -> Mesh: ...  # type: ignore[override]
    def __iter__(self) -> Iterator[Mesh]: ...
    def names(self) -> list[str]: ...

class MaterialList(Sequence[Material]):
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, index: int) -> Material: ...
    @overload
    def __getitem__(self, name: str) -> Material: ...  # type: ignore[override]
    def __iter__(self) -> Iterator[Material]: ...
    def names(self) -> list[str]: ...

class LightList(Sequence[Light]):
    """A live view of scene.lights; items are copied in."""
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, index: int) -> Light: ...
    @overload
    def __getitem__(self, name: str) -> Light: ...  # type: ignore[override]
    def __setitem__(self, index: int, item: Light) -> None: ...
    def __delitem__(self, index: int) -> None: ...
    def __iter__(self) -> Iterator[Light]: ...
    def append(self, item: Light) -> None: ...
    def insert(self, index: int, item: Light) -> None: ...
    def extend(self, items: Sequence[Light]) -> None: ...
    def clear(self) -> None: ...
    def names(self) -> list[str]: ...

class CameraList(Sequence[Camera]):
    """A live view of scene.cameras; items are copied in."""
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, index: int) -> Camera: ...
    @overload
    def __getitem__(self, name: str) -> Camera: ...  # type: ignore[override]
    def __setitem__(self, index: int, item: Camera) -> None: ...
    def __delitem__(self, index: int) -> None: ...
    def __iter__(self) -> Iterator[Camera]: ...
    def append(self, item: Camera) -> None: ...
    def insert(self, index: int, item: Camera) -> None: ...
    def extend(self, items: Sequence[Camera]) -> None: ...
    def clear(self) -> None: ...
    def names(self) -> list[str]: ...

class Scene:
    """A glTF scene: meshes, materials, lights, cameras and an optional environment."""
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: PathLike) -> Scene: ...
    @property
    def path(self) -> str: ...
    @property
    def meshes(self) -> MeshList: ...
    @property
    def materials(self) -> MaterialList: ...
    @property
    def lights(self) -> LightList: ...
    @lights.setter
    def lights(self, items: Sequence[Light]) -> None: ...
    @property
    def cameras(self) -> CameraList: ...
    @cameras.setter
    def cameras(self, items: Sequence[Camera]) -> None: ...
    environment: Optional[Environment]
    @property
    def instances(self) -> list[dict[str, object]]:
        """[{'mesh': index, 'node': glTF node, 'to_world': (4, 4) float32}], one per placed mesh
        (world = to_world @ [local, 1])
        """
    @property
    def texture_count(self) -> int: ...
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
    def find_camera(self, name: str) -> int: ...
    def material_of(self, mesh: Mesh) -> Optional[Material]: ...
    def copy(self) -> Scene: ...
    def __copy__(self) -> Scene: ...
    def __deepcopy__(self, memo: dict) -> Scene: ...
    def save(
        self, path: PathLike, texture_size: int = 1024, supersample: int = 2, padding: int = 16
    ) -> None: ...

class PreparedScene:
    """A copy of a scene with its BVH and emissive triangles built once: render() of it
    reuses the build (the same images). Edits of the Scene made later do not reach it."""
    def __init__(self, scene: Scene, threads: int = 0) -> None: ...
    @property
    def build_seconds(self) -> float: ...
    @staticmethod
    def build_count() -> int:
        """A statistic: how many prepared scenes (each one BVH build) this process has built so far,
        render(Scene) calls and Dask tiles included.
        """

def write_demo_scene(dir: PathLike) -> dict[str, str]: ...
def render(
    scene: Union[Scene, PreparedScene],
    camera: Union[Camera, str, None] = None,
    width: int = 512,
    height: int = 512,
    spp: int = 16,
    max_depth: int = 8,
    seed: int = 0,
    aovs: Sequence[str] = ...,
    threads: int = 0,
    progress: Optional[Callable[[int, int], object]] = None,
    sampler: str = "sobol",
    env_strategy: str = "mis",
    crop: Optional[Sequence[int]] = None,
    tile_size: int = 16,
    field_spacing: int = 16,
) -> Union[FloatArray, dict[str, FloatArray]]:
    """Path-traces the scene (a Scene, or a PreparedScene to reuse its build). camera: a Camera, the
    name of one of the scene's cameras, or None for the scene's first camera (else a view framing
    the scene). Returns the beauty as float32 (H, W, 3), or with aovs (names from albedo, normal,
    direction, uv, depth, specular, id, field_lines, or 'all') a dict {'beauty': ..., name: (H, W,
    C)}. field_lines is the groove field drawn as segments every field_spacing pixels, RGBA
    premultiplied: beauty with the overlay = fl[..., :3] + (1 - fl[..., 3:]) * beauty. The result is
    bit-identical to `microsculpt render` with the same settings, for any thread count.
    """

def aov_names() -> list[str]: ...
def apply_strokes(
    scene: Scene,
    strokes: Union[PathLike, Mapping[str, object]],
    threads: int = 0,
    base_dir: Optional[PathLike] = None,
    field: Optional[str] = None,
    field_size: Optional[int] = None,
) -> dict[str, object]:
    """Replays strokes — a microsculpt_strokes file path, or the same document as a dict (mask paths
    relative to base_dir) — on the scene's direction field, in place. Returns {'strokes':
    [per-stroke dicts: tool, stamps, vertices_touched, light_kind ('index', 'direction', 'auto',
    'auto_each' or 'brightest'), light, score, runner_up, scores, summary, ...], 'candidates':
    [light descriptions], 'seconds'}. A bad stroke raises microsculpt.Error (naming the JSON path)
    and leaves the scene unchanged. field: where each mesh's field lives — None (a texture for
    meshes with non-overlapping UVs, of their KHR texture's size or field_size or 1024; else the
    vertices), 'vertex' or 'texture' (like sculpt --field).
    """

def run_asset_job(
    scene: PathLike,
    output: PathLike,
    strokes: PathLike,
    environment: Optional[Environment] = None,
    lights: Sequence[str] = (),
    threads: int = 0,
    field: Optional[str] = None,
    field_size: Optional[int] = None,
    bake_size: int = 0,
    encoding: str = "khr",
    udim: bool = False,
    bake_format: str = "png",
) -> dict[str, object]:
    """One asset through sculpt and bake, as `microsculpt sculpt SCENE --strokes STROKES -o OUTPUT`
    and then, with bake_size > 0, `microsculpt bake OUTPUT --mesh MESH --size BAKE_SIZE --encoding
    ENCODING [--udim] -o <OUTPUT stem>.<mesh label>.tangent.<png|exr>` for every mesh the strokes
    edited write them (byte for byte the same files): the task of python -m microsculpt.batch.
    environment: an Environment; lights: --light SPECs; field, field_size: as apply_strokes. A bad
    input does not raise: it ends the job, and the result says why and where. Returns {'error':
    message or None, 'failed_in': 'load', 'strokes', 'save', 'bake' or None, 'seconds': {stage:
    seconds}, 'strokes': [apply_strokes' per-stroke dicts], 'candidates', 'outputs': [files written,
    relative to OUTPUT's folder], 'baked': [{'mesh', 'path'}], 'not_baked': [{'mesh', 'reason'}]}.
    """

def bake(
    scene: Scene,
    mesh: Union[Mesh, str, int],
    size: int = 1024,
    encoding: str = "khr",
    grooves: bool = False,
    padding: int = 16,
    supersample: int = 2,
    udim: bool = False,
    rotation: float = 0.0,
    relative_to_material_rotation: bool = False,
    field_source: str = "as_rendered",
    threads: int = 0,
) -> Union[FloatArray, dict[int, FloatArray]]: ...
def write_tangent_map(
    path: PathLike,
    image: Union[FloatArray, Mapping[int, FloatArray]],
    exr_type: str = "half",
    png_bits: int = 16,
) -> list[str]: ...
def read_image(path: PathLike, srgb_to_linear: bool = False, layer: str = "") -> FloatArray: ...
def write_image(
    path: PathLike,
    image: FloatArray,
    exposure: float = 0.0,
    srgb: bool = True,
    bits: int = 8,
    view: str = "standard",
    ocio: str = "",
    ocio_view: str = "",
) -> None: ...
def write_exr(
    path: PathLike, layers: Mapping[str, FloatArray], pixel_type: str = "float"
) -> None: ...

__all__: list[str]
