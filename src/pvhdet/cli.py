"""``pvhdet <subcommand> [hydra overrides] [hydra flags]``.

Each subcommand composes its own primary config (``conf/<subcommand>.yaml``) through
``@hydra.main`` (so ``-m`` multiruns, sweeps, ``--cfg job``, ``--help`` and output folders all
work, Hydra's flags in any position among the overrides) and then runs one function. Errors of
the package's own types (bad data, bad config) print one line and exit with status 2; in a
multirun the failed job is reported and the other jobs still run.

Configs: the packaged tree (``pvhdet/conf``, the defaults of an installed package) and, when it
exists, the project's own tree ``./conf`` (or ``$PVHDET_CONF``), whose files add options to the
packaged groups (``conf/experiment/my_run.yaml`` -> ``experiment=my_run``).

Relaunching: while a subcommand runs, ``sys.argv`` reads ``<script> <subcommand> <this job's
overrides>``, so a launcher that re-executes the script per process (Lightning's DDP subprocess
launcher) reruns the same subcommand with the same resolved overrides, also from a multirun job.
``python -m pvhdet``, ``torchrun -m pvhdet`` and ``srun pvhdet`` start every process themselves.
"""

from __future__ import annotations

import importlib
import logging
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import hydra
from hydra._internal.utils import get_args_parser
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, read_write

from pvhdet.errors import PvhdetError

log = logging.getLogger(__name__)
PACKAGE_CONF = Path(__file__).parent / "conf"


@dataclass(frozen=True)
class Command:
    config: str  # primary config in conf/
    target: str  # "module:function" run with the composed config
    help: str
    positional: str | None = None  # a bare first argument is this key's value (`pvhdet collect <dir>`)


COMMANDS: dict[str, Command] = {
    "fit": Command("fit", "pvhdet.commands.fit:main", "train a model, then test it (best checkpoint, or the last without validation)"),
    "validate": Command("validate", "pvhdet.commands.validate:main", "validate a checkpoint: ckpt_path=<file>"),
    "test": Command("test", "pvhdet.commands.test:main", "test a checkpoint (data.split=all: every frame), writing metrics.json, test.txt, gt.txt"),
    "predict": Command("predict", "pvhdet.commands.predict:main", "detections of a checkpoint on every frame of data.root (JSON/CSV + test.txt)"),
    "track": Command("track", "pvhdet.commands.track:main", "track on the ground plane: ckpt_path=<file> or detections=<detections.csv>"),
    "evaluate-tracks": Command(
        "evaluate_tracks", "pvhdet.commands.evaluate_tracks:main", "MOT metrics of tracks: pred=<tracks.csv> gt=<dataset root>"
    ),
    "evaluate": Command("evaluate", "pvhdet.commands.evaluate:main", "score reference-format files: pred=<file> gt=<file> [frames=<file>]"),
    "synth": Command("synth", "pvhdet.commands.synth:main", "render a synthetic dataset: rig=<wildtrack|multiviewx|ring> out=<dir>"),
    "data-check": Command("data_check", "pvhdet.commands.data_check:main", "validate a dataset: data=<wildtrack|multiviewx|generic> data.root=<dir>"),
    "silhouettes": Command("silhouettes", "pvhdet.commands.silhouettes:main", "precompute masks: source=<maskrcnn|background|boxes|learned>"),
    "demo": Command("demo", "pvhdet.commands.demo:main", "synthetic data, CPU training of baseline and PVH, table and figures"),
    "collect": Command(
        "collect", "pvhdet.commands.collect:main", "a sweep's jobs as tables with seed statistics: pvhdet collect <sweep dir>", positional="dir"
    ),
    "power": Command(
        "power",
        "pvhdet.commands.power:main",
        "seeds and test frames for an interval half-width: pvhdet power <pilot sweep> | assume={...}",
        positional="dir",
    ),
    "video": Command(
        "video", "pvhdet.commands.video:main", "a model on your rig's videos: ckpt_path=<file> rig=<dir> videos=<dir> -> detections, tracks, bev.mp4"
    ),
    "export": Command("export", "pvhdet.commands.export:main", "a deployable model for one rig: ckpt_path=<file> [format=onnx|torch] [rig=<dir>]"),
    "bench": Command("bench", "pvhdet.commands.bench:main", "speed/memory benchmark: table + JSON"),
}


