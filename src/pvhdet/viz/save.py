"""Writing a finished figure: the one way every figure of :mod:`pvhdet.viz` reaches disk."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure


def save_figure(fig: Figure, path: Path, title: str | None = None, dpi: int = 110) -> Path:
    """Give ``fig`` its ``title`` (if any), lay it out tightly and write it to ``path`` (folders made)."""
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
