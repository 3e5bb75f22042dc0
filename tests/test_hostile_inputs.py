"""Hostile inputs: randomly corrupted dataset files end in pvhdet's own errors, never a raw traceback.

Each property takes a real file (Wildtrack / MultiviewX calibrations and annotations, MultiviewX
JPEG frames) or a valid file written by the package, corrupts it at random, and runs the reader.
Every example must either succeed (the corruption was harmless, and the result is still sane) or
raise :class:`DatasetError` whose ``.path`` is the corrupted file. Any other exception (cv2.error,
OverflowError, RecursionError, UnicodeDecodeError, ZeroDivisionError, a bare ValueError...) fails.

========================  ==================================================  ============
suite                     reader                                              max_examples
========================  ==================================================  ============
calibration XML           load_index -> read_camera -> read_xml_array         60
annotation JSON           check_dataset -> read_annotation                    60
dataset.yaml              resolve_layout(root, "generic") -> Layout.from_yaml 40
image files               check_dataset -> image_size_of, check_image_size    30
mask files                read_mask                                           30
reference result files    read_reference                                      40
checkpoint files          tasks.load_checkpoint (a real Trainer checkpoint)   40
CLI end to end            pvhdet data-check (4 fixed cases, no hypothesis)    --
========================  ==================================================  ============

Rare cases, found by the search once (opencv-matrix headers that crash OpenCV) or by reading the
code (an rvec that overflows Rodrigues), are pinned as plain tests next to their property. Run with
``--hypothesis-show-statistics`` to see how many examples were harmless and how many raised.
The CLI's one-line report of a broken checkpoint is tested in tests/test_cli.py.
"""

from __future__ import annotations

import copy
import json
import re
import shutil
import struct
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import cv2
import numpy as np
import pytest
import torch
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from pvhdet.data.check import check_dataset
from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, Layout, load_index, resolve_layout
from pvhdet.data.masks import read_mask, write_mask_atomic
from pvhdet.errors import DatasetError
from pvhdet.metrics.result_files import read_reference
from pvhdet.simulator import SyntheticDataset
from tests.helpers import TINY_BEV, module_for, run_cli

T = TypeVar("T")


