"""The one-seed variants of the transfer baseline in README "Pixels it has never seen", recomputed
from the committed job files alone: ``python experiments/results/transfer_multiviewx/ablation.py``.

Each variant is the baseline of ``experiment=transfer_multiviewx`` (seed 0) with one change: a
``randomize`` group off (``jobs/abl_no_<group>_*``: the randomization ablation), the DataModule's
photometric augmentation off (``jobs/abl_no_photometric_*``: ``data.photometric=null``, the same
scenes; key ``no_photometric`` of ``randomization_ablation``) or the silhouette
head on a grid twice as fine (``jobs/base_up2_*``: ``model.silhouette_upsample=2``) or a larger
network input (``jobs/base208*_*``: ``data.input_size=[208,368]``; ``jobs/base272_*``:
``[272,480]``). For each it reads the tests ``<job>_<frames>/`` and ``<job>_mask_iou.json``, and
against the full recipe's baseline (``jobs/base*_<frames>/``, seeds 0-2) computes the paired
frame-bootstrap difference from seed 0 (2000 resamples) and whether the variant lies outside the
three seeds; the 272 x 480 input also against the 208 x 368 one (seed 0 each, paired frame
bootstrap). The 208 x 368 input has further seeds (``jobs/base208_s<seed>_*``): for it, also the
difference over the seeds both inputs have, paired by seed, by the hierarchical bootstrap
(seeds, then blocks of 10 frames; a realistic folder is one block, so there only the seeds).
The PVH model (Mult & Concat) at 208 x 368 (``jobs/pvh208_*``, seed 0) is tested with the masks
its own silhouette head draws (``<job>_learned_synthetic_heldout`` on scene 7, and the realistic
folders), on scene 7 also with the ``maskrcnn_like`` masks it trained on (``<job>_synthetic_heldout``)
and the renderer's exact ones (``<job>_rendered_synthetic_heldout``, test only); against the 208 x
368 baseline and the 144 x 256 PVH model (``jobs/pvh_*``), seed 0 each, paired frame bootstrap;
and with ``norm_stats=frame`` (``jobs/pvh208_frame_*``, its masks drawn so too) against itself. Frame statistics (``norm_stats=frame``, ``jobs/<job>_frame_*``): the larger-input
baselines' checkpoints tested again with the encoder's BatchNorms on each frame's own statistics,
against the same checkpoints' running-statistics tests: per model (paired frame bootstrap) and
over the models (hierarchical bootstrap, paired by model). The ensemble of the 208 x 368 seeds 1
and 2 (``jobs/ens208*_*``, ``ensemble.py``), of the 16-scene pair (``jobs/ens_sc16_*``), the 32-scene pair (``jobs/ens_sc32_*``), the 32 x 25 pair
(``jobs/ens_sc32x25_*``), all four 32-scene baselines (``jobs/ens_sc32_four_*``) and six (the four and the 32 x 12
recipe's seeds 3 and 4, trained for it: ``jobs/ens_sc32_six_*``), against
each member and either, the last four also at the threshold 0.45 (``jobs/<ensemble>_thr045_*``) (paired frame bootstrap).
The two-stage PVH at 208 x 368 (``jobs/pvhL208_s<seed>_*``, trained and tested on the masks of the
same seed's 208 x 368 baseline; ``jobs/pvhL32_s<seed>_*``, the same on the 32 x 12 data with the
masks of the same seed's 32 x 12 baseline; ``jobs/pvhL32_s<seed>_x25masks_*``, those models tested on the
masks of the same seed's 32 x 25 baseline, whose head is better; ``jobs/pvhC32_s<seed>_*``, a Concat PVH, ``fusion=concat``,
trained and tested on the same masks as ``pvhL32``; ``jobs/pvhS32_s<seed>_*``, trained and tested on the masks of
segnet_probe.py's separate U-Net) against that baseline, per seed and over the seeds; with
``norm_stats=frame`` (``jobs/pvhL208_s<seed>_frame_*``) against itself and the baseline's frame test.
The 208 x 368 baseline trained with the random filter (``jobs/base208rf_s<seed>_*``,
``data.photometric=strong_random_filter``) against the same seed's 208 x 368 baseline, per seed
and over the seeds, with running and with frame statistics (``jobs/base208rf_s<seed>_frame_*``);
so is the 208 x 368 baseline trained on 16 scenes of 25 frames instead of 8 of 50 (``jobs/sc16_s<seed>_*``;
its own scenes, seeds 100-115; tested on the same scene 7 as every other row), and on 32 of 12
(``jobs/sc32_s<seed>_*``, seeds 200-231) against both, and on 64 of 6 (``jobs/sc64_s<seed>_*``,
seeds 300-363) against 32 x 12 and 8 x 50, and on the same 32 scene seeds at 25 frames each
(``jobs/sc32x25_s<seed>_*``, 775 training frames) against 32 x 12 and 8 x 50; each 32 x 12 model with mirror test-time
augmentation (``jobs/flip_sc32_s<seed>_*``, ``ensemble.py --flip``) against its plain test.
Writes the keys ``randomization_ablation``, ``finer_silhouette_head``, ``larger_input``,
``pvh_208x368``, ``frame_statistics``, ``ensemble``, ``two_stage_208x368``, ``two_stage_32x12``, ``two_stage_32x12_x25_masks``, ``two_stage_concat_32x12``,
``two_stage_32x12_thr01``, ``two_stage_32x12_test_thr01``, ``two_stage_32x12_segnet``, ``dense_crowd_80``,
``random_filter_208x368``, ``scenes_16x25_208x368``, ``scenes_32x12_208x368``, ``scenes_64x6_208x368``, ``scenes_32x25_208x368`` and ``mirror_tta`` of ``results.json`` and prints one row per variant."""

