"""Figures: BEV heatmaps and localisation maps, per-view overlays, the occupancy volume, trajectories, ablations.

Figures are drawn on ``matplotlib.figure.Figure`` objects and saved as PNG; importing this
package never selects a matplotlib backend for the caller (a notebook keeps its own)."""

from pvhdet.viz.ablation import ablation_figure, conditions_figure
from pvhdet.viz.bev import comparison_figure, ground_truth_map, localisation_map
from pvhdet.viz.occupancy import occupancy_figure
from pvhdet.viz.tracks import trajectories, trajectories_figure
from pvhdet.viz.views import views_figure

__all__ = [
    "ablation_figure",
    "comparison_figure",
    "conditions_figure",
    "ground_truth_map",
    "localisation_map",
    "occupancy_figure",
    "trajectories",
    "trajectories_figure",
    "views_figure",
]
