"""The detector and its parts: encoder, lifter, occupancy, fusion, BEV compression, decoder, heads,
losses and post-processing (pure ``nn.Module`` s, no Lightning, no Hydra)."""

from pvhdet.models.builder import build_detector, voxel_grid
from pvhdet.models.detector import MultiviewDetector
from pvhdet.models.parts import Decoder, Encoder, Fusion, Lifter, Occupancy

__all__ = ["Decoder", "Encoder", "Fusion", "Lifter", "MultiviewDetector", "Occupancy", "build_detector", "voxel_grid"]