import json
from pathlib import Path

from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.metrics.statistics import hierarchical_difference, mean_std, paired_difference, read_per_frame

R = Path(__file__).resolve().parent
J = R / "jobs"
GROUPS = ["people", "scene", "light", "camera"]
FOLDERS = ["synthetic_heldout", "multiviewx_houyz_dev", "multiviewx_zichengduan"]
KEYS = ["moda", "modp", "precision", "recall", "tp", "fp", "fn", "n_gt", "frames"]
METHOD = (
    "the baseline of experiment=transfer_multiviewx (fusion=none occupancy=none, seed 0) with one change, tested on the "
    "full-randomization held-out scene 7 (the same frames as the baseline rows) and on both realistic folders (test only). "
    "minus_base: paired_difference against the seed-0 baseline (frame-only, 2000 resamples); base_seeds: the "
    "baseline's seeds 0-2 on the same frames, the seed spread a one-seed row must leave to count."
)


def rows(path: Path):
    r = read_per_frame(path)
    r[:, 0] = r[:, 0] % FOLDER_STRIDE  # scene 7 tested alone (0..49) or as folder 7 of the fit (700000..)
    return r


def test_metrics(folder: str) -> dict:
    """The ``metrics.json`` of the test folder ``jobs/<folder>``."""
    return json.loads((J / folder / "metrics.json").read_text())


def frame_rows(job: str, folder: str):
    """The per-frame rows of ``job``'s test on ``folder``."""
    return rows(J / f"{job}_{folder}" / "per_frame.csv")


def seed_jobs(job: str) -> dict[str, str]:
    """Seed label -> job name of ``job``'s seeds with every test of FOLDERS: ``job`` is seed 0,
    ``<job>_s<seed>`` the others."""
    first = f"{job}_s"
    labels = {d.name[len(first) :].split("_")[0] for d in J.glob(f"{first}*_{FOLDERS[0]}")}
    names = {"0": job, **{s: f"{first}{s}" for s in sorted((s for s in labels if s.isdigit()), key=int)}}
    return {s: n for s, n in names.items() if all((J / f"{n}_{f}" / "per_frame.csv").exists() for f in FOLDERS)}


def seed_spread(jobs, folder: str) -> dict:
    """MODA of each of ``jobs`` on ``folder``, their mean and standard deviation."""
    vals = [test_metrics(f"{j}_{folder}")["moda"] for j in jobs]
    m, s = mean_std(vals)
    return {"moda": vals, "mean": m, "std": s}


def base_seeds() -> dict:
    return {f: seed_spread(seed_jobs("base").values(), f) for f in FOLDERS}


def over_seeds(job: str) -> dict:
    """``job`` and the baseline over the seeds both have: MODA per seed, mean and std, and
    ``job`` minus the baseline by :func:`hierarchical_difference` (seeds paired by label)."""
    mine, base = seed_jobs(job), seed_jobs("base")
    common = sorted(set(mine) & set(base))
    out = {"seeds": common}
    for f in FOLDERS:
        runs, reference = ({s: frame_rows(jobs[s], f) for s in common} for jobs in (mine, base))
        out[f] = {**seed_spread([mine[s] for s in common], f), "minus_base": hierarchical_difference(runs, reference)}
    return out


def variant(job: str, seeds: dict, extra: tuple[str, ...] = ()) -> dict:
    """The tests of ``job`` (each folder of FOLDERS and ``extra``) with their differences from the baseline."""
    entry = {}
    for f in (*FOLDERS, *extra):
        d = J / f"{job}_{f}"
        if not (d / "per_frame.csv").exists():
            continue
        m = test_metrics(f"{job}_{f}")
        e = {"metrics": {k: m[k] for k in KEYS}}
        if f in FOLDERS:
            e["minus_base"] = paired_difference([frame_rows(job, f)], [frame_rows("base", f)])
            e["outside_base_seed_range"] = not min(seeds[f]["moda"]) <= m["moda"] <= max(seeds[f]["moda"])
        entry[f] = e
    iou = J / f"{job}_mask_iou.json"
    if iou.exists():
        entry["mask_iou"] = json.loads(iou.read_text())["learned_iou"]["0.5"]
    return entry


def pvh_tests(job: str) -> dict[str, str]:
    """Folder label -> test folder of a PVH job: its own learned masks everywhere, and on scene 7
    also the ``maskrcnn_like`` masks it trained on."""
    return {
        "synthetic_heldout": f"{job}_learned_synthetic_heldout",
        "synthetic_heldout_maskrcnn_like": f"{job}_synthetic_heldout",
        "synthetic_heldout_rendered": f"{job}_rendered_synthetic_heldout",
        **{f: f"{job}_{f}" for f in FOLDERS[1:]},
    }


