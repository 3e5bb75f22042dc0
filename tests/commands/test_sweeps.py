"""The ablation multiruns at smoke size and the collector of their tables."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from tests.helpers import REPO as ROOT
from tests.helpers import run_cli as run


def smoke_overrides(data_dir: Path) -> list[str]:
    """experiment=smoke's settings as overrides, so an ablation experiment runs at smoke size."""
    smoke = OmegaConf.to_container(OmegaConf.load(ROOT / "src/pvhdet/conf/experiment/smoke.yaml"), resolve=False)
    flat = []

    def hydra_value(value) -> str:  # Hydra's override grammar: {k:v,...}, [a,b], null, true
        if isinstance(value, dict):
            return "{" + ",".join(f"{k}:{hydra_value(v)}" for k, v in value.items()) + "}"
        if isinstance(value, list):
            return "[" + ",".join(hydra_value(v) for v in value) + "]"
        return "null" if value is None else str(value).lower() if isinstance(value, bool) else str(value)

    def walk(node: dict, prefix: str) -> None:
        for key, value in node.items():
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")
            else:
                flat.append(f"++{prefix}{key}={hydra_value(value)}")  # ++: set, adding the key if new

    walk({k: v for k, v in smoke.items() if k != "defaults"}, "")
    return ["data=synthetic_ring", *flat, f"paths.data_dir={data_dir}", "test_after_fit=true"]


@pytest.mark.parametrize("experiment,rows", [("ablation_fusion", 5), ("ablation_hull", 2)])
def test_ablation_multirun_and_collector(experiment, rows, data_dir, tmp_path):
    sweep = tmp_path / "sweep"
    run(["fit", "-m", f"experiment={experiment}", *smoke_overrides(data_dir), f"hydra.sweep.dir={sweep}"], timeout=1500)
    assert len(list(sweep.glob("*/metrics.json"))) == rows
    proc = subprocess.run([sys.executable, str(ROOT / "experiments" / "collect.py"), str(sweep)], capture_output=True, text=True, check=True)
    table = [line for line in proc.stdout.splitlines() if line.startswith("| ") and "MODA" not in line]
    assert len(table) == rows
    first = "Baseline" if experiment == "ablation_fusion" else "+VH"
    assert table[0].startswith(f"| {first} |")
    assert (sweep / "ablation.png").is_file() and (sweep / "tables.md").is_file()
