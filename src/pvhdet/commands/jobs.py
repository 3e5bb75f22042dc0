"""A sweep job's record: the small text files that make a finished job reproducible and skippable.

A finished job of ``pvhdet fit -m`` leaves, beside its checkpoints and logs, three small files
that are all :mod:`pvhdet.commands.collect` reads (:data:`RESULT_FILES`; commit these, nothing
else, to publish a sweep):

- ``job.json``: the job's overrides (sorted, without ``+sweep=`` and :data:`NOT_RESULTS`), its
  config-group choices, its resolved config without the keys that do not change a result (:data:`NOT_RESULTS`: paths,
  data folders, loader workers, progress bars), its wall time, whether it resumed, the machine;
- ``metrics.json``: MODA, MODP, precision, recall, TP / FP / FN / N_gt of the test;
- ``per_frame.csv``: each test frame's TP, FP, FN, N_gt, MODP sum and predictions.

Optionally, ``track_metrics.json`` (:data:`TRACK_METRICS`): the MOT metrics of the job's test
detections, from ``pvhdet track detections=<job>/detections.csv data=<its test data>`` (run
into a folder of its own, so the job's log stays) copied into the job folder; ``collect`` adds
its MOTA and IDF1 to the job's row.

A job is done when all three exist and ``job.json`` records the config the job would run now; a
folder that holds another config's finished job is an error (the rerun went to the wrong folder).

A **condition job** is a finished job's checkpoint tested on other data (``pvhdet test
condition={<name>:<value>}``, for example the realistic frames): its ``job.json`` is the trained
job's record with the condition added to its overrides (so ``collect`` sees one more axis) and
the test's own overrides and data config under ``tested`` (:func:`condition_record`).
"""

from __future__ import annotations

import json
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pvhdet.atomic import write_bytes_atomic
from pvhdet.errors import ConfigError

JOB = "job.json"
RESULT_FILES = (JOB, "metrics.json", "per_frame.csv")
TRACK_METRICS = "track_metrics.json"  # optional: the tracking scores of the job's test detections
# Keys of the resolved config that do not change a job's result: where the data is on this machine
# (the data itself is fixed by data.synth, or is the dataset the experiment names), how many
# processes load or render it, progress output, and ckpt_path (which a resumed job sets to
# "last"). The folders under paths (output, data, root) are recorded by name, not by value
# (:func:`result_config`). The sweeps' override_dirname.exclude_keys (conf/sweep/base.yaml)
# leave the same keys out of job folder names.
NOT_RESULTS = (
    "paths", "ckpt_path", "data.root", "data.num_workers", "data.synth.workers", "data.synth.progress",
    "trainer.enable_progress_bar", "callbacks.progress",
)  # fmt: skip


def result_config(cfg: DictConfig) -> dict:
    """The resolved ``cfg`` without :data:`NOT_RESULTS`, each folder of ``paths`` resolved to its
    name (``<paths.output_dir>/checkpoints``): what decides the job's result, on any machine."""
    named = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
    for key in named.get("paths", {}):
        named.paths[key] = f"<paths.{key}>"
    config = OmegaConf.to_container(named, resolve=True)
    for key in NOT_RESULTS:
        *parents, leaf = key.split(".")
        node = config
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(leaf, None)
    return config


def changes_results(override: str) -> bool:
    """Whether a command-line override can change a result: not ``+sweep=`` nor a :data:`NOT_RESULTS` key."""
    key = override.lstrip("+~").split("=", 1)[0]
    return key != "sweep" and not any(key == k or key.startswith(f"{k}.") for k in NOT_RESULTS)


def job_record(cfg: DictConfig) -> dict:
    """What identifies the running Hydra job: overrides (those that can change a result),
    config-group choices and result config."""
    hydra_cfg = HydraConfig.get()
    overrides = sorted(o for o in hydra_cfg.overrides.task if changes_results(o))
    choices = {k: str(v) for k, v in hydra_cfg.runtime.choices.items() if not k.startswith("hydra/") and k != "sweep"}
    return {"overrides": overrides, "choices": choices, "config": result_config(cfg)}


def job_axes(job: dict) -> dict[str, str]:
    """A finished job's axes: its config-group choices, then its overrides (``+``/``~`` dropped)."""
    axes = dict(job["choices"])
    axes |= dict(o.lstrip("+~").split("=", 1) for o in job["overrides"] if "=" in o)
    return axes