def pvh_at_208() -> dict:
    """The PVH model at 208 x 368 (seed 0) against the same input's baseline and the 144 x 256 PVH model."""
    mine, earlier = pvh_tests("pvh208"), pvh_tests("pvh")
    out: dict = {
        "method": "PVH (Mult & Concat) of experiment=transfer_multiviewx with data.input_size=[208,368], seed 0, tested with "
        "the masks of its own silhouette head (pvhdet silhouettes source=learned) and on scene 7 also with the maskrcnn_like "
        "masks it trained on; paired frame bootstrap (2000 resamples) against the 208 x 368 baseline (seed 0) and the "
        "144 x 256 PVH model (seed 0, the same tests)."
    }
    for label, d in mine.items():
        m = test_metrics(d)
        base = FOLDERS[0] if label.startswith(FOLDERS[0]) else label
        out[label] = {
            "metrics": {k: m[k] for k in KEYS},
            "minus_base208": paired_difference([rows(J / d / "per_frame.csv")], [frame_rows("base208", base)]),
            "minus_pvh_144x256": paired_difference([rows(J / d / "per_frame.csv")], [rows(J / earlier[label] / "per_frame.csv")]),
        }
    iou = J / "pvh208_mask_iou.json"
    if iou.exists():
        out["mask_iou"] = json.loads(iou.read_text())["learned_iou"]["0.5"]
    frame = {label: d for label, d in pvh_tests("pvh208_frame").items() if label in FOLDERS}  # its own masks only
    if all((J / d / "per_frame.csv").exists() for d in frame.values()):  # norm_stats=frame, its masks drawn so too
        out["norm_stats_frame"] = {}
        for label, d in frame.items():
            m = test_metrics(d)
            out["norm_stats_frame"][label] = {
                "metrics": {k: m[k] for k in KEYS},
                "minus_running": paired_difference([rows(J / d / "per_frame.csv")], [rows(J / mine[label] / "per_frame.csv")]),
            }
    return out


def with_every_test(jobs: dict[str, str]) -> dict[str, str]:
    """The entries of ``jobs`` (seed -> job) whose tests on every folder of FOLDERS exist."""
    return {s: j for s, j in jobs.items() if all((J / f"{j}_{f}" / "per_frame.csv").exists() for f in FOLDERS)}


def against_base208(mine: dict[str, str], base: dict[str, str], folder: str, base_folder: str | None = None, name: str = "base208") -> dict:
    """Jobs by seed (``mine``, tested on ``folder``) against the jobs of the same seeds in ``base``
    (tested on ``base_folder``, default ``folder``; keys ``minus_<name>``): MODA per seed, the
    difference per seed (paired frame bootstrap) and over the seeds (hierarchical bootstrap, paired by seed)."""
    runs = {s: frame_rows(j, folder) for s, j in mine.items()}
    reference = {s: frame_rows(base[s], base_folder or folder) for s in mine}
    return {
        "moda": {s: test_metrics(f"{j}_{folder}")["moda"] for s, j in mine.items()},
        f"minus_{name}": {s: paired_difference([runs[s]], [reference[s]]) for s in mine},
        f"minus_{name}_over_seeds": hierarchical_difference(runs, reference),
    }


TWO_STAGE_208 = {"1": "pvhL208_s1", "2": "pvhL208_s2"}  # seed -> the two-stage PVH whose masks that seed's 208 x 368 baseline drew


