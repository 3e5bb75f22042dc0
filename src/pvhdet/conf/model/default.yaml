# The LightningModule: BEV width, heads, losses, optimiser (Adam + one-cycle), decoding.
bev_channels: 128
image_heads: true
loss: {w_center: 1.0, w_offset: 1.0, w_img_center: 1.0, w_img_foot: 1.0}
lr: 1.0e-3          # one-cycle peak
weight_decay: 1.0e-4
pct_start: 0.3
decode: {k: 100, threshold: 0.4, nms_kernel: 3}
threshold_m: 0.5    # MODA match distance
compile: false      # torch.compile the detector
