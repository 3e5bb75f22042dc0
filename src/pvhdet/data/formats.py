"""Readers and writers of the public Wildtrack / MultiviewX on-disk layout.

One :class:`Layout` describes how a dataset sits on disk (camera names, calibration folder and
unit, positionID grid, depth sign, frame-number widths). ``WILDTRACK`` and ``MULTIVIEWX`` are
the two public layouts; any other rig is a ``dataset.yaml`` read by :meth:`Layout.from_yaml`.
:func:`load_index` pairs frames across cameras and annotations by frame number and reports,
rather than hides, the frames that cannot be paired::

    <root>/Image_subsets/C1..CV/<frame>.png|jpg
    <root>/annotations_positions/<frame>.json
    <root>/calibrations/<intrinsic_dir>/intr_<cam>.xml     camera_matrix, distortion_coefficients (opencv-matrix)
    <root>/calibrations/extrinsic/extr_<cam>.xml           rvec, tvec (plain text or opencv-matrix)
    <root>/dataset.yaml                                    optional, see Layout.from_yaml

Cameras are returned in metres at the calibration's image size, with the distortion coefficients
of the images on disk (zeros when the file has none); annotation boxes stay in calibration pixels
of those (raw) images with NaN where a person is not visible (the files use -1).
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path

import cv2
import numpy as np
import yaml
from PIL import Image

from pvhdet.errors import DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.geometry.camera import DISTORTION_SIZES

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp")
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
DISTORTION_KEYS = ("distortion_coefficients", "dist_coeffs", "distortion")  # first found is read


@dataclass(frozen=True)
class Layout:
    """How one dataset is laid out on disk. Lengths in the calibration files are in ``unit``."""

    name: str
    camera_names: tuple[str, ...]  # calibration stems: extr_<name>.xml
    image_dirs: tuple[str, ...]  # Image_subsets/<dir>
    grid: WorldGrid  # positionID grid, metres
    calibration_size: tuple[int, int]  # (H, W) of the images the calibrations describe
    unit: str = "m"
    intrinsic_dir: str = "intrinsic"
    extrinsic_format: str = "opencv"  # "opencv" (opencv-matrix nodes) or "text" (Wildtrack)
    depth_sign: int | None = 1  # None: infer from the annotations
    annotation_digits: int = 8
    image_digits: int = 8
    image_ext: str = ".png"
    frame_rate: float | None = None  # frame numbers per second (None: unknown; tracking needs it)

    @property
    def num_views(self) -> int:
        return len(self.camera_names)

    @property
    def metres_per_unit(self) -> float:
        return UNITS[self.unit]

    @classmethod
    def from_yaml(cls, path: Path) -> Layout:
        """Read a ``dataset.yaml``; every missing or malformed key is reported with the file name."""
        path = Path(path)
        # Besides YAMLError, PyYAML's constructors raise ValueError / KeyError / IndexError /
        # AttributeError on bad explicitly tagged scalars ("!!int x", "!!bool x", "!!timestamp x",
        # "2001-13-45") and RecursionError on deep nesting; UnicodeDecodeError is a ValueError.
        try:
            spec = yaml.safe_load(path.read_text())
        except (OSError, ValueError, KeyError, IndexError, AttributeError, RecursionError, yaml.YAMLError) as exc:
            raise DatasetError(path, f"cannot read YAML ({exc.__class__.__name__}: {exc})") from None
        if not isinstance(spec, dict):
            raise DatasetError(path, "expected a mapping at top level")
        try:
            cams = spec["cameras"]
            grid = spec["grid"]
            layout = cls(
                name=str(spec.get("name", path.parent.name)),
                camera_names=tuple(str(c["name"]) for c in cams),
                image_dirs=tuple(str(c.get("images", f"C{i + 1}")) for i, c in enumerate(cams)),
                grid=WorldGrid(
                    origin=(float(grid["origin"][0]), float(grid["origin"][1])),
                    cell=float(grid["cell"]),
                    nx=int(grid["shape"][0]),
                    ny=int(grid["shape"][1]),
                ),
                calibration_size=(int(spec["calibration_size"][0]), int(spec["calibration_size"][1])),
                unit=str(spec.get("unit", "m")),
                intrinsic_dir=str(spec.get("intrinsic_dir", "intrinsic")),
                extrinsic_format=str(spec.get("extrinsic_format", "opencv")),
                depth_sign=None if spec.get("depth_sign", "auto") == "auto" else int(spec["depth_sign"]),
                annotation_digits=int(spec.get("annotation_digits", 8)),
                image_digits=int(spec.get("image_digits", 8)),
                image_ext="." + str(spec.get("image_ext", "png")).lstrip("."),
                frame_rate=None if spec.get("frame_rate") is None else float(spec["frame_rate"]),
            )
        except (KeyError, TypeError, ValueError, IndexError, OverflowError) as exc:  # OverflowError: int(.inf)
            raise DatasetError(path, f"malformed dataset.yaml: missing or bad key ({exc!r})") from None
        layout.validate(path)
        return layout

    def validate(self, source: Path | str = "layout") -> None:
        """Raise DatasetError on inconsistent values."""
        if self.unit not in UNITS:
            raise DatasetError(source, f"unit must be one of {sorted(UNITS)}, got {self.unit!r}")
        if self.extrinsic_format not in ("opencv", "text"):
            raise DatasetError(source, f"extrinsic_format must be 'opencv' or 'text', got {self.extrinsic_format!r}")
        if self.depth_sign not in (None, 1, -1):
            raise DatasetError(source, f"depth_sign must be 1, -1 or auto, got {self.depth_sign!r}")
        if len(self.camera_names) == 0 or len(self.camera_names) != len(self.image_dirs):
            raise DatasetError(source, "cameras: need at least one, each with a name and an image folder")
        if not all(s > 0 for s in self.calibration_size):  # image checks divide by it
            raise DatasetError(source, f"calibration_size must be a positive (H, W), got {list(self.calibration_size)}")
        finite = np.isfinite([*self.grid.origin, self.grid.cell]).all()
        if self.grid.nx < 1 or self.grid.ny < 1 or not self.grid.cell > 0 or not finite:
            raise DatasetError(source, f"grid: bad shape/cell/origin {self.grid}")
        if self.frame_rate is not None and not (np.isfinite(self.frame_rate) and self.frame_rate > 0):
            raise DatasetError(source, f"frame_rate must be a positive number of frames per second, got {self.frame_rate}")
        if not (1 <= self.annotation_digits <= 16 and 1 <= self.image_digits <= 16):  # used as format widths
            digits = (self.annotation_digits, self.image_digits)
            raise DatasetError(source, f"annotation_digits and image_digits must be 1..16, got {digits}")

    def to_yaml(self, path: Path) -> None:
        """Write this layout as ``dataset.yaml`` (the inverse of :meth:`from_yaml`)."""
        spec = {
            "name": self.name,
            "unit": self.unit,
            "depth_sign": "auto" if self.depth_sign is None else self.depth_sign,
            "calibration_size": list(self.calibration_size),
            "intrinsic_dir": self.intrinsic_dir,
            "extrinsic_format": self.extrinsic_format,
            "grid": {"origin": list(self.grid.origin), "cell": self.grid.cell, "shape": [self.grid.nx, self.grid.ny]},
            "cameras": [{"name": n, "images": d} for n, d in zip(self.camera_names, self.image_dirs)],
            "annotation_digits": self.annotation_digits,
            "image_digits": self.image_digits,
            "image_ext": self.image_ext.lstrip("."),
            "frame_rate": self.frame_rate,
        }
        Path(path).write_text(yaml.safe_dump(spec, sort_keys=False))

    def time_of(self, frame: int) -> float:
        """Seconds from frame number 0 to ``frame`` (the tracker's clock)."""
        hint = "give frame_rate (frame numbers per second) in dataset.yaml"
        return FrameClock.first_known(self.frame_rate, source=self.name, hint=hint).time_of(frame)

    def annotation_name(self, frame: int) -> str:
        return f"{frame:0{self.annotation_digits}d}.json"

    def image_name(self, frame: int) -> str:
        return f"{frame:0{self.image_digits}d}{self.image_ext}"


@dataclass(frozen=True)
class FrameClock:
    """Frame numbers to seconds: the one clock of every tracker input (detections files,
    checkpoint predictions, videos). Frame numbers map to time differently per source (Wildtrack
    numbers 10 fps video frames and annotates every fifth, MultiviewX annotates every frame at
    2 fps, a video numbers its own frames), so trackers get the real elapsed time."""

    frame_rate: float  # frame numbers per second, > 0

    def time_of(self, frame: int) -> float:
        """Seconds from frame number 0 to ``frame``."""
        return frame / self.frame_rate

    @classmethod
    def first_known(cls, *frame_rates: float | None, source: Path | str, hint: str) -> FrameClock:
        """The clock of the first of ``frame_rates`` that is not None (most specific first, e.g. a
        command's ``frame_rate=``, the rate stored beside a file, a dataset layout's).
        DatasetError naming ``source`` and saying ``hint`` when none is known; also when the
        first known one is not a positive finite number."""
        known = [r for r in frame_rates if r is not None]
        if not known:
            raise DatasetError(source, f"the frame rate is unknown: {hint}")
        rate = float(known[0])
        if not (np.isfinite(rate) and rate > 0):
            raise DatasetError(source, f"the frame rate must be a positive number of frame numbers per second, got {known[0]!r}")
        return cls(rate)


WILDTRACK = Layout(
    name="wildtrack",
    camera_names=("CVLab1", "CVLab2", "CVLab3", "CVLab4", "IDIAP1", "IDIAP2", "IDIAP3"),
    image_dirs=tuple(f"C{i}" for i in range(1, 8)),
    grid=WorldGrid(origin=(-3.0, -9.0), cell=0.025, nx=480, ny=1440),
    calibration_size=(1080, 1920),
    unit="cm",
    intrinsic_dir="intrinsic_zero",
    extrinsic_format="text",
    depth_sign=1,
    annotation_digits=8,
    image_digits=8,
    image_ext=".png",
    frame_rate=10.0,  # 10 fps video; frames 0, 5, 10, ... are annotated, 0.5 s apart
)

MULTIVIEWX = Layout(
    name="multiviewx",
    camera_names=tuple(f"Camera{i}" for i in range(1, 7)),
    image_dirs=tuple(f"C{i}" for i in range(1, 7)),
    grid=WorldGrid(origin=(0.0, 0.0), cell=0.025, nx=1000, ny=640),
    calibration_size=(1080, 1920),
    unit="m",
    intrinsic_dir="intrinsic",
    extrinsic_format="opencv",
    depth_sign=-1,  # its calibrations put visible points at negative camera z (hou-yz/MultiviewX#11)
    annotation_digits=5,
    image_digits=4,
    image_ext=".png",
    frame_rate=2.0,  # every frame annotated, 0.5 s apart
)

LAYOUTS = {"wildtrack": WILDTRACK, "multiviewx": MULTIVIEWX}


def resolve_layout(root: Path, fmt: str) -> Layout:
    """The layout of ``root``: ``fmt`` is "wildtrack", "multiviewx", "generic" (reads dataset.yaml)
    or "auto": generic when ``root`` has a dataset.yaml, else Wildtrack's layout when its
    calibrations are in ``intrinsic_zero/``, else MultiviewX's."""
    root = Path(root)
    if fmt == "auto":
        fmt = "generic" if (root / "dataset.yaml").is_file() else "wildtrack" if (root / "calibrations" / "intrinsic_zero").is_dir() else "multiviewx"
    if fmt == "generic":
        path = root / "dataset.yaml"
        if not path.is_file():
            raise DatasetError(path, "generic datasets need a dataset.yaml describing the rig (see README)")
        return Layout.from_yaml(path)
    if fmt not in LAYOUTS:
        raise DatasetError(root, f"unknown dataset format {fmt!r}; expected wildtrack, multiviewx, generic or auto")
    return LAYOUTS[fmt]


# --------------------------------------------------------------------------------------------
# Calibration files


def _parse_xml(path: Path) -> ET.Element:
    if not path.is_file():
        raise DatasetError(path, "calibration file is missing")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise DatasetError(path, f"malformed XML ({exc})") from None


def _check_matrix_header(path: Path, node: ET.Element, sizes: tuple[int, ...]) -> None:
    """An ``opencv-matrix`` node must declare one of ``sizes`` elements before OpenCV reads it.

    OpenCV trusts ``rows`` / ``cols``: negative ones corrupt its heap and abort the process.
    """
    fields = {k: [(e.text or "").strip() for e in node.findall(k)] for k in ("rows", "cols", "dt", "data")}
    if any(len(v) != 1 for v in fields.values()):
        raise DatasetError(path, f"<{node.tag}> needs exactly one <rows>, <cols>, <dt> and <data>")
    (rows,), (cols,), (dt,) = fields["rows"], fields["cols"], fields["dt"]
    match = re.fullmatch(r"([1-4]?)[a-zA-Z]", dt)
    if not (re.fullmatch(r"[0-9]{1,6}", rows) and re.fullmatch(r"[0-9]{1,6}", cols) and match):
        raise DatasetError(path, f"<{node.tag}> has a malformed header: rows={rows!r}, cols={cols!r}, dt={dt!r}")
    count = int(rows) * int(cols) * int(match.group(1) or 1)
    if count not in sizes:
        raise DatasetError(path, f"<{node.tag}> is declared {rows} x {cols} ({dt}), {count} numbers, expected {_one_of(sizes)}")


def _one_of(sizes: tuple[int, ...]) -> str:
    return str(sizes[0]) if len(sizes) == 1 else f"one of {', '.join(map(str, sizes))}"


def read_xml_array(path: Path, key: str, size: int | tuple[int, ...]) -> np.ndarray:
    """Read node ``key`` of an OpenCV storage file as ``size`` (or one of the sizes) finite float64 numbers.

    Handles both plain-text nodes (Wildtrack extrinsics) and ``opencv-matrix`` nodes, including
    base64-encoded ones (read through ``cv2.FileStorage``).
    """
    path = Path(path)
    sizes = (size,) if isinstance(size, int) else tuple(size)
    node = _parse_xml(path).find(key)
    if node is None:
        raise DatasetError(path, f"no <{key}> node")
    if node.get("type_id") == "opencv-matrix":
        _check_matrix_header(path, node, sizes)
        storage = cv2.FileStorage()  # open() raises cv2.error; the constructor turns it into SystemError
        try:
            storage.open(str(path), cv2.FILE_STORAGE_READ)
            mat = storage.getNode(key).mat()
        except cv2.error as exc:
            raise DatasetError(path, f"<{key}> is not a readable opencv-matrix ({exc})") from None
        finally:
            storage.release()
        if mat is None:
            raise DatasetError(path, f"<{key}> is not a readable opencv-matrix")
        values = np.asarray(mat, dtype=np.float64).reshape(-1)
    else:
        try:
            values = np.array([float(v) for v in (node.text or "").split()], dtype=np.float64)
        except ValueError as exc:
            raise DatasetError(path, f"<{key}> holds a non-number ({exc})") from None
    if values.size not in sizes:
        raise DatasetError(path, f"<{key}> has {values.size} numbers, expected {_one_of(sizes)}")
    if not np.isfinite(values).all():
        raise DatasetError(path, f"<{key}> contains NaN or infinite values: {values.tolist()}")
    return values


def read_distortion(path: Path) -> np.ndarray:
    """The lens distortion coefficients of an intrinsic file: its ``distortion_coefficients`` node
    (OpenCV's 4, 5, 8, 12 or 14 numbers; ``dist_coeffs`` / ``distortion`` are accepted too), zeros
    when it has none."""
    root = _parse_xml(Path(path))
    key = next((k for k in DISTORTION_KEYS if root.find(k) is not None), None)
    return np.zeros(5) if key is None else read_xml_array(path, key, DISTORTION_SIZES)


def read_camera(root: Path, layout: Layout, view: int) -> Camera:
    """Camera ``view`` of the dataset at ``root``: K, distortion, R (Rodrigues), t in metres, at
    the calibration size. The distortion describes the raw images on disk; readers undistort
    them (:mod:`pvhdet.data.undistort`)."""
    name = layout.camera_names[view]
    calib = Path(root) / "calibrations"
    intr = calib / layout.intrinsic_dir / f"intr_{name}.xml"
    extr = calib / "extrinsic" / f"extr_{name}.xml"
    K = read_xml_array(intr, "camera_matrix", 9).reshape(3, 3)
    if K[0, 0] <= 0 or K[1, 1] <= 0 or abs(K[2, 2] - 1.0) > 1e-6:
        raise DatasetError(intr, f"camera_matrix is not a pinhole intrinsic matrix: {K.tolist()}")
    dist = read_distortion(intr)
    rvec = read_xml_array(extr, "rvec", 3)
    tvec = read_xml_array(extr, "tvec", 3) * layout.metres_per_unit
    R, _ = cv2.Rodrigues(rvec)
    if not np.isfinite(R).all():  # |rvec| beyond ~1e154 overflows inside Rodrigues
        raise DatasetError(extr, f"rvec {rvec.tolist()} is not a usable rotation vector (rotation matrix is not finite)")
    return Camera(name=name, K=K, R=R, t=tvec, image_size=layout.calibration_size, depth_sign=layout.depth_sign or 1, dist=dist)


def write_camera(root: Path, layout: Layout, camera: Camera) -> None:
    """Write one camera's intrinsic (K, distortion) and extrinsic XML in ``layout``'s format (t in its unit)."""
    calib = Path(root) / "calibrations"
    (calib / layout.intrinsic_dir).mkdir(parents=True, exist_ok=True)
    (calib / "extrinsic").mkdir(parents=True, exist_ok=True)
    intr = cv2.FileStorage(str(calib / layout.intrinsic_dir / f"intr_{camera.name}.xml"), cv2.FILE_STORAGE_WRITE)
    intr.write("camera_matrix", camera.K)
    intr.write("distortion_coefficients", camera.dist.reshape(-1, 1))
    intr.release()
    rvec = cv2.Rodrigues(camera.R)[0].reshape(3, 1)
    tvec = camera.t.reshape(3, 1) / layout.metres_per_unit
    path = calib / "extrinsic" / f"extr_{camera.name}.xml"
    if layout.extrinsic_format == "text":
        fmt = lambda v: " ".join(repr(float(x)) for x in v.reshape(-1))
        path.write_text(
            f'<?xml version="1.0"?>\n<opencv_storage>\n  <rvec>\n    {fmt(rvec)}\n  </rvec>\n'
            f"  <tvec>\n    {fmt(tvec)}\n  </tvec>\n</opencv_storage>\n"
        )
    else:
        extr = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
        extr.write("rvec", rvec)
        extr.write("tvec", tvec)
        extr.release()


# --------------------------------------------------------------------------------------------
# Annotations


@dataclass(frozen=True)
class FrameAnnotation:
    """The people of one frame. Boxes are (xmin, ymin, xmax, ymax) calibration pixels, NaN = not visible."""

    frame: int
    person_id: np.ndarray  # N
    position_id: np.ndarray  # N
    xy: np.ndarray  # N x 2 world metres
    boxes: np.ndarray  # N x V x 4

    def __len__(self) -> int:
        return int(self.person_id.shape[0])


def read_annotation(path: Path, layout: Layout, frame: int) -> FrameAnnotation:
    """Parse one ``annotations_positions/<frame>.json`` file, validating every field."""
    path = Path(path)
    try:
        people = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:  # RecursionError: deep nesting
        raise DatasetError(path, f"cannot read annotation JSON ({exc.__class__.__name__}: {exc})") from None
    if not isinstance(people, list):
        raise DatasetError(path, "expected a JSON list of people")
    V = layout.num_views
    pids, pos, boxes = [], [], np.full((len(people), V, 4), np.nan)
    for n, person in enumerate(people):
        try:
            pids.append(np.int64(int(person["personID"])))  # OverflowError beyond 64 bits
            pos.append(np.int64(int(person["positionID"])))
            views = person["views"]
            if len(views) != V:
                raise DatasetError(path, f"person {n} has {len(views)} views but the rig has {V} cameras (camera count mismatch)")
            for view in views:
                v = int(view["viewNum"])
                if not 0 <= v < V:
                    raise DatasetError(path, f"person {n}: viewNum {v} outside 0..{V - 1} (camera count mismatch)")
                box = [float(view[k]) for k in ("xmin", "ymin", "xmax", "ymax")]
                if not np.isfinite(box).all():
                    raise DatasetError(path, f"person {n}, view {v}: non-finite box {box}")
                if box != [-1.0, -1.0, -1.0, -1.0]:
                    boxes[n, v] = box
        except DatasetError:
            raise
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise DatasetError(path, f"person {n}: missing or malformed field ({exc!r})") from None
    position_id = np.asarray(pos, dtype=np.int64)
    off_grid = (position_id < 0) | (position_id >= layout.grid.nx * layout.grid.ny)
    if off_grid.any():
        raise DatasetError(path, f"unknown positionID {int(position_id[off_grid][0])} (grid is {layout.grid.nx} x {layout.grid.ny})")
    xy = layout.grid.world_from_position_id(position_id) if len(pos) else np.zeros((0, 2))
    person_id = np.asarray(pids, np.int64)
    for array in (person_id, position_id, xy, boxes):
        array.setflags(write=False)  # annotations are read once and shared (DatasetIndex.annotation)
    return FrameAnnotation(frame=frame, person_id=person_id, position_id=position_id, xy=xy, boxes=boxes)


def write_annotation(path: Path, annotation: FrameAnnotation) -> None:
    """Write ``annotation`` in the public JSON schema (-1 boxes for not visible)."""
    people = []
    for n in range(len(annotation)):
        views = []
        for v, box in enumerate(annotation.boxes[n]):
            vals = [-1, -1, -1, -1] if np.isnan(box).any() else [int(round(b)) for b in box]
            views.append(dict(zip(("viewNum", "xmin", "ymin", "xmax", "ymax"), [v, *vals])))
        people.append({"personID": int(annotation.person_id[n]), "positionID": int(annotation.position_id[n]), "views": views})
    Path(path).write_text(json.dumps(people, indent=1))


# --------------------------------------------------------------------------------------------
# Index of a dataset on disk


def _frame_numbers(folder: Path, suffixes: tuple[str, ...]) -> dict[int, Path]:
    out: dict[int, Path] = {}
    for p in folder.iterdir():
        if p.suffix.lower() in suffixes and re.fullmatch(r"\d+", p.stem):
            out[int(p.stem)] = p
    return out


def image_size_of(path: Path) -> tuple[int, int]:
    """(H, W) read from the image header only; DatasetError if the file is not a readable image."""
    try:
        with Image.open(path) as im:
            w, h = im.size
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise DatasetError(path, f"not a readable image ({exc.__class__.__name__}: {exc})") from None
    return h, w


def check_image_size(path: Path, size: tuple[int, int], calibration_size: tuple[int, int]) -> None:
    """Images may be stored at any scale of the calibration's size, but not at another aspect ratio."""
    (h, w), (hc, wc) = size, calibration_size
    if abs((w / h) / (wc / hc) - 1.0) > 0.01:
        raise DatasetError(path, f"image size {w}x{h} does not match the calibration's {wc}x{hc} (aspect ratio differs)")


@dataclass
class DatasetIndex:
    """Frames of one dataset on disk paired across cameras and annotations by frame number."""

    root: Path
    layout: Layout
    cameras: list[Camera]  # at layout.calibration_size, metres, with the distortion of the stored images
    frames: list[int]  # usable frames, sorted
    annotation_paths: dict[int, Path]
    image_paths: dict[int, list[Path]] | None  # None when the dataset has no images
    image_size: tuple[int, int] | None  # (H, W) of the stored images
    problems: list[str] = field(default_factory=list)  # frames that could not be paired, and why
    _annotations: dict[int, FrameAnnotation] = field(default_factory=dict, repr=False, compare=False)

    @property
    def num_views(self) -> int:
        return self.layout.num_views

    def annotation(self, frame: int) -> FrameAnnotation:
        """The frame's annotation, read (and checked) once, then kept: training reads every
        frame every epoch."""
        if frame not in self._annotations:
            self._annotations[frame] = read_annotation(self.annotation_paths[frame], self.layout, frame)
        return self._annotations[frame]


def infer_depth_sign(cameras: list[Camera], annotations: list[FrameAnnotation], source: Path) -> int:
    """The sign of camera z of annotated, visible people, agreed by every camera."""
    signs = []
    for v, cam in enumerate(cameras):
        z = [(cam.R @ np.array([*a.xy[n], 0.0]) + cam.t)[2] for a in annotations for n in range(len(a)) if not np.isnan(a.boxes[n, v]).any()]
        if z:
            signs.append(1 if np.median(z) > 0 else -1)
    if not signs:
        raise DatasetError(source, "depth_sign is 'auto' but no annotated visible person exists to infer it from")
    if len(set(signs)) > 1:
        raise DatasetError(source, f"depth_sign 'auto': cameras disagree on the sign of visible depth ({signs})")
    return signs[0]


def load_index(root: Path | str, layout: Layout, num_views: int | None = None, check_all_images: bool = False) -> DatasetIndex:
    """Index the dataset at ``root``. Structural problems raise DatasetError before any long work.

    ``num_views`` (from the config) must equal the layout's camera count when given. The first
    image of every camera is header-checked (all images with ``check_all_images``).
    """
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(root, "dataset root does not exist")
    if num_views is not None and num_views != layout.num_views:
        raise DatasetError(root, f"camera count mismatch: config says {num_views} views, the dataset has {layout.num_views} cameras")
    cameras = [read_camera(root, layout, v) for v in range(layout.num_views)]
    ann_dir = root / "annotations_positions"
    if not ann_dir.is_dir():
        raise DatasetError(ann_dir, "annotation folder is missing")
    annotation_paths = _frame_numbers(ann_dir, (".json",))
    if not annotation_paths:
        raise DatasetError(ann_dir, "no <frame>.json annotation files")
    problems: list[str] = []
    frames = set(annotation_paths)
    image_paths = None
    image_size = None
    img_root = root / "Image_subsets"
    if img_root.is_dir():
        per_cam = []
        for d in layout.image_dirs:
            folder = img_root / d
            if not folder.is_dir():
                raise DatasetError(folder, "camera image folder is missing")
            per_cam.append(_frame_numbers(folder, IMAGE_EXTENSIONS))
        all_frames = set(annotation_paths).union(*per_cam)
        for f in sorted(all_frames):
            missing = [layout.image_dirs[v] for v, imgs in enumerate(per_cam) if f not in imgs]
            if f not in annotation_paths:
                problems.append(f"frame {f}: images but no annotation file")
            elif missing:
                problems.append(f"frame {f}: no image in {', '.join(missing)}")
        frames = {f for f in annotation_paths if all(f in imgs for imgs in per_cam)}
        if not frames:
            raise DatasetError(img_root, "no frame has both an annotation and an image in every camera")
        image_paths = {f: [imgs[f] for imgs in per_cam] for f in sorted(frames)}
        check = sorted(frames) if check_all_images else sorted(frames)[:1]
        for f in check:
            for p in image_paths[f]:
                size = image_size_of(p)
                check_image_size(p, size, layout.calibration_size)
                if image_size is None:
                    image_size = size
                elif size != image_size:
                    raise DatasetError(p, f"image size {size[1]}x{size[0]} differs from the dataset's {image_size[1]}x{image_size[0]}")
    if layout.depth_sign is None:
        sample = [read_annotation(annotation_paths[f], layout, f) for f in sorted(annotation_paths)[:5]]
        sign = infer_depth_sign(cameras, sample, root / "dataset.yaml")
        problems.append(f"depth_sign inferred from annotations: {sign:+d}")
        cameras = [replace(c, depth_sign=sign) for c in cameras]
        layout = replace(layout, depth_sign=sign)
    return DatasetIndex(
        root=root,
        layout=layout,
        cameras=cameras,
        frames=sorted(frames),
        annotation_paths=annotation_paths,
        image_paths=image_paths,
        image_size=image_size,
        problems=problems,
    )


def read_rig(root: Path | str, fmt: str = "auto") -> tuple[Layout, list[Camera]]:
    """The layout and cameras of a calibrated rig at ``root`` (``dataset.yaml`` + ``calibrations/``,
    no annotations or images needed: a deployed rig). Its depth sign must be given (1 or -1):
    without annotations there is nothing to infer it from. The cameras carry the calibrations'
    lens distortion (the caller undistorts the frames: :mod:`pvhdet.data.undistort`)."""
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(root, "rig folder does not exist")
    layout = resolve_layout(root, fmt)
    if layout.depth_sign is None:
        raise DatasetError(root / "dataset.yaml", "depth_sign is 'auto', which needs annotations; give 1 or -1 for a rig (see README)")
    return layout, [read_camera(root, layout, v) for v in range(layout.num_views)]