TWO_STAGE_32 = {"1": "pvhL32_s1", "2": "pvhL32_s2"}  # seed -> the same on 32 scenes of 12 frames, its masks drawn by sc32_s<seed>
TWO_STAGE_32_X25_MASKS = {"1": "pvhL32_s1_x25masks", "2": "pvhL32_s2_x25masks"}  # the same models, tested on sc32x25_s<seed>'s masks
TWO_STAGE_CONCAT_32 = {"1": "pvhC32_s1", "2": "pvhC32_s2"}  # seed -> the Concat PVH (fusion=concat) trained and tested on those masks
TWO_STAGE_32_THR01 = {"1": "pvhL32t_s1", "2": "pvhL32t_s2"}  # seed -> the two-stage PVH on sc32_s<seed>'s masks drawn at threshold 0.1
TWO_STAGE_32_TEST_THR01 = {"1": "pvhL32_s1_thr01masks", "2": "pvhL32_s2_thr01masks"}  # two_stage_32x12's models, tested on masks at 0.1
TWO_STAGE_32_SEGNET = {s: f"pvhS32_s{s}" for s in "1234"}  # seed -> the two-stage PVH on segnet_probe.py's U-Net masks
# (seeds 3 and 4 added after seeds 1 and 2 were seen, committed before they ran; the README reports both)
THR01 = (
    "at options.threshold=0.1 instead of 0.5: the threshold of the highest hull IoU against the exact masks' hull (hull_iou.py), "
    "mean of the two heads, on the training scene rig_000 (jobs/sc32_s<s>_hull_iou_train_rig000.json)"
)
DRAWN_32 = "the 32 x 12 baseline of seed s (scenes_32x12_208x368) draws masks on all 32 scenes of its own data"
TWO_STAGE = {
    "two_stage_208x368": (TWO_STAGE_208, "base208", {"drawn": "the 208 x 368 baseline of seed s draws masks on all 8 scenes"}),
    "two_stage_32x12": (TWO_STAGE_32, "sc32", {"drawn": DRAWN_32}),
    "two_stage_32x12_x25_masks": (
        TWO_STAGE_32_X25_MASKS,
        "sc32",
        {
            "drawn": DRAWN_32,
            "tested": "the masks of the 32 x 25 baseline of seed s (scenes_32x25_208x368, the better head) on scene 7 and both realistic folders",
        },
    ),
    "two_stage_concat_32x12": (
        TWO_STAGE_CONCAT_32,
        "sc32",
        {
            "drawn": f"{DRAWN_32} (those of two_stage_32x12)",
            "fusion": "Concat, fusion=concat: [F, O], the hull one more channel beside the unweighted features",
        },
    ),
    "two_stage_32x12_thr01": (
        TWO_STAGE_32_THR01,
        "sc32",
        {
            "drawn": f"{DRAWN_32}, {THR01}",
            "tested": "that head's masks at threshold 0.1 everywhere (scene 7 also on the renderer's exact ones, test only)",
        },
    ),
    "two_stage_32x12_test_thr01": (
        TWO_STAGE_32_TEST_THR01,
        "sc32",
        {
            "drawn": f"{DRAWN_32} (those of two_stage_32x12, at 0.5)",
            "tested": f"that head's masks drawn {THR01}, on scene 7 and both realistic folders",
        },
    ),
    "two_stage_32x12_segnet": (
        TWO_STAGE_32_SEGNET,
        "sc32",
        {
            "drawn": (
                "segnet_probe.py's separate U-Net (seed 0, 16.6 min on 2 cores, the exact masks of scenes 0-30; "
                "mask IoU 0.724 on scene 7 against the 32 x 12 heads' 0.613 / 0.616: jobs/segnet_probe.json) draws masks "
                "at 0.5 on all 32 scenes of a copy of the 32 x 12 data"
            ),
            "tested": (
                "that net's masks at 0.5 on scene 7 and both realistic folders (scene 7 also on the renderer's exact ones, "
                "test only), against the same seed's 32 x 12 baseline (scenes_32x12_208x368)"
            ),
            "writer": "segnet_probe.py --write",
        },
    ),
}  # results key -> (seed -> two-stage job, the baseline prefix whose head drew its masks, two_stage's descriptions)


def two_stage(
    jobs: dict[str, str],
    reference: str,
    drawn: str,
    fusion: str = "Mult & Concat",
    tested: str = "that head's masks everywhere (scene 7 also on the renderer's exact ones, test only)",
    writer: str = "pvhdet silhouettes source=learned",
) -> dict:
    """The two-stage PVH ``jobs`` (seed -> job; its ``fusion``) at 208 x 368 against the baseline of
    the same seed (``<reference>_s<seed>``, whose head drew its training masks as ``drawn`` says;
    tested on ``tested``): per seed (paired frame bootstrap) and over the seeds (hierarchical, paired by seed)."""
    seeds = with_every_test(jobs)
    out: dict = {
        "method": f"two-stage PVH ({fusion}), data.input_size=[208,368]: {drawn} "
        f"({writer}), a PVH model of seed s trains on them (data.silhouettes=learned "
        f"data.mask_errors=null) and is tested on {tested}; minus the baseline of the same seed: paired frame bootstrap per seed, hierarchical bootstrap over "
        "the seeds paired by seed (2000 resamples; blocks of 10 frames, a realistic folder one block).",
        "seeds": sorted(seeds),
    }
    for f in (*FOLDERS, "rendered_synthetic_heldout"):
        tested = {s: j for s, j in seeds.items() if (J / f"{j}_{f}" / "per_frame.csv").exists()}
        if not tested:
            continue
        base = FOLDERS[0] if f.endswith(FOLDERS[0]) else f
        out[f] = against_base208(tested, {s: f"{reference}_s{s}" for s in tested}, f, base, name=reference)
        frame = {s: f"{j}_frame" for s, j in tested.items() if (J / f"{j}_frame_{f}" / "per_frame.csv").exists()}
        if frame:  # norm_stats=frame, the segmenter's masks drawn so too; against the baseline's own frame test
            mine = {s: frame_rows(tested[s], f) for s in frame}
            framed = {s: frame_rows(j, f) for s, j in frame.items()}
            out[f]["norm_stats_frame"] = {
                "moda": {s: test_metrics(f"{j}_{f}")["moda"] for s, j in frame.items()},
                "minus_running": {s: paired_difference([framed[s]], [mine[s]]) for s in frame},
                f"minus_{reference}_frame": {s: paired_difference([framed[s]], [frame_rows(f"{reference}_s{s}_frame", base)]) for s in frame},
            }
    return out


