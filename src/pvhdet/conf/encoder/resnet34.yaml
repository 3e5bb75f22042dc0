# resnet18.yaml with a ResNet-34 trunk.
defaults:
  - resnet18
  - _self_
depth: 34