def hostile(n: int):
    """Hypothesis settings of these suites: ``n`` examples, no deadline, files in tmp_path reused."""
    return settings(
        max_examples=n,
        deadline=None,
        database=None,  # no .hypothesis/ folder in the working tree
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


def succeeds_or_names(path: Path, call: Callable[[], T]) -> T | None:
    """``call()``'s result, or None when it raised DatasetError naming ``path`` (anything else propagates)."""
    try:
        result = call()
    except DatasetError as exc:
        assert exc.path.resolve() == path.resolve(), f"error names {exc.path}, but {path} was corrupted: {exc}"
        assert path.name in str(exc) and exc.problem.strip()
        assert "\n" not in str(exc), f"the CLI prints errors as one line: {str(exc)!r}"
        event("DatasetError")  # --hypothesis-show-statistics shows how often each branch ran
        return None
    event("harmless")
    return result


# --------------------------------------------------------------------------------------------
# Small writable copies of the real fixtures


def copy_file(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dst)
    dst.chmod(0o644)  # the fixtures are read-only


def calibration_files(root: Path, layout: Layout) -> list[Path]:
    calib = root / "calibrations"
    return [
        path for name in layout.camera_names for path in (calib / layout.intrinsic_dir / f"intr_{name}.xml", calib / "extrinsic" / f"extr_{name}.xml")
    ]


def small_copy(src: Path, dst: Path, layout: Layout, frames: list[int], image_frames: list[int] = ()) -> Path:
    """Calibrations, the annotations of ``frames`` and the JPEG frames ``image_frames`` of ``src``."""
    for path in calibration_files(src, layout):
        copy_file(path, dst / path.relative_to(src))
    for frame in frames:
        name = Path("annotations_positions") / layout.annotation_name(frame)
        copy_file(src / name, dst / name)
    for frame in image_frames:
        for d in layout.image_dirs:
            name = Path("Image_subsets") / d / f"{frame:0{layout.image_digits}d}.jpg"
            copy_file(src / name, dst / name)
    return dst


# --------------------------------------------------------------------------------------------
# Corruptions


ODD_BYTES = st.sampled_from([b"\xff\xfe", b"\x80", b"\x00", b"\xc3\x28", b"\xed\xa0\x80", b"\t", b"<", b"&"])


@st.composite
def byte_edit(draw, data: bytes) -> bytes:
    """Truncate, delete / duplicate / swap characters, inject random (often non-UTF-8) bytes, or empty."""
    op = draw(st.sampled_from(["truncate", "delete", "duplicate", "swap", "inject", "empty"]))
    if op == "empty" or not data:
        return b""
    i = draw(st.integers(0, len(data) - 1))
    j = draw(st.integers(i, min(len(data), i + 16)))
    if op == "truncate":
        return data[:i]
    if op == "delete":
        return data[:i] + data[j:]
    if op == "duplicate":
        return data[:j] + data[i:j] + data[j:]
    if op == "swap":
        out = bytearray(data)
        k = draw(st.integers(0, len(data) - 1))
        out[i], out[k] = out[k], out[i]
        return bytes(out)
    return data[:i] + draw(st.binary(min_size=1, max_size=8) | ODD_BYTES) + data[i:]


NUMBER = re.compile(rb"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")
ELEMENT = re.compile(rb"<(\w+)[^>]*>.*?</\1>\s*", re.S)
BAD_NUMBERS = st.sampled_from(
    [
        b"abc",
        b"nan",
        b"NaN",
        b"inf",
        b"-inf",
        b"1e999",
        b"1e308",
        b"-1e308",
        b"1e200",
        b"1e-320",
        b"0",
        b"-0",
        b"",
        b"0x10",
        b"1,5",
        b"9" * 400,
        b"--1",
        b"1e",
    ]
) | st.floats().map(lambda f: repr(f).encode())
MATRIX_HEADER = {
    b"rows": [b"-1", b"0", b"1", b"2", b"4", b"9", b"2147483648", b"x", b""],
    b"cols": [b"-1", b"0", b"1", b"3", b"9", b"99999999", b"1.5", b""],
    b"dt": [b"f", b"u", b"i", b"c", b"2d", b"3d", b"zz", b""],
}


@st.composite
def xml_edit(draw, data: bytes) -> bytes:
    """Replace a number, drop an element, or change an opencv-matrix's rows / cols / dt."""
    op = draw(st.sampled_from(["number", "drop_node", "matrix_header"]))
    if op == "number":
        spans = [m.span() for m in NUMBER.finditer(data)]
        if spans:
            a, b = draw(st.sampled_from(spans))
            return data[:a] + draw(BAD_NUMBERS) + data[b:]
    elif op == "drop_node":
        spans = [m.span() for m in ELEMENT.finditer(data)]
        spans += [m.span() for m in ELEMENT.finditer(data, data.find(b">", data.find(b"<opencv_storage")) + 1)]
        if spans:
            a, b = draw(st.sampled_from(spans))
            return data[:a] + data[b:]
    else:
        tag = draw(st.sampled_from(sorted(MATRIX_HEADER)))
        value = draw(st.sampled_from(MATRIX_HEADER[tag]))
        return re.sub(rb"<%s>[^<]*</%s>" % (tag, tag), b"<%s>%s</%s>" % (tag, value, tag), data, count=1)
    return data


@st.composite
def corrupted_xml(draw, data: bytes) -> bytes:
    for _ in range(draw(st.integers(1, 3))):
        data = draw(st.one_of(byte_edit(data), xml_edit(data)))
    return data


HOSTILE_VALUES = st.one_of(
    st.text(max_size=4),
    st.none(),
    st.booleans(),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(-3, 3), max_size=2),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(2**70), 2**70),
    st.sampled_from([-1, 0, 10**30, -(10**30), 2**63, 2**63 - 1, 10**400, "7", "nan", "1e999", "-1", [], {}]),
)


def key_paths(obj) -> list[tuple]:
    """Every key / index path into nested lists and dicts (the empty path is the whole object)."""
    out: list[tuple] = [()]
    items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
    for key, value in items:
        out += [(key, *rest) for rest in key_paths(value)]
    return out