RANDOM_FILTER = {"1": "base208rf_s1", "2": "base208rf_s2"}  # seed -> the 208 x 368 baseline trained with the random filter
SCENES_16 = {"1": "sc16_s1", "2": "sc16_s2"}  # seed -> the 208 x 368 baseline trained on 16 scenes of 25 frames
SCENES_32 = {"1": "sc32_s1", "2": "sc32_s2"}  # seed -> the same on 32 scenes of 12 frames
SCENES_64 = {"1": "sc64_s1", "2": "sc64_s2"}  # seed -> the same on 64 scenes of 6 frames
SCENES_32x25 = {"1": "sc32x25_s1", "2": "sc32x25_s2"}  # seed -> the same on the 32 scenes at 25 frames each
AGAINST_208 = (
    "minus the same seed's 208 x 368 baseline (experiment=transfer_multiviewx fusion=none occupancy=none "
    "data.input_size=[208,368], data.photometric=strong as the recipe): paired frame bootstrap per seed, hierarchical bootstrap over the seeds paired by seed "
    "(2000 resamples; blocks of 10 frames, a realistic folder one block); norm_stats_frame: both tested with norm_stats=frame."
)


def against_208_by_seed(jobs: dict[str, str], change: str, reference: str = "base208") -> dict:
    """The 208 x 368 baselines ``jobs`` (seed -> job), each trained with one ``change``, against the
    same seed's ``reference`` model (``<reference>_s<seed>``; default the 208 x 368 baseline), with
    running and with frame statistics."""
    seeds = with_every_test(jobs)
    against = (
        AGAINST_208
        if reference == "base208"
        else AGAINST_208.replace(
            "the same seed's 208 x 368 baseline", f"the same seed's {reference} model, of the same recipe as the 208 x 368 baseline"
        )
    )
    out: dict = {"method": f"{change}; {against}", "seeds": sorted(seeds)}
    for f in FOLDERS if seeds else ():
        out[f] = against_base208(seeds, {s: f"{reference}_s{s}" for s in seeds}, f, name=reference)
        framed = {s: f"{j}_frame" for s, j in seeds.items() if (J / f"{j}_frame_{f}" / "per_frame.csv").exists()}
        if framed:
            out[f]["norm_stats_frame"] = against_base208(framed, {s: f"{reference}_s{s}_frame" for s in framed}, f, name=reference)
    return out


def random_filter() -> dict:
    """The 208 x 368 baseline trained with ``data.photometric=strong_random_filter``."""
    return against_208_by_seed(RANDOM_FILTER, "trained with data.photometric=strong_random_filter (strong plus the random filter on half the views)")


def scenes_16() -> dict:
    """The 208 x 368 baseline trained on twice the scenes, each half as long (the same training frames)."""
    return against_208_by_seed(
        SCENES_16,
        "trained on 16 randomized scenes of 25 frames (data.synth.count=16 data.synth.frames=25 data.synth.seed=100: scene "
        "seeds 100-115, scene 15 held out by the run, so 375 training frames) instead of 8 of 50 (seeds 0-7, 350 training "
        "frames); both tested on scene 7 of the 8-scene recipe, which neither trained on",
    )


def scenes_change(count: int, frames: int, seed: int) -> str:
    """What a baseline trained on ``count`` randomized scenes of ``frames`` frames changes (the run holds out its last scene)."""
    return (
        f"trained on {count} randomized scenes of {frames} frames (data.synth.count={count} data.synth.frames={frames} "
        f"data.synth.seed={seed}: scene seeds {seed}-{seed + count - 1}, scene {count - 1} held out by the run, so "
        f"{(count - 1) * frames} training frames); tested on scene 7 of the 8-scene recipe, which it did not train on"
    )


EIGHT_BY_50 = ("base208", "8 scenes of 50 frames (seeds 0-7, 350 training frames)")
SCENE_COUNTS = {
    "scenes_32x12_208x368": (
        "32 scenes x 12",
        SCENES_32,
        scenes_change(32, 12, 200),
        {"8x50": EIGHT_BY_50, "16x25": ("sc16", "16 scenes of 25 frames (scenes_16x25_208x368)")},
    ),
    "scenes_64x6_208x368": (
        "64 scenes x 6",
        SCENES_64,
        scenes_change(64, 6, 300),
        {"32x12": ("sc32", "32 scenes of 12 frames (scenes_32x12_208x368)"), "8x50": EIGHT_BY_50},
    ),
    "scenes_32x25_208x368": (
        "32 scenes x 25",
        SCENES_32x25,
        scenes_change(32, 25, 200),
        {"32x12": ("sc32", "the same 32 scene seeds at 12 frames (scenes_32x12_208x368)"), "8x50": EIGHT_BY_50},
    ),
}  # results key -> (label, seed -> job, its change, the recipes it is compared with: label -> (reference, what it is))


def against_recipes(jobs: dict[str, str], change: str, recipes: dict[str, tuple[str, str]]) -> dict:
    """The baselines ``jobs`` (seed -> job) against each recipe's model of the same seed (keys ``minus_<label>``)."""
    return {f"minus_{label}": against_208_by_seed(jobs, f"{change}; against {what}", reference=ref) for label, (ref, what) in recipes.items()}


MIRRORED = {"1": "flip_sc32_s1", "2": "flip_sc32_s2"}  # seed -> ensemble.py --flip on that seed's 32 x 12 model


