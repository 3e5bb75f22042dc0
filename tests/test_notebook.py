"""The heatmap inspection notebook runs top to bottom on a smoke checkpoint."""

from __future__ import annotations

import os

from tests.helpers import REPO as ROOT


def test_notebook_runs_top_to_bottom(smoke_run, data_dir, tmp_path):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(ROOT / "notebooks" / "inspect_heatmaps.ipynb", as_version=4)
    os.environ.update(
        PVHDET_CKPT=str(smoke_run / "checkpoints" / "last.ckpt"), PVHDET_DATA_ROOT=str(data_dir / "smoke_ring"), PVHDET_FIG_DIR=str(tmp_path)
    )
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "mean per-frame MODA" in outputs
    assert {p.name for p in tmp_path.glob("*.png")} >= {"views.png", "occupancy.png", "bev.png"}
