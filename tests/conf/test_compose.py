"""Every packaged experiment, every option of every config group and every job of every sweep composes."""

from __future__ import annotations

import pytest
from hydra.types import RunMode
from omegaconf import OmegaConf

from pvhdet.commands.jobs import NOT_RESULTS
from tests.helpers import CONF, compose_cfg

EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_every_experiment_composes(experiment):
    cfg = compose_cfg([f"experiment={experiment}"])
    assert cfg.data._target_.endswith("MultiviewDataModule")
    h, w = cfg.data.input_size
    assert h % 16 == 0 and w % 16 == 0


@pytest.mark.parametrize("group", ["data", "encoder", "lifter", "occupancy", "fusion", "decoder", "trainer", "logger"])
def test_every_group_option_composes(group):
    for option in sorted(p.stem for p in (CONF / group).glob("*.yaml")):
        cfg = compose_cfg([f"{group}={option}"])
        assert cfg[group] is not None


def sweep_jobs(sweep: str, experiment: str) -> list[list[str]]:
    """The overrides of every job of ``+sweep=<sweep>`` (its sweeper params' cartesian product)."""
    params = OmegaConf.load(CONF / "sweep" / f"{sweep}.yaml").hydra.sweeper.params
    jobs = [[f"experiment={experiment}", f"+sweep={sweep}"]]
    for key, values in params.items():
        jobs = [[*job, f"{key}={value}"] for job in jobs for value in str(values).split(",")]
    return jobs


SWEEPS = sorted(p.stem for p in (CONF / "sweep").glob("*.yaml") if p.stem != "base")


@pytest.mark.parametrize("sweep", SWEEPS)
def test_every_sweep_job_composes_named_by_what_changes_results(sweep):
    for job in sweep_jobs(sweep, "evidence_multiviewx"):
        cfg = compose_cfg(job)
        assert cfg.hydra.sweep.subdir == cfg.hydra.job.override_dirname and cfg.hydra.mode == RunMode.MULTIRUN
        # The keys left out of job folder names are those the job record ignores too.
        excluded = set(cfg.hydra.job.config.override_dirname.exclude_keys) - {"sweep"}
        assert all(any(k == n or k.startswith(f"{n}.") for n in NOT_RESULTS) for k in excluded), excluded


def test_the_condition_sweeps_change_what_they_name():
    for job in sweep_jobs("density", "evidence_multiviewx"):
        cfg = compose_cfg(job)
        people = cfg.data.synth.num_people
        # Each density is rendered into its own folder (and its test scenes beside it, pvhdet.simulator.held_out).
        assert cfg.data.root.endswith(f"synthetic_multiviewx_{people}people")
    views = {job[-1]: compose_cfg(job).data.views for job in sweep_jobs("cameras", "evidence_multiviewx")}
    assert set(views) == {"+cameras=half", "+cameras=two"}
    assert len(views["+cameras=half"]) == 3 and set(views["+cameras=two"]) < set(views["+cameras=half"]) < set(range(6))
    masks = {job[-1]: compose_cfg(job).data for job in sweep_jobs("masks", "evidence_multiviewx")}
    assert (masks["+masks=rendered"].silhouettes, masks["+masks=rendered"].mask_errors) == ("rendered", None)
    assert (masks["+masks=background"].silhouettes, masks["+masks=background"].mask_errors) == ("background", None)
    default = compose_cfg(["experiment=evidence_multiviewx"])  # the default condition: every camera, maskrcnn_like, 40 walkers
    assert (default.data.views, default.data.mask_errors, default.data.synth.num_people) == (None, "maskrcnn_like", 40)
    # Trained on folder 0 (the seed-0 clip's first 360 frames), tested on every held-out scene.
    assert default.data.split == "folders" and default.data.max_frames == 360
    assert default.data.test_folders == list(range(1, len(default.data.synth.test_seeds) + 1))
    assert default.data.synth.seed not in default.data.synth.test_seeds