@st.composite
def mutated_tree(draw, obj, max_edits: int = 3):
    """``obj`` (JSON / YAML data) with values replaced by hostile ones, keys deleted, list items added."""
    obj = copy.deepcopy(obj)
    for _ in range(draw(st.integers(1, max_edits))):
        path = draw(st.sampled_from(key_paths(obj)))
        if not path:
            obj = draw(HOSTILE_VALUES | st.builds(lambda o: {"data": o}, st.just(obj)))
            continue
        *parent_path, key = path
        parent = obj
        for k in parent_path:
            parent = parent[k]
        op = draw(st.sampled_from(["set", "delete", "append"]))
        if op == "set":
            parent[key] = draw(HOSTILE_VALUES)
        elif op == "delete":
            del parent[key]
        elif isinstance(parent, list):  # an extra person / view / coordinate
            parent.append(copy.deepcopy(parent[key]) if draw(st.booleans()) else draw(HOSTILE_VALUES))
        else:
            parent[draw(st.text(min_size=1, max_size=6))] = draw(HOSTILE_VALUES)
    return obj


@st.composite
def wrapped_bytes(draw, data: bytes) -> bytes:
    """``data`` unchanged, byte-edited, or nested inside up to 100000 brackets."""
    op = draw(st.sampled_from(["none", "bytes", "nest"]))
    if op == "bytes":
        return draw(byte_edit(data))
    if op == "nest":
        depth = draw(st.sampled_from([1, 50, 5000, 100_000]))
        return b"[" * depth + data + b"]" * depth
    return data


# --------------------------------------------------------------------------------------------
# 1. Calibration XML


@pytest.fixture
def calibrated_copies(tmp_path, wildtrack_root, multiviewx_root) -> dict[str, tuple[Path, Layout]]:
    """Wildtrack (plain-text extrinsics) and MultiviewX (opencv-matrix) calibrations + one annotation."""
    return {
        "wildtrack": (small_copy(wildtrack_root, tmp_path / "wildtrack", WILDTRACK, [0]), WILDTRACK),
        "multiviewx": (small_copy(multiviewx_root, tmp_path / "multiviewx", MULTIVIEWX, [1]), MULTIVIEWX),
    }


@hostile(60)
@given(data=st.data())
def test_corrupted_calibration_xml_is_reported_with_its_file(calibrated_copies, data):
    root, layout = calibrated_copies[data.draw(st.sampled_from(sorted(calibrated_copies)), label="dataset")]
    target = data.draw(st.sampled_from(calibration_files(root, layout)), label="file")
    original = target.read_bytes()
    target.write_bytes(data.draw(corrupted_xml(original), label="content"))
    try:
        index = succeeds_or_names(target, lambda: load_index(root, layout))
    finally:
        target.write_bytes(original)
    if index is not None:  # a harmless corruption: the cameras must still be usable
        for cam in index.cameras:
            assert np.isfinite(cam.K).all() and np.isfinite(cam.R).all() and np.isfinite(cam.t).all(), cam
            assert cam.K[0, 0] > 0 and cam.K[1, 1] > 0 and cam.K[2, 2] == pytest.approx(1.0)
            np.testing.assert_allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-6)


@pytest.mark.parametrize("value", ["1e200", "-1e308"])
def test_overflowing_rotation_vector_is_reported(calibrated_copies, value):
    """A finite but huge rvec makes Rodrigues return NaN: rare for the random search, so pinned here."""
    root, layout = calibrated_copies["wildtrack"]
    target = root / "calibrations" / "extrinsic" / "extr_CVLab2.xml"
    target.write_text(target.read_text().replace("0.6167870163917542", value))
    with pytest.raises(DatasetError, match="rvec") as info:
        load_index(root, layout)
    assert info.value.path == target


@pytest.mark.parametrize(
    "header",
    [
        "<rows>3</rows><cols>-3</cols>",
        "<rows>3</rows><rows>-3</rows><cols>3</cols>",
        "<rows>3.0</rows><cols>3</cols>",
        "<rows>1</rows><cols>3</cols>",
    ],
)
def test_opencv_matrix_header_is_checked_before_opencv_reads_it(calibrated_copies, header):
    """OpenCV corrupts its heap on negative dimensions (the process aborts): pinned, found by the search above."""
    root, layout = calibrated_copies["multiviewx"]
    target = root / "calibrations" / "intrinsic" / "intr_Camera4.xml"
    text = target.read_text()
    target.write_text(text.replace("<rows>3</rows>\n  <cols>3</cols>", header, 1))
    assert target.read_text() != text
    with pytest.raises(DatasetError, match="camera_matrix") as info:
        load_index(root, layout)
    assert info.value.path == target


