"""The online background subtractor against real rendered data and real OpenCV.

The sequences are the synthetic ring rig (4 cameras, 12 frames, walkers with soft cast
shadows) rendered at image scale 0.25 (320 x 180) and, for the scaling test, 0.5 (640 x 360).
IoU is pooled per camera (summed intersections over summed unions of its frames), then
averaged over the cameras.
"""

from __future__ import annotations

import shutil
from dataclasses import replace

import cv2
import numpy as np
import pytest

from pvhdet.data.formats import DatasetIndex, load_index, resolve_layout
from pvhdet.data.masks import silhouette_path
from pvhdet.silhouettes.background import OnlineBackgroundSubtractor, background_masks, divided, estimate_plate, gradient_magnitude
from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, load_rig, synthesize

RING = dict(frames=12, seed=0, workers=1, progress=False)


def render(out, image_scale: float) -> DatasetIndex:
    root = synthesize("ring", out, image_scale=image_scale, **RING)
    return load_index(root, resolve_layout(root, "generic"))


@pytest.fixture(scope="module")
def ring(tmp_path_factory) -> DatasetIndex:
    return render(tmp_path_factory.mktemp("ring") / "ds", 0.25)


def videos(index: DatasetIndex) -> list[list[np.ndarray]]:
    """Per camera, its uint8 BGR frames in frame order."""
    return [[cv2.imread(str(index.image_paths[f][v])) for f in index.frames] for v in range(index.layout.num_views)]


def online(index: DatasetIndex, warm_up: bool = False, **options) -> dict[tuple[int, int], np.ndarray]:
    """{(view, frame): mask} from feeding each camera's frames one by one to a fresh subtractor
    (first warmed up on all of them with ``warm_up``)."""
    masks = {}
    for view, video in enumerate(videos(index)):
        subtractor = OnlineBackgroundSubtractor(**options)
        if warm_up:
            subtractor.warm_up(video)
        for frame, image in zip(index.frames, video):
            masks[(view, frame)] = subtractor.apply(image)
    return masks


def pooled_iou(index: DatasetIndex, masks: dict[tuple[int, int], np.ndarray]) -> float:
    per_camera = []
    for view in range(index.layout.num_views):
        inter = union = 0
        for frame in index.frames:
            path = silhouette_path(index.root, index.layout, "rendered", view, frame)
            truth = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE) > 127
            pred = masks[(view, frame)] > 127
            inter, union = inter + (pred & truth).sum(), union + (pred | truth).sum()
        per_camera.append(inter / union)
    return float(np.mean(per_camera))


def test_online_masks_beat_plain_mog2(ring):
    ours = pooled_iou(ring, online(ring))
    plain = {}  # OpenCV's MOG2 with its defaults, online, shadows (127) dropped
    for view, video in enumerate(videos(ring)):
        mog2 = cv2.createBackgroundSubtractorMOG2()
        for frame, image in zip(ring.frames, video):
            plain[(view, frame)] = np.where(mog2.apply(image) == 255, np.uint8(255), np.uint8(0))
    baseline = pooled_iou(ring, plain)
    print(f"\nring rig, 12 frames: pooled IoU online {ours:.3f}, plain MOG2 {baseline:.3f}")
    assert ours >= 0.45  # measured 0.546
    assert baseline < 0.35  # measured 0.228: the floor is not reached by subtraction as such


@pytest.mark.parametrize("warmup_frames", [12, 0])  # 12: all of the ring's frames
def test_source_is_the_subtractor_fed_frame_by_frame_and_resumes(ring, warmup_frames):
    expected = online(ring, warm_up=warmup_frames > 0)
    todo = list(expected)
    assert {(v, f): m for v, f, m in background_masks(ring, todo, warmup_frames=warmup_frames)}.keys() == expected.keys()
    for view, frame, mask in background_masks(ring, todo, warmup_frames=warmup_frames):
        assert mask.dtype == np.uint8 and set(np.unique(mask)) <= {0, 255}
        assert np.array_equal(mask, expected[(view, frame)])
    late = [(1, f) for f in ring.frames[6:]]  # a resumed run asks for the missing masks only
    for view, frame, mask in background_masks(ring, late, warmup_frames=warmup_frames):
        assert np.array_equal(mask, expected[(view, frame)])


def test_warm_up_beats_starting_from_the_first_frame(ring):
    """On real renders the warm-up (a look-ahead over the sequence) segments the people that the
    first frame would make background."""
    warmed, plain = pooled_iou(ring, online(ring, warm_up=True)), pooled_iou(ring, online(ring))
    first = replace(ring, frames=ring.frames[:1])
    print(f"\nring rig, 12 frames: pooled IoU {warmed:.3f} warmed up, {plain:.3f} from the first frame")
    assert warmed > plain + 0.05
    assert pooled_iou(first, online(ring, warm_up=True)) > 0.4  # without a warm-up the first mask is empty