def test_a_sweep_composes_with_the_submitit_slurm_launcher():
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="hydra-submitit-launcher is not installed (pip install 'pvhdet[slurm]')")
    cfg = compose_cfg(
        [
            *sweep_jobs("fusion", "evidence_multiviewx")[0],
            "hydra/launcher=submitit_slurm",
            "hydra.launcher.partition=gpu",
            "hydra.launcher.gpus_per_node=1",
        ]
    )
    assert cfg.hydra.launcher._target_ == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert cfg.hydra.launcher.partition == "gpu" and cfg.hydra.launcher.gpus_per_node == 1
    assert compose_cfg(["+sweep=fusion"]).hydra.launcher._target_ == "hydra._internal.core_plugins.basic_launcher.BasicLauncher"  # the default


def test_transfer_wildtrack_is_the_transfer_recipe_on_the_wildtrack_rig_with_walkers_of_its_own():
    base = compose_cfg(["experiment=transfer_multiviewx"])
    cfg = compose_cfg(["experiment=transfer_wildtrack"])
    assert (cfg.data.format, cfg.data.num_views, cfg.data.synth.rig) == ("wildtrack", 7, "wildtrack")
    assert cfg.data.synth.num_people == 24  # simulated walkers, so the 8 scenes do not repeat the annotated paths
    randomize = OmegaConf.to_container(cfg.data.synth.randomize)
    assert randomize.pop("_target_").endswith("DomainRandomization") and all(randomize.values())
    for key in ("photometric", "split", "test_folders", "val_fraction", "input_size", "mask_errors"):
        assert cfg.data[key] == base.data[key], key
    assert (cfg.data.synth.count, cfg.data.synth.frames) == (base.data.synth.count, base.data.synth.frames)
    assert cfg.model == base.model and cfg.trainer == base.trainer and cfg.grid == base.grid
    assert cfg.data.root != base.data.root


def test_transfer_multiviewx_32x12_changes_only_the_scenes_and_the_input_size():
    base = compose_cfg(["experiment=transfer_multiviewx"])
    cfg = compose_cfg(["experiment=transfer_multiviewx_32x12"])
    # 32 scenes of 12 frames, scene 31 held out: 31 x 12 = 372 training frames against 7 x 50 = 350.
    assert (cfg.data.synth.count, cfg.data.synth.frames, cfg.data.synth.seed) == (32, 12, 200)
    assert (cfg.data.synth.count - 1) * cfg.data.synth.frames == 372 and cfg.data.test_folders == [-1]
    assert list(cfg.data.input_size) == [208, 368] and cfg.data.root != base.data.root
    for key in ("photometric", "split", "val_fraction", "mask_errors", "format"):
        assert cfg.data[key] == base.data[key], key
    assert OmegaConf.to_container(cfg.data.synth.randomize) == OmegaConf.to_container(base.data.synth.randomize)
    assert cfg.model == base.model and cfg.trainer == base.trainer and cfg.grid == base.grid


def test_transfer_multiviewx_32x25_is_the_32x12_recipe_at_25_frames_a_scene():
    base = compose_cfg(["experiment=transfer_multiviewx_32x12"])
    cfg = compose_cfg(["experiment=transfer_multiviewx_32x25"])
    # the same 32 scene seeds, each 25 frames long: 31 x 25 = 775 training frames, scene 31 held out
    assert (cfg.data.synth.count, cfg.data.synth.frames, cfg.data.synth.seed) == (32, 25, 200)
    assert (cfg.data.synth.count - 1) * cfg.data.synth.frames == 775 and cfg.data.root != base.data.root
    changed = {"root", "synth"}
    assert {k: v for k, v in cfg.data.items() if k not in changed} == {k: v for k, v in base.data.items() if k not in changed}
    assert {k: v for k, v in cfg.data.synth.items() if k != "frames"} == {k: v for k, v in base.data.synth.items() if k != "frames"}
    assert cfg.model == base.model and cfg.trainer == base.trainer and cfg.grid == base.grid