# --------------------------------------------------------------------------------------------
# 2. Annotation JSON


@pytest.fixture
def annotated_copy(tmp_path, wildtrack_root) -> Path:
    return small_copy(wildtrack_root, tmp_path / "wildtrack", WILDTRACK, [0, 5])


@hostile(60)
@given(data=st.data())
def test_corrupted_annotation_json_is_reported_with_its_file(annotated_copy, data):
    target = data.draw(st.sampled_from(sorted((annotated_copy / "annotations_positions").iterdir())), label="file")
    original = target.read_bytes()
    people = data.draw(mutated_tree(json.loads(original)), label="people")
    target.write_bytes(data.draw(wrapped_bytes(json.dumps(people).encode()), label="content"))
    try:
        report = succeeds_or_names(target, lambda: check_dataset(annotated_copy, WILDTRACK))
    finally:
        target.write_bytes(original)
    if report is not None:
        assert report.frames == 2 and all(c.people >= 0 for c in report.cameras)


def test_unmutated_annotations_pass(annotated_copy):
    """The property above is not vacuous: the untouched copy checks clean."""
    report = check_dataset(annotated_copy, WILDTRACK)
    assert report.frames == 2 and report.people > 0


# --------------------------------------------------------------------------------------------
# 3. dataset.yaml


YAML_FRAGMENTS = st.sampled_from(
    [
        "2001-13-45",
        "2001-02-29",
        ".inf",
        "-.inf",
        ".nan",
        "~",
        "!!int abc",
        "!!float x",
        "!!binary '***'",
        "0o99",
        "*undefined",
        "&a [*a]",
        "!!python/object:os.system x",
        "{a: 1",
        "[1, 2",
        "'unterminated",
        "\t1",
        "yes",
        "1e999",
        "[0, 0]",
        "[-1080, 1920]",
        "[[1, 2]]",
        "{x: 1}",
        "!!set {a, b}",
        "? [1]\n: 2",
        "!!bool x",
        "!!int",
        "!!timestamp x",
    ]
) | st.text(max_size=6)


@st.composite
def yaml_line_edit(draw, text: str) -> str:
    """Replace one ``key: value`` value by a raw YAML fragment, or indent a line with a tab."""
    lines = text.splitlines()
    n = draw(st.integers(0, len(lines) - 1))
    if draw(st.booleans()) and ":" in lines[n]:
        key = lines[n].split(":", 1)[0]
        lines[n] = f"{key}: {draw(YAML_FRAGMENTS)}"
    else:
        lines[n] = "\t" + lines[n]
    return "\n".join(lines)


YAML_DOCUMENTS = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
    max_leaves=8,
).map(yaml.safe_dump)


@hostile(40)
@given(data=st.data())
def test_corrupted_dataset_yaml_is_reported_with_its_file(tmp_path, data):
    target = tmp_path / "dataset.yaml"
    WILDTRACK.to_yaml(target)
    valid = yaml.safe_load(target.read_text())
    op = data.draw(st.sampled_from(["tree", "line", "bytes", "random"]), label="op")
    if op == "tree":
        content = yaml.safe_dump(data.draw(mutated_tree(valid), label="spec")).encode()
    elif op == "line":
        content = data.draw(yaml_line_edit(yaml.safe_dump(valid, sort_keys=False)), label="text").encode()
    elif op == "bytes":
        content = data.draw(byte_edit(target.read_bytes()) | wrapped_bytes(target.read_bytes()), label="bytes")
    else:
        content = data.draw(YAML_DOCUMENTS.map(str.encode) | st.binary(max_size=64) | st.text(max_size=40).map(str.encode))
    target.write_bytes(content)
    layout = succeeds_or_names(target, lambda: resolve_layout(tmp_path, "generic"))
    if layout is not None:  # everything later code divides by or indexes with is usable
        assert layout.num_views >= 1 and len(layout.image_dirs) == layout.num_views
        assert layout.grid.nx >= 1 and layout.grid.ny >= 1 and layout.grid.cell > 0
        assert all(isinstance(s, int) and s > 0 for s in layout.calibration_size), layout.calibration_size
        assert layout.unit in ("m", "cm", "mm") and layout.depth_sign in (None, 1, -1)
        assert np.isfinite([*layout.grid.origin, layout.grid.cell]).all()
        assert int(Path(layout.annotation_name(7)).stem) == 7 and layout.image_name(7).endswith(layout.image_ext)