def usage() -> str:
    lines = ["usage: pvhdet <subcommand> [hydra overrides] [-m] [--cfg job] [--help]", "", "subcommands:"]
    lines += [f"  {name:<12} {c.help}" for name, c in COMMANDS.items()]
    lines += [
        "",
        "Every subcommand takes Hydra overrides, e.g. `pvhdet fit experiment=cpu_synthetic trainer.max_epochs=3`;",
        "`pvhdet <subcommand> --help` shows its config groups and options. Your own configs: ./conf/<group>/<name>.yaml",
        "(or $PVHDET_CONF) adds options to the packaged groups.",
    ]
    return "\n".join(lines)


def project_conf() -> Path | None:
    """The project's config tree: ``$PVHDET_CONF``, else ``./conf`` when it is a folder."""
    env = os.environ.get("PVHDET_CONF")
    if env:
        if not Path(env).is_dir():
            raise PvhdetError(f"PVHDET_CONF={env} is not a folder")
        return Path(env).resolve()
    local = Path("conf")
    return local.resolve() if local.is_dir() and local.resolve() != PACKAGE_CONF.resolve() else None


def shadowed(project: Path) -> list[str]:
    """Project config files with the path of a packaged one: Hydra takes the packaged file, so
    these would be silently ignored."""
    packaged = {p.relative_to(PACKAGE_CONF) for p in PACKAGE_CONF.rglob("*.yaml")}
    return sorted(str(p.relative_to(project)) for p in project.rglob("*.yaml") if p.relative_to(project) in packaged)


def hydra_argv(tokens: list[str], config_dir: Path | None) -> list[str]:
    """``tokens`` as Hydra's own parser accepts them: its flags first, then the overrides (plain
    argparse refuses overrides on both sides of a flag), plus ``--config-dir <project conf>``.
    Tokens Hydra's parser rejects are passed through unchanged, so Hydra reports them."""
    parser = get_args_parser()
    try:
        args = parser.parse_intermixed_args(tokens)
    except SystemExit:
        return tokens
    overrides, flags, queue = [], [], list(args.overrides)
    for token in tokens:
        if queue and token == queue[0] and not token.startswith("-"):
            overrides.append(queue.pop(0))
        else:
            flags.append(token)
    if config_dir is not None and args.config_dir is None:
        flags += ["--config-dir", str(config_dir)]
    return [*flags, *overrides]


def _resolve(target: str) -> Callable[[DictConfig], object]:
    module, func = target.split(":")
    return getattr(importlib.import_module(module), func)


def relaunch_argv(script: str, command: str) -> list[str]:
    """What a process relaunched for this job must run: the subcommand and the job's own overrides
    (a multirun job's sweep values resolved, no ``-m``). In a multirun job Hydra's ``run.dir`` is
    pointed at the job's folder, which Lightning's DDP launcher gives the processes it starts; a
    ``+sweep=`` override is dropped (its swept values are among the job's overrides already, and
    its ``hydra.mode: MULTIRUN`` would make the relaunched process a sweep of its own)."""
    hc = HydraConfig.get()
    if hc.mode == RunMode.MULTIRUN:
        with read_write(hc.run):
            hc.run.dir = hc.runtime.output_dir
    return [script, command, *(o for o in hc.overrides.task if not o.lstrip("+~").startswith("sweep="))]


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"pvhdet: unknown subcommand {command!r}\n\n{usage()}", file=sys.stderr)
        sys.exit(2)
    spec = COMMANDS[command]
    if spec.positional and rest and "=" not in rest[0] and not rest[0].startswith("-"):
        rest = [f"{spec.positional}={rest[0]}", *rest[1:]]
    script = sys.argv[0]
    try:
        conf = project_conf()
    except PvhdetError as exc:
        print(f"pvhdet {command}: error: {exc}", file=sys.stderr)
        sys.exit(2)

    @hydra.main(config_path="conf", config_name=spec.config, version_base="1.3")
    def run(cfg: DictConfig):
        sys.argv = relaunch_argv(script, command)
        if conf is not None and shadowed(conf):
            log.warning("%s: %s have the names of packaged configs and are ignored; give them other names", conf, ", ".join(shadowed(conf)))
        try:
            return _resolve(spec.target)(cfg)
        except PvhdetError as exc:
            print(f"pvhdet {command}: error: {exc}", file=sys.stderr)
            if HydraConfig.get().mode == RunMode.MULTIRUN:
                raise  # Hydra marks this job failed, runs the others, and reports it at the end
            sys.exit(2)

    sys.argv = [script, *hydra_argv(rest, conf)]
    run()


if __name__ == "__main__":
    main()
