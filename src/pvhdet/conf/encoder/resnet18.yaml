# EarlyBird-style ResNet encoder: layers 1-3, upsample-and-concatenate fusion, stride 4.
_target_: pvhdet.models.encoder.ResNetEncoder
depth: 18
pretrained: none   # imagenet | none | /path/to/resnet.pth
out_channels: 128
frozen_bn: false   # BatchNorms of the ResNet trunk fixed at their loaded values (the paper recipe: true)
checkpoint: false  # recompute the trunk in backward: less training memory, one more trunk forward
width: 64          # layer1 channels (torchvision 64, doubled per layer); other widths need pretrained: none
