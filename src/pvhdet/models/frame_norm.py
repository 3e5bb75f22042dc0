"""Frame statistics: BatchNorm at inference normalised by its input's own statistics.

A BatchNorm layer in eval mode normalises with the running mean and variance it accumulated in
training, which describe the training images. On cameras whose pixels differ from those (another
renderer, real footage: other colours, contrast, noise), the first layers' activations move away
from those statistics and every later layer sees inputs it was not trained on. Normalising instead
by the statistics of the batch at hand (prediction-time BatchNorm: Nado et al. 2020, "Evaluating
prediction-time batch normalization for robustness under covariate shift"; Schneider et al. 2020,
"Improving robustness against common corruptions by covariate shift adaptation") adapts those
layers to the input without labels and without learning anything: nothing is stored, and a batch
normalised this way does not change how the next one is.

:func:`set_frame_statistics` switches every ``nn.BatchNorm2d`` under a module to this rule in
eval mode (training is unchanged; ``FrozenBatchNorm2d`` is not a BatchNorm2d and keeps its
values). The statistics are those of whatever the layer is given, so a caller that wants one
frame's views normalised together, and frames kept apart, gives the layers one frame at a time
(:meth:`pvhdet.models.MultiviewDetector.use_frame_statistics`).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from pvhdet.errors import ConfigError

NORM_STATS = ("running", "frame")  # the values of the commands' ``norm_stats`` option
_FLAG = "_pvhdet_frame_statistics"  # set on each switched BatchNorm2d instance


def _frame_forward(bn: nn.BatchNorm2d, x: torch.Tensor) -> torch.Tensor:
    """``bn`` in eval mode normalised by ``x``'s own per-channel mean and (biased) variance over
    batch and space; its running statistics neither used nor updated. In training, unchanged."""
    if bn.training:
        return nn.BatchNorm2d.forward(bn, x)
    return F.batch_norm(x, None, None, bn.weight, bn.bias, True, 0.0, bn.eps)


def set_frame_statistics(module: nn.Module, enabled: bool = True) -> int:
    """Switch every ``nn.BatchNorm2d`` under ``module`` to frame statistics in eval mode
    (``enabled``) or back to its running statistics; returns how many layers it switched.
    The parameters, buffers and state dict are untouched, so checkpoints load and save as before."""
    layers = [m for m in module.modules() if isinstance(m, nn.BatchNorm2d)]
    for bn in layers:
        if enabled:
            bn.forward = _frame_forward.__get__(bn)  # this instance only; the class keeps its forward
            setattr(bn, _FLAG, True)
        elif getattr(bn, _FLAG, False):
            del bn.forward
            delattr(bn, _FLAG)
    return len(layers)


def uses_frame_statistics(module: nn.Module) -> bool:
    """Whether any BatchNorm2d under ``module`` is switched to frame statistics."""
    return any(getattr(m, _FLAG, False) for m in module.modules())


def wants_frame_statistics(norm_stats: str, option: str = "norm_stats") -> bool:
    """Whether a ``norm_stats`` value asks for frame statistics (``frame``) or not (``running``); a
    ConfigError naming ``option`` for any other value."""
    if norm_stats not in NORM_STATS:
        raise ConfigError(f"{option} must be one of {', '.join(NORM_STATS)}, got {norm_stats!r}")
    return norm_stats == "frame"