# --------------------------------------------------------------------------------------------
# 4. Image and mask files


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MAGIC = [
    PNG_SIGNATURE,
    b"\xff\xd8\xff\xe0",
    b"BM",
    b"GIF89a",
    b"II*\x00",
    b"MM\x00*",
    b"P5\n",
    b"P6\n",
    b"RIFF\x00\x00\x00\x00WEBPVP8 ",
    b"\x00\x00\x01\x00",
    b"8BPS",
    b"DDS ",
    b"\x00\x00\x00\x0cjP  ",
]


def png_chunk(kind: bytes, payload: bytes) -> bytes:
    return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))


@st.composite
def crafted_png(draw) -> bytes:
    """A PNG with valid chunk structure (correct CRCs) but hostile dimensions, pixel format or data."""
    side = st.sampled_from([0, 1, 6, 8, 54, 96, 1080, 1920, 2**31 - 1, 2**32 - 1])
    ihdr = struct.pack(
        ">IIBBBBB",
        draw(side),
        draw(side),
        draw(st.sampled_from([0, 1, 3, 8, 16])),
        draw(st.sampled_from([0, 2, 3, 4, 5, 6])),
        draw(st.integers(0, 1)),
        draw(st.integers(0, 1)),
        draw(st.integers(0, 2)),
    )
    body = draw(st.binary(max_size=64))
    idat = zlib.compress(body) if draw(st.booleans()) else body
    return PNG_SIGNATURE + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", idat) + png_chunk(b"IEND", b"")


@st.composite
def encoded_image(draw, aspect_of: tuple[int, int] | None) -> bytes:
    """A valid PNG / JPEG / BMP of random size, with an aspect ratio far from ``aspect_of`` (H, W) if given."""
    h, w = draw(st.tuples(st.integers(1, 48), st.integers(1, 48)))
    if aspect_of is not None and abs((w / h) / (aspect_of[1] / aspect_of[0]) - 1) < 0.05:
        w += w // 2 + 1  # >= 1.5x wider: certainly another aspect ratio
    channels = draw(st.sampled_from([1, 3]))
    pixels = np.random.default_rng(draw(st.integers(0, 99))).integers(0, 256, (h, w, channels), dtype=np.uint8)
    ok, buf = cv2.imencode(draw(st.sampled_from([".png", ".jpg", ".bmp"])), pixels)
    assert ok
    return buf.tobytes()


@st.composite
def corrupted_image(draw, data: bytes, aspect_of: tuple[int, int] | None) -> bytes:
    op = draw(st.sampled_from(["bytes", "truncate", "random", "magic", "header", "png", "other"]))
    if op == "bytes":
        return draw(byte_edit(data))
    if op == "truncate":
        return data[: draw(st.integers(0, min(len(data), 4096)) | st.integers(0, len(data)))]
    if op == "random":
        return draw(st.binary(max_size=256))
    if op == "magic":
        return draw(st.sampled_from(MAGIC)) + draw(st.binary(max_size=256))
    if op == "header":  # overwrite a few bytes inside the header
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 4))):
            out[draw(st.integers(0, min(len(out), 1024) - 1))] = draw(st.integers(0, 255))
        return bytes(out)
    if op == "png":
        return draw(crafted_png())
    return draw(encoded_image(aspect_of))


@pytest.fixture
def imaged_copy(tmp_path, multiviewx_root) -> Path:
    """MultiviewX calibrations, annotations 1..3 and the real 1920x1080 JPEG frames 1..3 of all 6 cameras."""
    return small_copy(multiviewx_root, tmp_path / "multiviewx", MULTIVIEWX, [1, 2, 3], [1, 2, 3])


@hostile(30)
@given(data=st.data())
def test_corrupted_image_is_reported_with_its_file(imaged_copy, data):
    images = sorted((imaged_copy / "Image_subsets").glob("C*/*.jpg"))
    target = data.draw(st.sampled_from(images), label="file")
    original = target.read_bytes()
    target.write_bytes(data.draw(corrupted_image(original, MULTIVIEWX.calibration_size), label="content"))
    first = imaged_copy / "Image_subsets" / "C1" / "0001.jpg"  # sets the dataset's image size
    try:
        report = check_dataset(imaged_copy, MULTIVIEWX)
    except DatasetError as exc:
        if exc.path != target:  # an image of the right aspect ratio but another size, checked first,
            # is reported at the next image: the message then gives both sizes
            assert target == first and "differs from the dataset's" in exc.problem, exc
        else:
            assert target.name in str(exc) and "\n" not in str(exc)
        event("DatasetError")
        report = None
    finally:
        target.write_bytes(original)
    if report is not None:
        event("harmless")
        assert report.images_checked == len(images) == 18


