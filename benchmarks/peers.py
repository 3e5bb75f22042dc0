"""TrackTacular's released model against pvhdet's PVH detector: the forward of each, side by side
in one sitting, on the same inputs (fp32, CPU, ``--threads`` torch threads, torch.inference_mode).

TrackTacular (Teepe et al., WACV 2024) is imported from a checkout the user gives
(``--tracktacular``: the folder that contains ``WorldTrack/``, e.g. a ``git clone
https://github.com/tteepe/TrackTacular``); none of its code is part of pvhdet. Its
``WorldTrack/models/encoder.py`` imports ``timm`` (``freeze_batch_norm_2d``, used by the ResNet-18
encoder) and ``efficientnet_pytorch`` (only its EfficientNet encoders use it, but the import is at
the top of the file): install them apart from this environment and pass the folder as ``--deps``,
e.g. ``pip install --target /tmp/tt/deps --no-deps timm efficientnet_pytorch`` (``--no-deps``
keeps pip from installing a second torch). ``WorldTrack/models/__init__.py`` imports all four of
its models, and Bevformernet needs mmcv's compiled ops, so the script registers
``WorldTrack/models`` as a bare package and imports ``models.segnet`` (with its encoder and
decoder) and ``utils.vox`` only.

TrackTacular is built in its Wildtrack setting (``configs/d_wildtrack.yml`` + ``configs/m_segnet.yml``
+ ``world_track.py``'s defaults): ``Segnet`` (the bilinear-sampling lift), ResNet-18 encoder,
feat2d_dim 128, latent_dim 256, num_classes 1, z_sign 1, ``num_cameras`` 7 (the yml's: the seven
lifted volumes are fused by its Conv3d ``cam_compressor``; ``--tt-num-cameras 0`` gives the
masked mean over views instead, as world_track.py does for 0), resolution Y, Z, X = 120, 4, 360
and bounds [0, 1440, 0, 480, 0, 200], with ``VoxelUtil`` built as world_track.py builds it.
Differences from a training run, none of which changes the work the forward does: random weights
(its encoder and decoder ask torchvision for ImageNet weights, ``ResNet18_Weights.DEFAULT``, a
download; they are built with ``weights=None``), ``device=cpu`` (Segnet's default is cuda), and
``prev_bev=None`` (the first frame; the yml turns the temporal cache off anyway).

Inputs: pvhdet's ``make_inputs("paper")`` (7 views of the real Wildtrack calibrations at 720 x 1280,
the ``final_dim`` TrackTacular's PedestrianDataset resizes to; random images), converted the way
TrackTacular's datasets build them: ``pix_T_cams`` the calibration K (``intrinsic_zero``) scaled
by 720/1080 and 1280/1920 as its ``geom.scale_intrinsics`` does (no half-pixel shift, unlike
pvhdet's), ``cams_T_global`` [R | t] with t in Wildtrack's centimetres, and ``ref_T_global`` the
inverse of Wildtrack's ``worldcoord_from_worldgrid`` (its voxel frame: x, y in 2.5 cm ground-grid
units, swapped, z in cm). Before timing, the fraction of each model's voxels that at least one view,
and that each view, sees is printed (TrackTacular's from the volume its own lift produced in the
warm-up call, pvhdet's from its sampling plan): the two grids cover the same 12 x 36 x 2 m with the
same voxel centres, so the fractions should agree (on Wildtrack every voxel is in some view, so
the per-view fractions are the telling ones).

pvhdet's cases are :func:`pvhdet.perf.cases.case_fn`'s (``forward_pvh``: eager torch, cached plan;
``forward_pvh_openvino`` / ``forward_pvh_onnx``: exported, run by OpenVINO / onnxruntime, needs the
``export`` extra; ``trunk_resnet18``: torchvision's bare ResNet-18 stem and layers 1-3 on the same
seven images, the floor). Every case is built outside the timing, called once to warm up, then
``--repeats`` times, the cases interleaved round-robin (the order rotated each round) so drift hits
all alike. Reports median and min/max seconds per case, TrackTacular / each pvhdet case, and each
case / the bare trunk.

Prints a table and writes ``--out`` (JSON, with the machine). Run:
``python benchmarks/peers.py --tracktacular /path/to/TrackTacular --deps /tmp/tt/deps``
(``--scale cpu``: a quick smoke test at 144 x 256 on a 60 x 180 grid, not the comparison).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import importlib
import json
import os
import statistics
import subprocess
import sys
import time
import types
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
import torchvision
from rich.console import Console
from rich.table import Table

from pvhdet.data.formats import WILDTRACK
from pvhdet.geometry import VoxelGrid
from pvhdet.geometry.camera import resized_T_image
from pvhdet.hardware import describe
from pvhdet.models.plan import build_plan
from pvhdet.perf.cases import case_fn
from pvhdet.perf.inputs import SCALES, make_inputs

RESULTS = Path(__file__).parent / "results" / "peers.json"
PVHDET_CASES = ("forward_pvh", "forward_pvh_openvino", "forward_pvh_onnx", "trunk_resnet18")
TRUNK = "trunk_resnet18"
TT = "tracktacular"
# TrackTacular's Wildtrack setting: configs/d_wildtrack.yml, configs/m_segnet.yml, world_track.py defaults
TT_CONFIG = {
    "model_name": "segnet",
    "encoder_name": "res18",
    "feat2d_dim": 128,
    "latent_dim": 256,
    "num_classes": 1,
    "z_sign": 1,
    "num_cameras": 7,
    "resolution": (120, 4, 360),  # Y, Z, X
    "bounds": (0, 1440, 0, 480, 0, 200),  # xmin, xmax, ymin, ymax, zmin, zmax (voxel frame units)
    "scene_centroid": (0.0, 0.0, 0.0),
}
# WorldTrack/datasets/wildtrack_dataset.py: Wildtrack world (cm) from its 2.5 cm ground grid, x and y swapped
WORLDCOORD_FROM_WORLDGRID = ((0.0, 2.5, -300.0), (2.5, 0.0, -900.0), (0.0, 0.0, 1.0))
TT_FILES = ("models/segnet.py", "models/encoder.py", "models/decoder.py", "utils/basic.py", "utils/geom.py", "utils/vox.py")


def import_tracktacular(checkout: Path, deps: Path | None) -> types.SimpleNamespace:
    """TrackTacular's ``models.segnet``, ``utils.vox`` and ``utils.geom`` from ``checkout/WorldTrack``."""
    root = checkout / "WorldTrack"
    if not (root / "models" / "segnet.py").is_file():
        sys.exit(
            f"--tracktacular {checkout}: {root / 'models' / 'segnet.py'} not found; pass the folder that contains "
            "WorldTrack/ (a clone of https://github.com/tteepe/TrackTacular)"
        )
    if deps is not None:
        sys.path.insert(0, str(deps))
    sys.path.insert(0, str(root))
    package = types.ModuleType("models")  # without models/__init__.py, which imports Bevformernet (mmcv)
    package.__path__ = [str(root / "models")]
    sys.modules["models"] = package
    try:
        segnet, vox, geom = (importlib.import_module(m) for m in ("models.segnet", "utils.vox", "utils.geom"))
    except ModuleNotFoundError as e:
        sys.exit(f"TrackTacular's code needs {e.name!r}: pip install --target <dir> --no-deps timm efficientnet_pytorch, then pass --deps <dir>")
    finally:
        sys.path.remove(str(root))  # its top-level names (datasets, utils, ...) must not shadow anything imported later
    return types.SimpleNamespace(Segnet=segnet.Segnet, VoxelUtil=vox.VoxelUtil, geom=geom)


