# The DataModule's options, the base every data config inherits (a dataset config names its
# format, cameras and where it lives). Not a dataset itself: `format` and `root` are required.
_target_: pvhdet.data.datamodule.MultiviewDataModule
root: ???                  # the dataset folder, or a list of folders alike (same grid and cameras; frame ids k*100000 + frame)
format: ???                # wildtrack | multiviewx | generic (reads <root>/dataset.yaml)
num_views: null            # checked against the dataset's cameras (null: whatever it has)
input_size: [720, 1280]    # network input H x W (multiples of 16)
bev_cell: ${grid.cell}     # the grid config's (conf/grid): set grid.cell, not this
split: holdout             # holdout: first train_fraction train, rest test (in each folder) | all: every frame is test | folders: test_folders are test, the others train
test_folders: [-1]         # split=folders: the held-out folders (indices into the folders, negative from the end)
train_fraction: 0.9
val_fraction: 0.1          # of the training frames, held out to pick the best checkpoint (0: none)
max_frames: null
batch_size: 1
num_workers: 2
augment: true
scale_range: [0.8, 1.2]    # per-view resize, then a random crop back to input_size
world_shift_cells: 0.0     # one world shift per sample, uniform +- this many positionID cells
silhouettes: maskrcnn      # silhouettes/<source>/ for the occupancy volume (null: none)
mask_errors: null          # maskrcnn_like: degrade clean masks at load time (see README)
mask_targets: rendered     # the masks a silhouette head (model.silhouette_head) is trained against
photometric: null          # per-view exposure/colour/blur/noise/JPEG on training images: default | strong | strong_random_filter | {noise: 0.03, ...} (README)
bev_sigma_cells: 1.0       # BEV target Gaussian, cells
image_sigma: 1.0           # image-view target Gaussians, feature pixels
max_objects: 128
seed: ${seed}
synth: null                # synthetic data: the `pvhdet synth` options that render root (count: K datasets root/rig_000..)
views: null                # a subset of the rig's cameras, e.g. [1, 3, 5] (null: all; see conf/cameras)
