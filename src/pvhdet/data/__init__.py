"""The data layer: dataset formats on disk, silhouette masks, samples and targets, augmentation, the DataModule."""
