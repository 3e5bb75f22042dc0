"""Precision by hardware: ``precision: auto`` is bf16-mixed only where torch's capability checks say
bf16 is native (AMX or AVX512-BF16 on a CPU), 32-true elsewhere; an explicit precision wins, with
a warning where a CPU emulates bf16. The checks are patched both ways at torch's own probes, so
the whole decision path runs; the Trainer a command builds and the bench's case list are checked
under each."""

from __future__ import annotations

import json
import logging

import pytest
import torch
from hydra import compose, initialize_config_module

from pvhdet import hardware
from pvhdet.commands import bench
from pvhdet.commands.build import build_trainer


@pytest.fixture(params=["amx", "avx512_bf16", "avx2"])
def cpu(request, monkeypatch):
    """This CPU made to look like one with AMX, one with AVX512-BF16, or an AVX2-only one."""
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: request.param == "amx")
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: request.param == "avx512_bf16")
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: "AVX512" if request.param == "avx512_bf16" else "AVX2")
    return request.param


def native(cpu: str) -> bool:
    return cpu in ("amx", "avx512_bf16")


def test_auto_is_bf16_only_where_native(cpu):
    choice = hardware.choose_precision("auto", "cpu")
    assert choice.precision == ("bf16-mixed" if native(cpu) else "32-true")
    assert choice.warning is None
    assert hardware.cpu_capability() == {"amx": "AMX", "avx512_bf16": "AVX512_BF16", "avx2": "AVX2"}[cpu]
    assert hardware.cpu_capability() in choice.reason  # the reason names what was found


def test_explicit_precision_wins_and_warns_where_bf16_is_emulated(cpu):
    bf16 = hardware.choose_precision("bf16-mixed", "cpu")
    assert bf16.precision == "bf16-mixed"
    assert (bf16.warning is None) == native(cpu)
    fp32 = hardware.choose_precision("32-true", "cpu")
    assert fp32.precision == "32-true" and fp32.warning is None


def test_no_cuda_device_means_no_native_bf16_there():
    if torch.cuda.is_available():
        pytest.skip("a CUDA device is present")
    assert not hardware.bf16_native("cuda")


@pytest.mark.parametrize("requested", ["auto", "bf16-mixed", "32-true"])
def test_the_built_trainer_runs_in_the_chosen_precision_and_logs_why(cpu, requested, caplog, tmp_path):
    with initialize_config_module("pvhdet.conf", version_base=None):
        cfg = compose("fit", overrides=["experiment=smoke", f"trainer.precision={requested}", f"paths.output_dir={tmp_path}"])
    with caplog.at_level(logging.INFO, logger="pvhdet.hardware"):
        trainer = build_trainer(cfg)
    expected = {"auto": "bf16-mixed" if native(cpu) else "32-true"}.get(requested, requested)
    assert trainer.precision == expected
    assert any(r.levelno == logging.INFO and f"precision {expected}" in r.getMessage() for r in caplog.records)
    warned = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert bool(warned) == (requested == "bf16-mixed" and not native(cpu))


def test_configs_that_said_bf16_now_say_auto():
    """Every experiment and trainer composes to ``auto`` or fp32: none forces bf16 on a CPU that emulates it."""
    with initialize_config_module("pvhdet.conf", version_base=None):
        for experiment in ("cpu_synthetic", "ablation_multiviewx", "paper_wildtrack", "paper_multiviewx"):
            assert compose("fit", overrides=[f"experiment={experiment}"]).trainer.precision == "auto", experiment
        assert compose("fit", overrides=["trainer=gpu"]).trainer.precision == "auto"


def test_bench_leaves_bf16_out_where_emulated_and_names_the_cpu(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: False)
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: False)
    with initialize_config_module("pvhdet.conf", version_base=None):
        cfg = compose(
            "bench", overrides=["cases=[lift_plan,forward_pvh_bf16]", "scales=[cpu]", "stages=[]", "repeats=1", f"out={tmp_path / 'b.json'}"]
        )
    result = bench.main(cfg)
    assert "the bf16 cases and stage rows are left out" in capsys.readouterr().out
    assert [r["case"] for r in result["rows"]] == ["lift_plan"]
    machine = json.loads((tmp_path / "b.json").read_text())["machine"]
    assert machine["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert machine["cores"] >= 1 and machine["cpu"] and machine["bf16_native"] is False
    assert "matmul_bf16_gflops" not in machine["rates"]