def mirror_tta() -> dict:
    """Mirror test-time augmentation (``ensemble.py --flip``) of the 32 x 12 models against the same
    model's plain test: per seed (paired frame bootstrap) and over the seeds (hierarchical, paired by seed)."""
    seeds = with_every_test(MIRRORED)
    out: dict = {
        "method": "ensemble.py --flip: each 32 x 12 model (scenes_32x12_208x368) run on every test frame and on the frame with "
        "each view mirrored left to right and its K with it, the two heatmaps averaged (running statistics, the checkpoint's "
        "threshold); minus the same model's plain test: paired frame bootstrap per seed, hierarchical bootstrap over the "
        "seeds paired by seed (2000 resamples; blocks of 10 frames, a realistic folder one block). Judged on scene 7 only, "
        "fixed before it was run; the realistic folders tested once.",
        "seeds": sorted(seeds),
    }
    for f in FOLDERS if seeds else ():
        out[f] = against_base208(seeds, {s: SCENES_32[s] for s in seeds}, f, name="plain")
    return out


DENSE = "dense80_synthetic_heldout"  # a held-out scene of 80 walkers (scene 7's seed and randomization, 50 frames)
DENSE_MODELS = {"masks at 0.5": TWO_STAGE_32, "masks at 0.1": TWO_STAGE_32_THR01}  # the two-stage PVHs, each against sc32


def dense_crowd() -> dict:
    """The two-stage PVHs against the 32 x 12 baseline of the same seed on a denser held-out scene
    than any they trained on: per seed (paired frame bootstrap) and over the seeds (hierarchical)."""
    out: dict = {
        "method": "a held-out synthetic scene of the MultiviewX rig with 80 walkers, twice the training scenes' 40 (pvhdet synth "
        "rig=multiviewx randomize=full num_people=80 frames=50 image_scale=0.25 seed=7: scene 7's seed and randomization, "
        "rendered for this test only); the two-stage PVHs (two_stage_32x12, two_stage_32x12_thr01) on their head's learned "
        "masks at their own threshold, and on the renderer's exact masks, minus the 32 x 12 baseline of the same seed: paired "
        "frame bootstrap per seed, hierarchical bootstrap over the seeds paired by seed (2000 resamples; blocks of 10 frames).",
    }
    base = {s: SCENES_32[s] for s in SCENES_32 if (J / f"{SCENES_32[s]}_{DENSE}" / "per_frame.csv").exists()}
    out["baseline_moda"] = {s: test_metrics(f"{j}_{DENSE}")["moda"] for s, j in base.items()}
    for label, jobs in DENSE_MODELS.items():
        for folder in (DENSE, f"rendered_{DENSE}"):
            tested = {s: j for s, j in jobs.items() if s in base and (J / f"{j}_{folder}" / "per_frame.csv").exists()}
            if tested:
                out.setdefault(label, {})[folder] = against_base208(tested, base, folder, DENSE, name="sc32")
    return out


FRAME_MODELS = ("base208_s1", "base208_s2", "base272")  # the larger-input checkpoints kept on this machine


def frame_statistics() -> dict:
    """``norm_stats=frame`` minus the running statistics of the same checkpoints, per model and over them."""
    models = [m for m in FRAME_MODELS if all((J / f"{m}_frame_{f}" / "per_frame.csv").exists() for f in FOLDERS)]
    out: dict = {
        "method": "the same checkpoints tested with norm_stats=frame (the encoder's BatchNorms normalised by each frame's own "
        "views) minus norm_stats=running; per model a paired frame bootstrap, over the models a hierarchical bootstrap "
        "paired by model (2000 resamples of models and blocks of 10 frames; a realistic folder is one block).",
        "models": models,
    }
    for f in FOLDERS:
        frame = {m: frame_rows(f"{m}_frame", f) for m in models}
        running = {m: frame_rows(m, f) for m in models}
        moda = {m: test_metrics(f"{m}_frame_{f}")["moda"] for m in models}
        out[f] = {
            "moda_frame": moda,
            "per_model": {m: paired_difference([frame[m]], [running[m]]) for m in models},
            "over_models": hierarchical_difference(frame, running),
        }
    ious = {
        m: json.loads((J / f"{m}_frame_mask_iou.json").read_text())["learned_iou"]["0.5"] for m in models if (J / f"{m}_frame_mask_iou.json").exists()
    }
    out["mask_iou_frame"] = ious
    return out


ENSEMBLE = {
    "ens208": ("base208_s1", "base208_s2"),
    "ens208_frame": ("base208_s1_frame", "base208_s2_frame"),
    "ens_sc16": ("sc16_s1", "sc16_s2"),
    "ens_sc16_frame": ("sc16_s1_frame", "sc16_s2_frame"),
    "ens_sc32": ("sc32_s1", "sc32_s2"),
    "ens_sc32x25": ("sc32x25_s1", "sc32x25_s2"),
    "ens_sc32_four": ("sc32_s1", "sc32_s2", "sc32x25_s1", "sc32x25_s2"),  # the four 32-scene baselines
    "ens_sc32_six": ("sc32_s1", "sc32_s2", "sc32_s3", "sc32_s4", "sc32x25_s1", "sc32x25_s2"),  # and the 32 x 12 seeds 3, 4
}  # ensemble.py's jobs
GROWN = {"ens_sc32_six": "ens_sc32_four"}  # an ensemble -> the smaller one whose members it holds, compared at both thresholds


