# Type stubs of the module `swell` (python/module.cpp). The keywords of render() are the options
# of `swell render` (tests/python/test_module.py checks that this list is swell.render_keywords()).
import os
from typing import Any, Callable, Literal, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ImageLike = Union[str, os.PathLike[str], "Render", npt.NDArray[np.floating[Any]]]

class SceneError(ValueError):
    """A scene file, or a file it names, that cannot be read or is wrong."""

class RenderInterrupted(KeyboardInterrupt):
    """Raised by a render stopped by Ctrl-C; .render holds the samples done."""
    render: "Render"

class Scene:
    """A scene loaded once and rendered any number of times."""
    @property
    def path(self) -> str: ...
    @property
    def triangles(self) -> int: ...
    @property
    def materials(self) -> int: ...
    @property
    def emissive_triangles(self) -> int: ...

class Render:
    """The result of render()."""
    image: npt.NDArray[np.float32]  # H x W x 3, linear radiance, row 0 the top
    aovs: dict[str, npt.NDArray[np.float32]]
    stats: dict[str, Any]  # as `swell render --stats-json` writes it
    denoised: npt.NDArray[np.float32] | None  # with denoise=True
    complete: bool
    spp: float
    width: int
    height: int
    def write(self, path: Union[str, os.PathLike[str]]) -> None: ...

def devices() -> list[dict[str, Any]]: ...
def load_scene(path: Union[str, os.PathLike[str]]) -> Scene: ...
def render(
    scene: Scene,
    *,
    # the settings table (host/render/settings_table.h)
    width: int | None = ...,
    height: int | None = ...,
    spp: int | None = ...,
    max_bounces: int | None = ...,
    seed: int | None = ...,
    sampling: Literal["uniform", "cosine", "bsdf"] | None = ...,
    lights: Literal["bsdf", "nee", "mis"] | None = ...,
    environment_sampling: Literal["importance", "uniform"] | None = ...,
    emitter_sampling: Literal["area", "solid-angle"] | None = ...,
    sampler: Literal["independent", "sobol", "zsobol"] | None = ...,
    integrator: Literal["wavefront", "megakernel"] | None = ...,
    paths: int | None = ...,
    samples_per_slot: int | None = ...,
    local_size: int | None = ...,
    roulette_start: int | None = ...,
    roulette: Literal["sqrt", "throughput"] | None = ...,
    two_sided_lights: bool = ...,
    denoise: bool = ...,
    # the command line's other options
    device: str | int | None = ...,
    chunk_spp: int | None = ...,
    cl_options: str | None = ...,
    spatial_splits: bool = ...,
    device_memory: int | None = ...,
    camera_pos: Sequence[float] | None = ...,
    look_at: Sequence[float] | None = ...,
    up: Sequence[float] | None = ...,
    fov: float | None = ...,
    camera: int | None = ...,
    environment: str | float | Sequence[float] | None = ...,
    environment_strength: float | None = ...,
    time_limit: float | None = ...,
    checkpoint: str | os.PathLike[str] | None = ...,
    checkpoint_interval: float | None = ...,
    resume: str | os.PathLike[str] | None = ...,
    # the module's own
    aovs: Sequence[Literal["albedo", "normal", "depth"]] = ...,
    progress: Callable[[float, int, float], object] | None = ...,
) -> Render: ...
def render_keywords() -> list[str]: ...
def compare(test: ImageLike, reference: ImageLike, block: int = 16) -> dict[str, Any]: ...
def denoise(
    image: ImageLike,
    albedo: ImageLike | None = None,
    normal: ImageLike | None = None,
) -> npt.NDArray[np.float32]: ...
