# ResNet-18 on the BEV map with a deformable-convolution upsampling path, output at BEV size.
_target_: pvhdet.models.decoder.ResNetBEVDecoder
_partial_: true   # input channels come from the Z compressor
out_channels: 128
pretrained: none
frozen_bn: false   # layer1-3 BatchNorms fixed at their loaded values (the paper recipe: true, as TrackTacular)
width: 64          # layer1 channels (torchvision 64, doubled per layer); other widths need pretrained: none
