"""Helpers of the model-part tests: relative error, gradients that reach a parameter."""

from __future__ import annotations

import torch


def relative_error(a: torch.Tensor, b: torch.Tensor) -> float:
    return ((a.float() - b.float()).norm() / b.float().norm()).item()


def assert_grad_reaches(param: torch.nn.Parameter) -> None:
    assert param.grad is not None
    assert torch.isfinite(param.grad).all()
    assert param.grad.abs().sum() > 0