def test_bad_warm_up_requests_are_refused(ring):
    frames = videos(ring)[0]
    with pytest.raises(ValueError, match="warmup_frames must be >= 0"):
        next(background_masks(ring, [(0, ring.frames[0])], warmup_frames=-1))
    started = OnlineBackgroundSubtractor()
    started.apply(frames[0])
    with pytest.raises(ValueError, match="before the first frame"):
        started.warm_up(frames)
    with pytest.raises(ValueError, match="one size"):
        estimate_plate([frames[0], frames[1][:-2]])
    with pytest.raises(ValueError, match="at least one frame"):
        estimate_plate([])


def test_a_frame_mask_does_not_depend_on_later_frames(ring, tmp_path):
    root = tmp_path / "changed"
    shutil.copytree(ring.root, root)
    changed = load_index(root, ring.layout)
    cut = ring.frames[6]
    for frame in ring.frames:
        if frame >= cut:  # later frames: a different sequence (mirrored, darker)
            for path in changed.image_paths[frame]:
                cv2.imwrite(str(path), (cv2.imread(str(path))[:, ::-1] * 0.5).astype(np.uint8))
    todo = [(v, f) for v in range(ring.layout.num_views) for f in ring.frames]
    original = {(v, f): m for v, f, m in background_masks(ring, todo, warmup_frames=0)}  # truly online
    altered = {(v, f): m for v, f, m in background_masks(changed, todo, warmup_frames=0)}
    same = {key: np.array_equal(original[key], altered[key]) for key in todo}
    assert all(same[key] for key in todo if key[1] < cut)
    assert not any(same[key] for key in todo if key[1] >= cut)  # the change does reach the later masks


def textured_background(rng: np.random.Generator, size=(180, 320)) -> np.ndarray:
    """Smooth colour blobs (60..200) plus fine texture, float32 H x W x 3."""
    coarse = cv2.resize(rng.uniform(60, 200, (6, 10, 3)).astype(np.float32), size[::-1], interpolation=cv2.INTER_CUBIC)
    return coarse + rng.normal(0, 6, (*size, 3)).astype(np.float32)


def test_exposure_division_and_edge_strength_are_the_plain_full_image_computations():
    """The table lookup and the edge strength at chosen pixels are bit-identical to dividing the
    whole image and to the largest channel of the whole image's |Sobel x| + |Sobel y|."""
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, (40, 60, 3), dtype=np.uint8)
    gain = np.array([1.07, 0.93, 1.0], np.float32)
    frame = divided(image, gain)
    assert frame.dtype == np.float32 and np.array_equal(frame, image.astype(np.float32) / gain)
    dx, dy = (cv2.Sobel(frame, cv2.CV_32F, *order, ksize=3) for order in ((1, 0), (0, 1)))
    full = (np.abs(dx) + np.abs(dy)).max(axis=2).ravel()
    at = np.array([0, 59, 61, 1234, 40 * 60 - 1])  # corners, an edge, the inside
    assert np.array_equal(gradient_magnitude(frame, at), full[at])


def test_a_scene_the_background_explains_everywhere_gives_empty_masks():
    background = textured_background(np.random.default_rng(4)).astype(np.uint8)
    subtractor = OnlineBackgroundSubtractor()
    masks = [subtractor.apply(background) for _ in range(3)]
    assert not any(mask.any() for mask in masks)
    assert np.array_equal(subtractor.background, background.astype(np.float32))


@pytest.mark.parametrize("shadow_chroma", [0.02, 0.0])  # 0.0: no pixel passes as a shadow
def test_shadow_is_background_object_is_not(shadow_chroma):
    rng = np.random.default_rng(0)
    background = textured_background(rng)
    subtractor = OnlineBackgroundSubtractor(shadow_chroma=shadow_chroma)
    for _ in range(5):
        subtractor.apply(np.clip(background + rng.normal(0, 1.5, background.shape), 0, 255).astype(np.uint8))
    frame = background.copy()
    shadow = np.zeros(frame.shape[:2], bool)
    shadow[100:160, 20:140] = True
    frame[shadow] *= 0.6  # same chromaticity, 60 % of the light
    person = np.zeros(frame.shape[:2], np.uint8)
    cv2.ellipse(person, (240, 90), (18, 55), 0, 0, 360, 1, -1)
    frame[person > 0] = (40, 40, 220)  # red, unlike the background
    mask = subtractor.apply(np.clip(frame + rng.normal(0, 1.5, frame.shape), 0, 255).astype(np.uint8)) > 0
    assert mask[person > 0].mean() > 0.95
    if shadow_chroma > 0:
        assert mask[shadow].mean() < 0.02
        assert mask[~shadow & (person == 0)].mean() < 0.01
    else:
        assert mask[shadow].mean() > 0.9  # the test can tell: without the shadow test it is foreground


