# Type stubs of penumbra.color.
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

from . import RenderResult

ImageLike = Union[npt.ArrayLike, RenderResult]

def transform(image: ImageLike, *, display: str = ..., view: str = ..., config: str = ...,
              looks: Sequence[str] = ..., exposure: float = ..., input_space: str = ...,
              output_space: str = ..., inverse: bool = ...) -> npt.NDArray[np.float32]: ...
def write_exr(path: str, image: ImageLike, channels: Optional[Sequence[str]] = ..., *,
              half: bool = ..., compression: str = ...,
              attributes: Optional[Mapping[str, str]] = ...) -> None: ...
def read_exr(path: str) -> tuple[npt.NDArray[np.float32], list[str]]: ...
def write_image(path: str, image: ImageLike, *, bit_depth: int = ..., dither: bool = ...,
                alpha: str = ..., srgb: bool = ...,
                text: Optional[Mapping[str, str]] = ...) -> None: ...
def write_png(path: str, image: ImageLike, *, bit_depth: int = ..., dither: bool = ...,
              alpha: str = ..., srgb: bool = ...,
              text: Optional[Mapping[str, str]] = ...) -> None: ...
def read_image(path: str) -> npt.NDArray[np.float32]: ...
def describe_config(config: str = ...) -> dict[str, Any]: ...
