"""Reading a camera image of a dataset, checked against the size the dataset stores."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pvhdet.errors import DatasetError


def read_image(path: Path | str, size: tuple[int, int]) -> np.ndarray:
    """Read a camera image as uint8 H x W x 3 BGR; DatasetError naming the file if it is unreadable
    or not ``size`` (H, W), the dataset's stored image size."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise DatasetError(path, "not a readable image")
    if image.shape[:2] != tuple(size):
        raise DatasetError(path, f"image size {image.shape[1]}x{image.shape[0]} differs from the dataset's {size[1]}x{size[0]} (W x H)")
    return image
