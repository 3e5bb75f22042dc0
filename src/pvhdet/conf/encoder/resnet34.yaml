# EarlyBird-style ResNet encoder: layers 1-3, upsample-and-concatenate fusion, stride 4.
_target_: pvhdet.models.encoder.ResNetEncoder
depth: 34
pretrained: none   # imagenet | none | /path/to/resnet.pth
out_channels: 128
