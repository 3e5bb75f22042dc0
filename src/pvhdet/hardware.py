"""The machine a run lands on, and the numeric precision it should train and infer in.

bf16 pays only where the hardware computes it natively: CUDA devices that support it, and CPUs
with AMX or AVX512-BF16. Elsewhere (an AVX2-only CPU, say) torch emulates bf16 and is about 100x
slower than fp32, so ``precision: auto``, the default of every config that would otherwise say
bf16-mixed, means bf16-mixed where bf16 is native and 32-true everywhere else. An explicit
precision is kept, with a warning when it asks a CPU for bf16 that the CPU emulates.

The CPU's capabilities come from torch's own checks (``torch.backends.cpu.get_cpu_capability``
and the ``torch.cpu._is_*_supported`` probes that torch's kernels dispatch on)."""

from __future__ import annotations

import logging
import os
import platform
from dataclasses import asdict, dataclass
from pathlib import Path

import torch

log = logging.getLogger(__name__)

AUTO = "auto"


def _cpu_probe(name: str) -> bool:
    probe = getattr(torch.cpu, name, None)  # private in torch; absent in old releases
    return bool(probe()) if probe is not None else False


def cpu_bf16_native() -> bool:
    """Whether this CPU computes bf16 natively (AMX tiles or AVX512-BF16), by torch's checks."""
    return _cpu_probe("_is_amx_tile_supported") or _cpu_probe("_is_avx512_bf16_supported")


def cpu_capability() -> str:
    """The CPU's widest vector capability as torch sees it: ``AMX``, ``AVX512_BF16``, or what
    ``torch.backends.cpu.get_cpu_capability()`` reports (``AVX512``, ``AVX2``, ``DEFAULT``, ...)."""
    if _cpu_probe("_is_amx_tile_supported"):
        return "AMX"
    if _cpu_probe("_is_avx512_bf16_supported"):
        return "AVX512_BF16"
    return torch.backends.cpu.get_cpu_capability()


def cpu_model() -> str:
    """The CPU's marketing name (``model name`` of /proc/cpuinfo on Linux), else what
    :mod:`platform` knows."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text(errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def cpu_cores() -> int:
    """The cores this process may run on (its affinity mask where the OS has one)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def bf16_native(device: str) -> bool:
    """Whether ``device`` (``cpu`` or ``cuda[:i]``) computes bf16 natively."""
    if device.startswith("cuda"):
        if not torch.cuda.is_available():
            return False
        try:
            return torch.cuda.is_bf16_supported(including_emulation=False)
        except TypeError:  # torch < 2.3 has no emulation argument and counts native support only
            return torch.cuda.is_bf16_supported()
    return cpu_bf16_native()


def describe(device: str) -> dict:
    """The machine beside a timing: host, CPU model, capability and cores, torch and its threads,
    the device (and the GPU's name), and whether bf16 is native there."""
    info = {
        "host": platform.node(),
        "cpu": cpu_model(),
        "cpu_capability": cpu_capability(),
        "cores": cpu_cores(),
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "device": device,
        "bf16_native": bf16_native(device),
    }
    if device.startswith("cuda"):
        info["gpu"] = torch.cuda.get_device_name(device)
    return info


def machine_line(device: str = "cpu") -> str:
    """One line naming the machine, for logs and tables: ``AMD EPYC (AVX2, 2 cores)``."""
    if device.startswith("cuda") and torch.cuda.is_available():
        return torch.cuda.get_device_name(device)
    return f"{cpu_model()} ({cpu_capability()}, {cpu_cores()} cores)"


@dataclass(frozen=True)
class PrecisionChoice:
    """The precision a run uses (a Lightning ``Trainer(precision=...)`` value), what was asked
    for, why, and a warning where the choice is known to be slow."""

    precision: str
    requested: str
    reason: str
    warning: str | None = None

    def record(self) -> dict:
        return asdict(self)


def device_of(accelerator: str) -> str:
    """The device kind a Lightning ``accelerator`` value runs on: ``cuda`` or ``cpu``."""
    accelerator = str(accelerator).lower()
    if accelerator in ("gpu", "cuda"):
        return "cuda"
    if accelerator == AUTO:
        return "cuda" if torch.cuda.is_available() else "cpu"
    return "cpu"


def choose_precision(requested: str | int, accelerator: str) -> PrecisionChoice:
    """The precision of a run on ``accelerator`` (``cpu``, ``gpu``, ``cuda``, ``auto``).

    ``requested="auto"``: bf16-mixed where :func:`bf16_native` holds on that device, else 32-true.
    Any other value is returned as it is; a bf16 request on a CPU that emulates bf16 carries a
    warning (it runs, about 100x slower than fp32)."""
    requested = str(requested)
    device = device_of(accelerator)
    where = machine_line(device)
    native = bf16_native(device)
    if requested == AUTO:
        if native:
            return PrecisionChoice("bf16-mixed", requested, f"auto: bf16 is native on {where}")
        return PrecisionChoice("32-true", requested, f"auto: bf16 is not native on {where} (emulated, far slower than fp32)")
    reason = f"set explicitly (trainer.precision={requested})"
    if requested.startswith("bf16") and device == "cpu" and not native:
        warning = f"trainer.precision={requested} on {where}: this CPU emulates bf16, about 100x slower than fp32; precision=auto would use 32-true"
        return PrecisionChoice(requested, requested, reason, warning)
    return PrecisionChoice(requested, requested, reason)


def log_choice(choice: PrecisionChoice) -> None:
    """Log the choice at the start of a run (a warning, where it has one, as a warning)."""
    log.info("precision %s: %s", choice.precision, choice.reason)
    if choice.warning:
        log.warning(choice.warning)