def ensemble() -> dict:
    """Each pair of ENSEMBLE as one detector (``ensemble.py``) against its members:
    per member, and against either member (both pairs pooled), by paired frame bootstrap."""
    out: dict = {
        "method": "ensemble.py: the mean of the members' BEV heatmap probabilities (and offsets), decoded as one model; "
        "minus_member: paired frame bootstrap against each member's own test (2000 resamples); minus_either: "
        "both pairs pooled, i.e. against a member picked without looking; threshold_045: the same ensemble decoded at "
        "the threshold 0.45 chosen on scene 7 for single models (threshold.py, the rule unchanged; jobs <job>_thr045_*), "
        "minus itself at the checkpoint's 0.4 (paired frame bootstrap); minus_<ensemble>: against the ensemble of fewer "
        "members it grew from, at the same threshold (paired frame bootstrap).",
    }
    for job, members in ENSEMBLE.items():
        if not all((J / f"{job}_{f}" / "per_frame.csv").exists() for f in FOLDERS):
            continue
        out[job] = {"members": list(members)}
        for f in FOLDERS:
            ens, parts, m = frame_rows(job, f), [frame_rows(m, f) for m in members], test_metrics(f"{job}_{f}")
            out[job][f] = {
                "metrics": {k: m[k] for k in KEYS},
                "moda_members": {m: test_metrics(f"{m}_{f}")["moda"] for m in members},
                "minus_member": {m: paired_difference([ens], [p]) for m, p in zip(members, parts)},
                "minus_either": paired_difference([ens] * len(parts), parts),
            }
            if (J / f"{job}_thr045_{f}" / "per_frame.csv").exists():  # decoded at the threshold chosen on scene 7
                m = test_metrics(f"{job}_thr045_{f}")
                out[job][f]["threshold_045"] = {
                    "metrics": {k: m[k] for k in KEYS},
                    "minus_threshold_040": paired_difference([frame_rows(f"{job}_thr045", f)], [ens]),
                }
            if job in GROWN:  # against the ensemble of fewer members, at each threshold
                small = GROWN[job]
                out[job][f][f"minus_{small}"] = paired_difference([ens], [frame_rows(small, f)])
                if "threshold_045" in out[job][f]:
                    grown = paired_difference([frame_rows(f"{job}_thr045", f)], [frame_rows(f"{small}_thr045", f)])
                    out[job][f]["threshold_045"][f"minus_{small}"] = grown
    return out


def one_change(change: str, key: str, job: str, seeds: dict) -> dict:
    """A results.json entry for a variant with one change: the method, the baseline's seeds and ``key``: the variant."""
    return {"method": f"{METHOD} Change: {change}.", "base_seeds": seeds, key: variant(job, seeds)}


def interval(d: dict) -> str:
    """A difference and its interval, one decimal."""
    return f"{d['difference']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]"


def against_by_seed(e: dict, ref: str) -> str:
    """An entry of :func:`against_base208` (keys ``moda``, ``minus_<ref>``, ``minus_<ref>_over_seeds``)
    as one line: each seed's MODA and difference, then the difference over the seeds."""
    per = ", ".join(f"seed {s} {e['moda'][s]:.1f} ({interval(d)})" for s, d in e[f"minus_{ref}"].items())
    over = interval(e[f"minus_{ref}_over_seeds"]) if e[f"minus_{ref}_over_seeds"] else "one seed: no interval"
    return f"{per}; minus {ref} over seeds {over}"


def show(name: str, entry: dict) -> None:
    cells = []
    for f, e in entry.items():
        if f == "mask_iou":
            continue
        m = e["metrics"]
        c = f"{f}: {m['moda']:.1f} (P {m['precision']:.1f} R {m['recall']:.1f})"
        if "minus_base" in e:
            d = e["minus_base"]
            c += f" d {interval(d)}{' outside seeds' if e['outside_base_seed_range'] else ''}"
        cells.append(c)
    print(name, "| mask", round(entry.get("mask_iou", float("nan")), 3), "|", " | ".join(cells))


