"""``pvhdet <subcommand> [hydra overrides]``.

Each subcommand composes its config through ``@hydra.main`` (so ``-m`` multiruns, sweeps,
``--cfg job`` and output folders all work) and then runs one function. Errors of the package's
own types (bad data, bad config) print one line and exit with status 2; in a multirun the failed
job is reported and the other jobs still run.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from pvhdet.errors import PvhdetError

# subcommand -> (config name, "module:function", one-line help)
COMMANDS: dict[str, tuple[str, str, str]] = {
    "fit": ("config", "pvhdet.tasks:fit", "train a model (then test the best checkpoint)"),
    "validate": ("config", "pvhdet.tasks:validate", "validate a checkpoint: ckpt_path=<file>"),
    "test": ("config", "pvhdet.tasks:test", "test a checkpoint, writing metrics.json, test.txt, gt.txt"),
    "predict": ("config", "pvhdet.tasks:predict", "detections of a checkpoint on data.root as JSON/CSV"),
    "evaluate": ("evaluate", "pvhdet.evaluate:main", "score reference-format files: pred=<file> gt=<file>"),
    "synth": ("synth", "pvhdet.data.synthetic.command:main", "render a synthetic dataset: rig=<wildtrack|multiviewx|ring> out=<dir>"),
    "data-check": ("data_check", "pvhdet.data.command:main", "validate a dataset: data=<wildtrack|multiviewx|generic> data.root=<dir>"),
    "silhouettes": ("silhouettes", "pvhdet.silhouettes.command:main", "precompute masks: source=<maskrcnn|background|boxes>"),
    "demo": ("demo", "pvhdet.demo:main", "synthetic data, CPU training of baseline and PVH, table and figures"),
    "bench": ("bench", "pvhdet.bench:main", "speed/memory benchmark: table + JSON"),
}


def usage() -> str:
    lines = ["usage: pvhdet <subcommand> [hydra overrides] [-m]", "", "subcommands:"]
    lines += [f"  {name:<12} {help_}" for name, (_, _, help_) in COMMANDS.items()]
    lines += ["", "Every subcommand takes Hydra overrides, e.g. `pvhdet fit experiment=cpu_synthetic trainer.max_epochs=3`;",
              "`pvhdet <subcommand> --help` shows its config groups and options."]
    return "\n".join(lines)


def _resolve(target: str) -> Callable[[DictConfig], object]:
    module, func = target.split(":")
    return getattr(importlib.import_module(module), func)


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"pvhdet: unknown subcommand {command!r}\n\n{usage()}", file=sys.stderr)
        sys.exit(2)
    config_name, target, _ = COMMANDS[command]
    if not any(a.startswith("task_name=") for a in rest):
        rest.append(f"task_name={command}")

    @hydra.main(config_path="conf", config_name=config_name, version_base="1.3")
    def run(cfg: DictConfig):
        try:
            return _resolve(target)(cfg)
        except PvhdetError as exc:
            print(f"pvhdet {command}: error: {exc}", file=sys.stderr)
            if HydraConfig.get().mode == RunMode.MULTIRUN:
                raise  # Hydra marks this job failed, runs the others, and reports it at the end
            sys.exit(2)

    sys.argv = [f"pvhdet-{command}", *rest]
    run()


if __name__ == "__main__":
    main()