def test_unmodified_images_pass(imaged_copy):
    report = check_dataset(imaged_copy, MULTIVIEWX)
    assert report.images_checked == 18 and report.index.image_size == (1080, 1920)


MASK_SIZE = (6, 8)


def mask_variant(kind: str) -> bytes:
    """A well-formed PNG that is not an 8-bit single-channel 6 x 8 mask."""
    pixels = {"rgb": np.zeros((*MASK_SIZE, 3), np.uint8), "16bit": np.zeros(MASK_SIZE, np.uint16), "size": np.zeros((8, 6), np.uint8)}
    return cv2.imencode(".png", pixels[kind])[1].tobytes()


@hostile(30)
@given(data=st.data())
def test_corrupted_mask_is_reported_with_its_file(tmp_path, data):
    target = tmp_path / "silhouettes" / "boxes" / "C1" / "0001.png"
    mask = np.random.default_rng(0).integers(0, 2, MASK_SIZE, dtype=np.uint8) * 255
    write_mask_atomic(target, mask)
    variant = st.sampled_from(["rgb", "16bit", "size"]).map(mask_variant)
    target.write_bytes(data.draw(corrupted_image(target.read_bytes(), None) | variant, label="content"))
    out = succeeds_or_names(target, lambda: read_mask(target, MASK_SIZE))
    if out is not None:
        assert out.shape == MASK_SIZE and out.dtype == np.float32 and ((out >= 0) & (out <= 1)).all()


def test_mask_with_a_broken_png_chunk_is_reported_with_its_file(tmp_path):
    """A PNG whose compressed data runs past its IDAT chunk into bytes that are no chunk: PIL
    raises SyntaxError (not OSError) while decoding. Found by the suite above on a fresh clone."""
    target = tmp_path / "silhouettes" / "boxes" / "C1" / "0001.png"
    target.parent.mkdir(parents=True)
    target.write_bytes(
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x08\x00\x00\x00\x06\x08\x00\x00\x00\x00\xdbn\x80'\x00\x00\x00\x11IDAT"
        b"\x08\x1d\r\xc1\x01\x01\x00\x00\x08\xc3 \xd6?\xf4\x152\xafe^\x1a-\xb2,baa\x99\x03\x1e\xb6\x0b\x04\xc6u> \x00\x00\x00\x00IEND\xaeB`\x82"
    )
    with pytest.raises(DatasetError, match="not a readable mask image") as exc:
        read_mask(target, MASK_SIZE)
    assert exc.value.path == target


# --------------------------------------------------------------------------------------------
# 5. Reference result files


TOKENS = st.one_of(
    st.integers(-(10**6), 10**6).map(str),
    st.floats().map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e999", "9" * 400, "1_000", "0x10", "\u0661\u0662", "1.5", "abc", "1e308", "-0", "+3"]),
    st.text(max_size=4),
)
RESULT_TEXT = st.lists(st.lists(TOKENS, max_size=4).map(" ".join), max_size=6).map("\n".join) | st.text(max_size=60)


@hostile(40)
@given(content=RESULT_TEXT.map(str.encode) | st.binary(max_size=64))
def test_corrupted_reference_file_is_reported_with_its_file(tmp_path, content):
    target = tmp_path / "test.txt"
    target.write_bytes(content)
    result = succeeds_or_names(target, lambda: read_reference(target))
    if result is not None:  # every non-blank line is one finite detection
        lines = content.decode("utf-8").splitlines()
        assert sum(len(xy) for xy in result.values()) == sum(1 for line in lines if line.split())
        for frame, xy in result.items():
            assert isinstance(frame, int) and xy.ndim == 2 and xy.shape[1] == 2 and np.isfinite(xy).all()


# --------------------------------------------------------------------------------------------
# 6. Checkpoint files