def main() -> None:
    seeds = base_seeds()
    ablation = {
        "method": METHOD + " Change: one randomize group off (randomize@data.synth.randomize=no_<group>, its own 8 rendered scenes).",
        "base_seeds": seeds,
    }
    ablation["groups"] = {g: variant(f"abl_no_{g}", seeds, ("ablated_heldout",)) for g in GROUPS}
    if with_every_test({"0": "abl_no_photometric"}):  # the DataModule's augmentation off (the same scenes)
        ablation["no_photometric"] = variant("abl_no_photometric", seeds)
    finer = one_change("model.silhouette_upsample=2 (the silhouette head on a stride-2 grid)", "silhouette_upsample_2", "base_up2", seeds)
    larger = one_change("data.input_size=[208,368] (2.08 times the pixels of 144 x 256)", "input_208x368", "base208", seeds)
    larger["input_208x368_seeds"] = over_seeds("base208")
    if seed_jobs("base272"):
        larger["input_272x480"] = variant("base272", seeds)
        larger["input_272x480_minus_208x368"] = {f: paired_difference([frame_rows("base272", f)], [frame_rows("base208", f)]) for f in FOLDERS}
    res = json.loads((R / "results.json").read_text())
    res["randomization_ablation"], res["finer_silhouette_head"], res["larger_input"] = ablation, finer, larger
    res["frame_statistics"] = frame_statistics()
    if (J / "pvh208_multiviewx_zichengduan" / "per_frame.csv").exists():
        res["pvh_208x368"] = pvh_at_208()
    res["ensemble"] = ensemble()
    for key, (jobs, reference, how) in TWO_STAGE.items():
        res[key] = two_stage(jobs, reference, **how)
    res["random_filter_208x368"] = random_filter()
    res["scenes_16x25_208x368"] = scenes_16()
    for key, (_, jobs, change, recipes) in SCENE_COUNTS.items():
        res[key] = against_recipes(jobs, change, recipes)
    res["mirror_tta"] = mirror_tta()
    res["dense_crowd_80"] = dense_crowd()
    (R / "results.json").write_text(json.dumps(res, indent=2) + "\n")
    print("base seeds:", {f: (round(v["mean"], 1), round(v["std"], 1)) for f, v in seeds.items()})
    for g, entry in ablation["groups"].items():
        show(f"no_{g}", entry)
    if "no_photometric" in ablation:
        show("no_photometric", ablation["no_photometric"])
    show("silhouette_upsample=2", finer["silhouette_upsample_2"])
    show("input_size=[208,368]", larger["input_208x368"])
    over = larger["input_208x368_seeds"]
    for f in FOLDERS:
        e = over[f]
        d = interval(e["minus_base"]) if e["minus_base"] else "one seed: no interval"
        print(f"  208x368 seeds {over['seeds']} {f}: {e['mean']:.1f} +- {e['std']:.1f}, minus base {d}")
    if "input_272x480" in larger:
        show("input_size=[272,480]", larger["input_272x480"])
        for f, d in larger["input_272x480_minus_208x368"].items():
            print(f"  272x480 - 208x368 (seed 0) {f}: {interval(d)}")
    for job, e in res["ensemble"].items():
        if job == "method":
            continue
        for f in FOLDERS:
            x = e[f]
            members = ", ".join(f"{m} {x['moda_members'][m]:.1f} ({interval(d)})" for m, d in x["minus_member"].items())
            print(f"{job} {f}: {x['metrics']['moda']:.1f}; minus {members}; minus either {interval(x['minus_either'])}")
    for key, (_, ref, _) in TWO_STAGE.items():
        for f, e in res[key].items():
            if isinstance(e, dict) and "moda" in e:
                print(f"{key} {f}: {against_by_seed(e, ref)}")
                if "norm_stats_frame" in e:
                    x = e["norm_stats_frame"]
                    per = ", ".join(
                        f"seed {s} {x['moda'][s]:.1f} (minus running {interval(x['minus_running'][s])}, "
                        f"minus {ref} frame {interval(x[f'minus_{ref}_frame'][s])})"
                        for s in x["moda"]
                    )
                    print(f"  norm_stats=frame: {per}")
    dense = res["dense_crowd_80"]
    print("dense crowd (80 walkers): baseline", {s: round(m, 1) for s, m in dense["baseline_moda"].items()})
    for label in DENSE_MODELS:
        for folder, e in dense.get(label, {}).items():
            print(f"  two-stage, {label}, {folder}: {against_by_seed(e, 'sc32')}")
    by_seed = [("random filter", res["random_filter_208x368"], "base208"), ("16 scenes x 25", res["scenes_16x25_208x368"], "base208")]
    by_seed += [(name, res[key][f"minus_{label}"], ref) for key, (name, _, _, recipes) in SCENE_COUNTS.items() for label, (ref, _) in recipes.items()]
    by_seed.append(("mirror TTA, 32 x 12", res["mirror_tta"], "plain"))
    for name, entry, ref in by_seed:
        for f in FOLDERS if entry["seeds"] else ():
            for label, e in (("running", entry[f]), ("frame", entry[f].get("norm_stats_frame"))):
                if e:
                    print(f"{name} 208x368 {f} ({label} statistics): {against_by_seed(e, ref)}")
    fs = res["frame_statistics"]
    print("norm_stats=frame, models", fs["models"], "mask IoU", {m: round(v, 3) for m, v in fs["mask_iou_frame"].items()})
    for f in FOLDERS:
        e = fs[f]
        per = ", ".join(f"{m} {e['moda_frame'][m]:.1f} ({interval(d)})" for m, d in e["per_model"].items())
        over = interval(e["over_models"]) if e["over_models"] else "one model: no interval"
        print(f"  {f}: {per}; over models {over}")
    if "pvh_208x368" in res:
        pvh = res["pvh_208x368"]
        print("PVH 208x368 | mask", round(pvh.get("mask_iou", float("nan")), 3))
        for label, e in pvh.get("norm_stats_frame", {}).items():
            m = e["metrics"]
            print(
                f"  norm_stats=frame {label}: {m['moda']:.1f} (P {m['precision']:.1f} R {m['recall']:.1f}) minus running {interval(e['minus_running'])}"
            )
        for label, e in pvh.items():
            if isinstance(e, dict) and "metrics" in e:
                m = e["metrics"]
                print(
                    f"  {label}: {m['moda']:.1f} (P {m['precision']:.1f} R {m['recall']:.1f}) minus base208 "
                    f"{interval(e['minus_base208'])}, minus PVH 144x256 {interval(e['minus_pvh_144x256'])}"
                )


if __name__ == "__main__":
    main()
