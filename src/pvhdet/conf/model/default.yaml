# The LightningModule: BEV width, heads, losses, optimiser and schedule, decoding.
bev_channels: 128   # the Z compressor's output: the BEV map the decoder reads
image_heads: true
head_channels: 64   # hidden width of every CenterNet head (TrackTacular: 128)
head_norm: none     # none | instance (TrackTacular: InstanceNorm after the heads' 3x3 conv)
silhouette_head: false  # a per-view person-mask head (img_silhouette) trained on data.mask_targets: the `learned` silhouette source
silhouette_upsample: 1  # that head's grid this many times finer than the encoder's stride (sub-pixel conv; 2: stride 2)
loss: {w_center: 1.0, w_offset: 1.0, w_img_center: 1.0, w_img_foot: 1.0, w_img_silhouette: 1.0, learned_uncertainty: false, image_per_view: false, offset_axes: mean}
optimizer:          # built over the module's parameters
  _target_: torch.optim.Adam
  _partial_: true
  lr: 1.0e-3
  weight_decay: 1.0e-4
scheduler:          # stepped every optimiser step; its total_steps is the run's length
  _target_: torch.optim.lr_scheduler.OneCycleLR
  _partial_: true
  max_lr: ${model.optimizer.lr}   # the one-cycle peak
  pct_start: 0.3
decode: {k: 100, threshold: 0.4, nms_kernel: 3}
threshold_m: 0.5    # MODA match distance
compile: false      # torch.compile the detector
