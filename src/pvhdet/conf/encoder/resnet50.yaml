# resnet18.yaml with a ResNet-50 trunk.
defaults:
  - resnet18
  - _self_
depth: 50