def parse_condition(condition: object) -> dict[str, str]:
    """A command's ``condition`` option as {name: value}: a mapping (``condition={cameras:half}``)
    or ``name=value[,name=value]`` (quoted for Hydra). ConfigError for anything else."""
    if isinstance(condition, DictConfig):
        condition = OmegaConf.to_container(condition)
    if isinstance(condition, str) and condition:
        parts = [part.split("=", 1) for part in condition.split(",")]
        if all(len(p) == 2 for p in parts):
            condition = dict(parts)
    if not isinstance(condition, dict) or not condition:
        raise ConfigError(f"condition={condition!r}: expected {{<name>:<value>}}, e.g. condition={{domain:multiviewx_houyz_dev}}")
    return {str(k): "" if v is None else str(v) for k, v in condition.items()}


def trained_job(ckpt: Path) -> dict:
    """The finished sweep job whose checkpoint ``ckpt`` is (``<job>/checkpoints/<file>.ckpt``): its
    ``job.json``. ConfigError naming the file where there is none."""
    folder = ckpt.resolve().parent.parent
    job = read_job(folder)
    if job is None or "config" not in job:
        raise ConfigError(
            f"{ckpt}: a condition test needs a checkpoint of a finished `pvhdet fit -m` job "
            f"(<job>/checkpoints/<file>.ckpt beside <job>/{JOB}); {folder / JOB} is missing or records no config"
        )
    return job


def condition_record(trained: dict, condition: dict[str, str], tested: dict, checkpoint: str) -> dict:
    """The record of a condition job (module docstring): ``trained``'s overrides plus one
    ``<name>=<value>`` per entry of ``condition`` (:func:`parse_condition`; names that are not axes
    of the trained job yet), its choices and config, and ``tested``'s (a :func:`job_record` of the
    test) overrides and data config, with the ``checkpoint`` tested."""
    axes = job_axes(trained)
    for name, value in condition.items():
        if not name.isidentifier() or not value:
            raise ConfigError(f"condition: {name!r}: {value!r} is not <name>: <value> (e.g. condition={{domain:multiviewx_houyz_dev}})")
        if name in axes:
            raise ConfigError(f"condition: {name} is already an axis of the trained job ({checkpoint}); name the condition otherwise")
    added = [f"{name}={value}" for name, value in condition.items()]
    test = {"overrides": tested["overrides"], "data": tested["config"].get("data"), "checkpoint": checkpoint}
    return {"overrides": sorted([*trained["overrides"], *added]), "choices": trained["choices"], "config": trained["config"], "tested": test}


def _flat(tree, prefix: str = "") -> dict[str, object]:
    if isinstance(tree, dict):
        return {k: v for key, value in tree.items() for k, v in _flat(value, f"{prefix}{key}.").items()}
    return {prefix.rstrip("."): tree}


def differing_keys(a: dict, b: dict) -> list[str]:
    """The dotted keys whose values differ between two nested dicts (or exist in one only)."""
    fa, fb = _flat(a), _flat(b)
    return sorted(k for k in fa.keys() | fb.keys() if fa.get(k, "<absent>") != fb.get(k, "<absent>"))


def finished(folder: Path, record: dict) -> bool:
    """Whether ``folder`` holds the finished job ``record`` (:func:`job_record`): every result file
    exists and ``job.json`` records the same result config. ConfigError naming the folder and the
    differing keys where it holds a finished job of another config."""
    if not all((folder / name).is_file() for name in RESULT_FILES):
        return False
    recorded = json.loads((folder / JOB).read_text())
    if "config" not in recorded:
        raise ConfigError(
            f"{folder / JOB} records no config (written by an older pvhdet): cannot tell whether it is this job; move the folder away to rerun it"
        )
    differ = differing_keys(recorded["config"], record["config"])
    if differ:
        shown = ", ".join(differ[:5]) + (f" and {len(differ) - 5} more" if len(differ) > 5 else "")
        raise ConfigError(
            f"{folder} holds a finished job of another config (differs in {shown}); rerun with its config or use another hydra.sweep.dir"
        )
    return True


def write_job(folder: Path, record: dict, wall_s: float, resumed: bool, machine: dict) -> None:
    """Write ``job.json`` (atomically: it marks the job done): the record plus the wall time of this
    sitting, whether it resumed, the machine."""
    job = {**record, "wall_s": round(wall_s, 1), "resumed": resumed, "machine": machine}
    write_bytes_atomic(folder / JOB, (json.dumps(job, indent=2) + "\n").encode())


def read_job(folder: Path) -> dict | None:
    """A job folder's ``job.json``, or None where there is none (the job has not finished)."""
    path = folder / JOB
    return json.loads(path.read_text()) if path.is_file() else None
