"""Model parts (encoder, lifter, occupancy, fusion, bev, decoder, heads, losses) and the detector."""

from pvhdet.models.detector import MultiviewDetector

__all__ = ["MultiviewDetector"]