@pytest.fixture(scope="module")
def checkpoint_file(tmp_path_factory) -> Path:
    """A real checkpoint of a tiny PVH model, written by a Lightning Trainer (zip + pickle + tensors)."""
    import lightning as L

    module = module_for(["occupancy=pvh", "fusion=mult_concat"])
    trainer = L.Trainer(logger=False, enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False)
    trainer.strategy.connect(module)
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    trainer.save_checkpoint(path)
    return path


def corrupt_bytes(data: bytes, draw) -> bytes:
    """One of: truncation, byte flips in the pickle (start) / central directory (end) / anywhere,
    a zeroed block, inserted junk, random bytes."""
    kind = draw(st.sampled_from(["truncate", "flip_head", "flip_tail", "flip_any", "zero_block", "insert", "random"]))
    event(kind)
    n = len(data)
    if kind == "truncate":
        return data[: draw(st.integers(0, n - 1))]
    if kind == "random":
        return draw(st.binary(max_size=4096))
    if kind == "insert":
        at = draw(st.integers(0, n))
        return data[:at] + draw(st.binary(min_size=1, max_size=64)) + data[at:]
    out = bytearray(data)
    if kind == "zero_block":
        at, size = draw(st.integers(0, n - 1)), draw(st.integers(1, 4096))
        out[at : at + size] = bytes(len(out[at : at + size]))
        return bytes(out)
    lo, hi = {"flip_head": (0, min(n, 8192)), "flip_tail": (max(0, n - 4096), n), "flip_any": (0, n)}[kind]
    for at in draw(st.lists(st.integers(lo, hi - 1), min_size=1, max_size=8)):
        out[at] ^= draw(st.integers(1, 255))
    return bytes(out)


@hostile(40)
@given(data=st.data())
def test_corrupted_checkpoint_is_reported_with_its_file(tmp_path, checkpoint_file, data):
    from pvhdet.commands.build import load_checkpoint
    from pvhdet.errors import CheckpointError
    from pvhdet.lit.module import DetectorLitModule

    target = tmp_path / "model.ckpt"
    target.write_bytes(corrupt_bytes(checkpoint_file.read_bytes(), data.draw))
    try:
        module = load_checkpoint(target)
    except CheckpointError as exc:
        assert exc.path.resolve() == target.resolve() and target.name in str(exc)
        assert "\n" not in str(exc), f"the CLI prints errors as one line: {str(exc)!r}"
        event("CheckpointError")
        return
    event("harmless")  # e.g. a flipped byte inside a weight tensor: loads, with other weights
    assert isinstance(module, DetectorLitModule) and module.bev_grid == TINY_BEV


def test_unmodified_checkpoint_loads_with_its_weights(checkpoint_file):
    from pvhdet.commands.build import load_checkpoint

    module = load_checkpoint(checkpoint_file)
    saved = torch.load(checkpoint_file, map_location="cpu", weights_only=False)["state_dict"]
    assert all(torch.equal(module.state_dict()[k], v) for k, v in saved.items())


# --------------------------------------------------------------------------------------------
# 7. The CLI: one line on stderr naming the file, exit 2


def drop_xml_declaration(path: Path) -> None:  # ElementTree accepts it, OpenCV then tries YAML
    path.write_text(path.read_text().replace('<?xml version="1.0"?>\n', ""))


def huge_position_id(path: Path) -> None:
    people = json.loads(path.read_text())
    people[0]["positionID"] = 10**30
    path.write_text(json.dumps(people))


def deep_nesting(path: Path) -> None:
    path.write_text("[" * 100_000 + path.read_text() + "]" * 100_000)


def tab_indented_yaml(path: Path) -> None:  # YAML's own messages span several lines
    WILDTRACK.to_yaml(path)
    path.write_text(path.read_text().replace("  cell:", "\tcell:"))


@pytest.mark.parametrize(
    ("data", "name", "corrupt"),
    [
        ("wildtrack", "calibrations/intrinsic_zero/intr_IDIAP1.xml", drop_xml_declaration),
        ("wildtrack", "annotations_positions/00000000.json", huge_position_id),
        ("wildtrack", "annotations_positions/00000000.json", deep_nesting),
        ("generic", "dataset.yaml", tab_indented_yaml),
    ],
    ids=["xml-without-declaration", "positionID-1e30", "json-nested-1e5-deep", "yaml-with-tab"],
)
def test_data_check_cli_reports_corrupted_file_in_one_line(tmp_path, wildtrack_root, data, name, corrupt):
    root = small_copy(wildtrack_root, tmp_path / "w", WILDTRACK, [0])
    corrupt(root / name)
    proc = run_cli(["data-check", f"data={data}", f"data.root={root}", f"hydra.run.dir={tmp_path / 'run'}"], check=False)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr[-3000:]
    assert len(lines) == 1 and Path(name).name in lines[0] and "Traceback" not in proc.stderr, proc.stderr[-3000:]