def checkout_version(checkout: Path) -> dict:
    """The checkout's git commit (when it is a clone) and a hash of the files imported from it."""
    try:
        commit = subprocess.run(["git", "-C", str(checkout), "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = None
    digest = hashlib.sha256()
    for name in TT_FILES:
        digest.update((checkout / "WorldTrack" / name).read_bytes())
    return {"path": str(checkout), "git_commit": commit, "files": list(TT_FILES), "files_sha256": digest.hexdigest()}


@contextlib.contextmanager
def without_pretrained_weights():
    """torchvision's ResNet-18 built with ``weights=None`` whatever is asked (TrackTacular's encoder
    and decoder ask for ``ResNet18_Weights.DEFAULT``, a download): random init, same network."""
    resnet18 = torchvision.models.resnet18
    torchvision.models.resnet18 = lambda *args, weights=None, **kwargs: resnet18(*args, weights=None, **kwargs)
    try:
        yield
    finally:
        torchvision.models.resnet18 = resnet18


def tracktacular_inputs(tt: types.SimpleNamespace, scale: str) -> dict[str, torch.Tensor]:
    """make_inputs(scale) as TrackTacular's PedestrianDataset (test split, no augmentation) builds a batch."""
    x = make_inputs(scale)
    (H, W), (cal_h, cal_w) = x.image, WILDTRACK.calibration_size
    sx, sy = W / cal_w, H / cal_h
    K = torch.tensor(np.linalg.inv(resized_T_image(sx, sy)) @ x.K[0].double().numpy(), dtype=torch.float32)  # calibration K (S,3,3)
    intrinsic = tt.geom.merge_intrinsics(*tt.geom.split_intrinsics(K))  # setup(): S,4,4
    pix_T_cams = tt.geom.scale_intrinsics(intrinsic, sx, sy)  # get_image_data(): the perfect resize
    extrinsic = torch.eye(4).repeat(x.K.shape[1], 1, 1)
    extrinsic[:, :3] = x.cam_T_world[0]
    extrinsic[:, :3, 3] /= WILDTRACK.metres_per_unit  # back to Wildtrack's cm
    m = torch.tensor(WORLDCOORD_FROM_WORLDGRID, dtype=torch.float32)
    worldcoord_from_worldgrid = torch.eye(4)
    worldcoord_from_worldgrid[:2, :2] = m[:2, :2]
    worldcoord_from_worldgrid[:2, 3] = m[:2, 2]
    return {
        "rgb_cams": x.images,  # 1,S,3,H,W in [0, 1] (F.to_tensor's range; Segnet normalises)
        "pix_T_cams": pix_T_cams[None],
        "cams_T_global": extrinsic[None],
        "ref_T_global": torch.inverse(worldcoord_from_worldgrid)[None],
    }


def tracktacular_fn(tt: types.SimpleNamespace, scale: str, nz: int, num_cameras: int, coverage: dict) -> Callable[[], object]:
    """TrackTacular's Segnet forward on the scale's batch; its first call stores the fraction of
    voxels its lift filled from at least one view in ``coverage["tracktacular"]``."""
    grid = WILDTRACK.grid.with_cell(SCALES[scale].bev_cell)  # pvhdet's BEV of the scale (ny x nx)
    Y, Z, X = grid.nx, nz, grid.ny  # TrackTacular's Y runs along Wildtrack's 12 m side (pvhdet's x), X along its 36 m
    if scale == "paper":
        assert TT_CONFIG["resolution"] == (Y, Z, X), (Y, Z, X)
    with without_pretrained_weights():
        model = tt.Segnet(
            Y,
            Z,
            X,
            latent_dim=TT_CONFIG["latent_dim"],
            feat2d_dim=TT_CONFIG["feat2d_dim"],
            num_classes=TT_CONFIG["num_classes"],
            num_cameras=num_cameras or None,
            z_sign=TT_CONFIG["z_sign"],
            encoder_type=TT_CONFIG["encoder_name"],
            device=torch.device("cpu"),
        ).eval()
    scene_centroid = torch.tensor(TT_CONFIG["scene_centroid"]).reshape([1, 3])
    vox_util = tt.VoxelUtil(Y, Z, X, scene_centroid=scene_centroid, bounds=TT_CONFIG["bounds"])
    batch = tracktacular_inputs(tt, scale)
    unproject = vox_util.unproject_image_to_mem

    def probe(*args, **kwargs):  # the first call only: which voxels did any view fill
        values = unproject(*args, **kwargs)  # B*S, C, Y, Z, X (B = 1)
        filled = (values.abs().amax(dim=1) > 0).flatten(1)  # S x N
        coverage[TT] = {"any_view": float(filled.any(dim=0).double().mean()), "per_view": filled.double().mean(dim=1).tolist()}
        del vox_util.unproject_image_to_mem
        return values

    vox_util.unproject_image_to_mem = probe

    def forward():
        with torch.inference_mode():
            return model(**batch, vox_util=vox_util, prev_bev=None)

    return forward


def pvhdet_coverage(scale: str, nz: int) -> dict:
    """Fraction of pvhdet's voxels (its sampling plan of the same rig) that at least one view sees,
    and each view sees."""
    x = make_inputs(scale)
    voxels = VoxelGrid(x.bev, (0.0, 2.0), nz)
    feat_size = tuple(x.feat.shape[-2:])
    plan = build_plan(voxels.centres().reshape(-1, 3), x.pix_T_world, x.depth_sign, x.image, feat_size, voxels.shape)
    view = plan.corner[:, 0].long() // (feat_size[0] * feat_size[1])  # a pair's corners lie in its view's feature map
    per_view = torch.bincount(view, minlength=plan.views).double() / plan.count.numel()
    return {"any_view": float((plan.count > 0).double().mean()), "per_view": per_view.tolist()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tracktacular", type=Path, required=True, help="the folder that contains TrackTacular's WorldTrack/")
    ap.add_argument("--deps", type=Path, help="a folder with timm and efficientnet_pytorch (pip install --target)")
    ap.add_argument("--cases", nargs="+", default=[TT, *PVHDET_CASES], help=f"of {TT}, {', '.join(PVHDET_CASES)}")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2, help="torch threads (and OpenVINO / onnxruntime threads)")
    ap.add_argument("--scale", default="paper", choices=["paper", "cpu"], help="cpu: a quick smoke test only")
    ap.add_argument("--nz", type=int, default=4, help="height levels of both grids (TrackTacular's Z)")
    ap.add_argument("--tt-num-cameras", type=int, default=TT_CONFIG["num_cameras"], help="0: masked mean over views")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    unknown = set(args.cases) - {TT, *PVHDET_CASES}
    if unknown:
        ap.error(f"unknown cases {sorted(unknown)}")
    torch.set_num_threads(args.threads)
    tt = import_tracktacular(args.tracktacular.resolve(), args.deps)

    coverage = {"pvhdet": pvhdet_coverage(args.scale, args.nz)}
    cases = {}
    for name in args.cases:  # built outside the timing
        t = time.perf_counter()
        cases[name] = tracktacular_fn(tt, args.scale, args.nz, args.tt_num_cameras, coverage) if name == TT else case_fn(name, args.scale, args.nz)
        print(f"built {name} in {time.perf_counter() - t:.1f} s", flush=True)
    warmup = {}
    for name, fn in cases.items():
        t = time.perf_counter()
        fn()
        warmup[name] = time.perf_counter() - t
        print(f"warm-up {name}: {warmup[name]:.2f} s", flush=True)
    for who, c in coverage.items():  # TrackTacular's, filled by its warm-up call, and pvhdet's
        print(f"{who}: voxels seen by >= 1 view {c['any_view']:.1%}; by each view " + " ".join(f"{f:.1%}" for f in c["per_view"]), flush=True)
    times = {name: [] for name in cases}
    names = list(cases)
    for r in range(args.repeats):  # round-robin, the order rotated each round
        for name in names[r % len(names) :] + names[: r % len(names)]:
            t = time.perf_counter()
            cases[name]()
            times[name].append(time.perf_counter() - t)
        print(f"round {r + 1}/{args.repeats}: " + ", ".join(f"{n} {times[n][-1]:.2f} s" for n in names), flush=True)

    rows = [
        {"case": n, "median_s": statistics.median(t), "min_s": min(t), "max_s": max(t), "times_s": t, "warmup_s": warmup[n]} for n, t in times.items()
    ]
    median = {r["case"]: r["median_s"] for r in rows}
    ratios = [
        {"case": TT, "reference": n, "meaning": f"TrackTacular forward / {n}", "time_ratio": median[TT] / median[n]}
        for n in names
        if n not in (TT, TRUNK) and TT in median  # TrackTacular / trunk is among the ratios to the trunk below
    ]
    ratios += [
        {"case": n, "reference": TRUNK, "meaning": f"{n} / bare ResNet-18 trunk", "time_ratio": median[n] / median[TRUNK]}
        for n in names
        if n != TRUNK and TRUNK in median
    ]

    H, W = SCALES[args.scale].image
    table = Table(title=f"TrackTacular vs pvhdet forward: 7 x {H} x {W}, fp32, {args.threads} torch threads, {args.repeats} repeats")
    for col in ("case", "median s", "min s", "max s", "warm-up s", f"{TT} / case", f"case / {TRUNK}"):
        table.add_column(col, justify="left" if col == "case" else "right")
    for r in rows:
        n = r["case"]
        vs_tt = f"{median[TT] / r['median_s']:.2f}" if TT in median and n != TT else ""
        vs_trunk = f"{r['median_s'] / median[TRUNK]:.2f}" if TRUNK in median and n != TRUNK else ""
        table.add_row(n, f"{r['median_s']:.2f}", f"{r['min_s']:.2f}", f"{r['max_s']:.2f}", f"{r['warmup_s']:.2f}", vs_tt, vs_trunk)
    Console(width=160).print(table)

    result = {
        "input": {
            "scale": args.scale,
            "views": SCALES[args.scale].views,
            "image_hw": [H, W],
            "nz": args.nz,
            "dtype": "float32",
            "inference_mode": True,
        },
        "tracktacular": {
            **checkout_version(args.tracktacular.resolve()),
            "config": {**TT_CONFIG, "num_cameras": args.tt_num_cameras or None},
            "weights": "random (torchvision weights=None instead of ResNet18_Weights.DEFAULT)",
            "prev_bev": None,
        },
        "voxels_seen_fraction": coverage,
        "machine": {**describe("cpu"), "torch_threads": args.threads, "load_average": list(os.getloadavg())},
        "repeats": args.repeats,
        "cases": rows,
        "ratios": ratios,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