def test_same_scene_at_two_sizes_gives_the_same_masks(ring, tmp_path):
    large = render(tmp_path / "large", 0.5)
    assert large.image_size == (2 * ring.image_size[0], 2 * ring.image_size[1])

    def agreement(small_masks, large_masks) -> float:
        inter = union = 0
        for key, small in small_masks.items():
            shrunk = cv2.resize(large_masks[key], small.shape[::-1], interpolation=cv2.INTER_AREA) > 127
            inter, union = inter + (shrunk & (small > 127)).sum(), union + (shrunk | (small > 127)).sum()
        return inter / union

    small = online(ring)
    scaled = agreement(small, online(large))
    unscaled = agreement(small, online(large, close_px=14, band_px=6, protect_px=10))  # large run, small run's pixel sizes
    print(f"\nmasks at 320x180 vs 640x360 resized: IoU {scaled:.3f} with scaled pixel sizes, {unscaled:.3f} without")
    assert scaled > 0.8  # measured 0.832 (the rendered masks themselves agree to 0.951)
    assert scaled > unscaled + 0.04  # measured 0.750


def test_an_empty_scene_plate_segments_the_people_of_the_first_frames(ring):
    """Started from an image of the empty scene (here the simulator's static layer of each
    camera, the scene without people), the subtractor segments the people present from the first
    frame, which it otherwise takes for background."""
    scene = build_scene(load_rig("ring", 4), len(ring.frames), RING["seed"], None, ground_texel(0.25))
    plates = [static.image for static in FrameRenderer(scene, ring.image_size).statics]
    started = {}
    for view, video in enumerate(videos(ring)):
        subtractor = OnlineBackgroundSubtractor()
        subtractor.apply(plates[view])
        for frame, image in zip(ring.frames, video):
            started[(view, frame)] = subtractor.apply(image)
    plain = online(ring)
    first = ring.frames[:1]
    with_plate, without = pooled_iou(ring, started), pooled_iou(ring, plain)
    first_with = pooled_iou(replace(ring, frames=first), started)
    print(f"\nring rig, 12 frames: pooled IoU {with_plate:.3f} from the empty-scene plate, {without:.3f} without; first frame {first_with:.3f}")
    assert first_with > 0.5  # without a plate the first frame's mask is empty (IoU 0)
    assert with_plate > without + 0.05


def moving_square_video(rng: np.random.Generator, frames: int = 10) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """A static textured scene under a changing exposure with a 40 x 40 square (BGR 40, 40, 220)
    that is there from frame 0 and moves 25 pixels right per frame: the uint8 frames and the
    square's bool masks."""
    background = textured_background(rng)
    images, truths = [], []
    for f in range(frames):
        frame = background * (1.0 + 0.06 * np.sin(f))  # the exposure changes by up to 6 %
        truth = np.zeros(frame.shape[:2], bool)
        truth[70:110, 20 + 25 * f : 60 + 25 * f] = True
        frame[truth] = (40, 40, 220)
        images.append(np.clip(frame + rng.normal(0, 1.5, frame.shape), 0, 255).astype(np.uint8))
        truths.append(truth)
    return images, truths


def test_warm_up_finds_an_object_present_from_the_first_frame():
    """Without a look-ahead the square of frame 0 is background (its mask is empty) and leaves a
    ghost; warmed up on the sequence, the subtractor finds it from frame 0 and nothing else."""
    images, truths = moving_square_video(np.random.default_rng(1))
    warmed, plain = OnlineBackgroundSubtractor(), OnlineBackgroundSubtractor()
    warmed.warm_up(images)
    for f, (image, truth) in enumerate(zip(images, truths)):
        mask, without = warmed.apply(image) > 0, plain.apply(image) > 0
        iou = (mask & truth).sum() / (mask | truth).sum()
        assert iou > 0.9, f"frame {f}: IoU {iou:.3f}"
        if f == 0:
            assert not without.any()


def test_the_plate_is_the_most_seen_colour_not_the_median():
    """Per pixel of a region the background is seen in 4 of 10 frames, two dark objects (levels
    20 and 45) in 3 each: the median there is an object's, the plate is the background, at the
    frames' common exposure (the frames' gains vary by up to 8 %)."""
    rng = np.random.default_rng(2)
    background = textured_background(rng, (60, 80))
    gains = 1.0 + 0.08 * np.sin(np.arange(10))
    frames = []
    for f, gain in enumerate(gains):
        frame = background.copy()
        frame[:, 50:] = {1: 20.0, 2: 45.0}.get(f % 3, frame[:, 50:])  # frames 0, 3, 6, 9 see the background
        frames.append(np.clip(frame * gain + rng.normal(0, 1.5, frame.shape), 0, 255).astype(np.uint8))
    plate = estimate_plate(frames).astype(np.float32)
    median = np.median(np.stack(frames).astype(np.float32) / gains[:, None, None, None], axis=0)
    reference = background * np.median(gains)  # the common exposure: the median frame's
    assert np.abs(plate - reference).max() < 6
    assert np.abs(median[:, 50:] - background[:, 50:]).max(axis=2).mean() > 12  # a median would be wrong