# --------------------------------------------------------------------------------------------
# 8. Degenerate predictions and splits: sensible results, and a warning that says so


def test_non_finite_heatmap_gives_no_detections_there_and_is_reported(caplog):
    module = module_for(["occupancy=pvh", "fusion=mult_concat"])
    center = torch.full((3, 1, 20, 20), -9.0)
    center[0, 0, 5, 6] = 4.0  # a clean frame with one peak
    center[1, 0, 2, 2], center[1, 0, 10, 10] = float("nan"), 4.0  # a NaN cell next to a real peak
    center[2] = float("nan")  # everything NaN (a diverged model)
    offset = torch.full((3, 2, 20, 20), 0.5)
    offset[1, :, 10, 10] = float("nan")
    with caplog.at_level("WARNING", logger="pvhdet.lit.module"):
        dets = module.detections({"center": center, "offset": offset}, torch.tensor([7, 8, 9]))
    assert [len(d["xy"]) for d in dets] == [1, 1, 0]
    assert torch.isfinite(dets[1]["xy"]).all()  # the NaN offset falls back to the cell centre
    torch.testing.assert_close(dets[1]["xy"], torch.tensor([[-2.0 + 10.5 * 0.2, -2.0 + 10.5 * 0.2]], dtype=torch.float64))
    assert "frame(s) [8, 9]" in caplog.text and "non-finite" in caplog.text


def test_a_split_without_people_is_reported(caplog):
    from pvhdet.lit.module import warn_if_undefined
    from pvhdet.metrics import MODA

    metric = MODA()
    metric.update([torch.tensor([[1.0, 2.0]]), torch.zeros(0, 2)], [torch.zeros(0, 2), torch.zeros(0, 2)], torch.tensor([0, 1]))
    scores = {k: float(v) for k, v in metric.compute().items()}
    assert np.isnan(scores["moda"]) and np.isnan(scores["recall"]) and scores["fp"] == 1
    with caplog.at_level("WARNING", logger="pvhdet.lit.module"):
        warn_if_undefined(scores, "test")
    assert "no annotated people" in caplog.text


def test_people_outside_the_grid_are_counted_and_reported(tmp_path, caplog):
    """A BEV cell that does not divide the 12 m ring area leaves a strip of it off the BEV grid."""
    from pvhdet.data.datamodule import MultiviewDataModule

    def setup(bev_cell: float) -> MultiviewDataModule:
        dm = MultiviewDataModule(
            root=str(tmp_path / "ring"),
            format="generic",
            num_views=3,
            input_size=(64, 112),
            bev_cell=bev_cell,
            synth=SyntheticDataset("ring", frames=10, image_scale=0.1, ring_cameras=3, workers=1, progress=False),
        )
        dm.prepare_data()
        caplog.clear()
        with caplog.at_level("WARNING", logger="pvhdet.data.datamodule"):
            dm.load()
        return dm

    dm = setup(0.4)  # 30 cells: the whole area
    assert "outside the BEV grid" not in caplog.text
    people = np.concatenate([dm.index.annotation(f).xy for f in dm.index.frames])
    dm = setup(4.8)  # 12 / 4.8 = 2.5 -> 2 cells: the grid ends at 9.6 m
    assert dm.bev_grid.extent == (0.0, 9.6, 0.0, 9.6)
    expected = int(((people[:, 0] >= 9.6) | (people[:, 1] >= 9.6)).sum())
    assert 0 < expected < len(people)
    assert f"{expected} of {len(people)} annotated people lie outside the BEV grid" in caplog.text
    dm.serve(module_for(["occupancy=none", "fusion=none"]).net)
    dm.setup("fit")
    sample = dm.datasets["train"][0]
    assert dm.bev_grid.contains(sample["world_xy"][sample["world_mask"]].numpy()).all()
