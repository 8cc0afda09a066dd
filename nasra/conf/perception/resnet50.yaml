# The paper's encoder: frozen torchvision ResNet-50 on the overhead RGB-D frame (depth as a 4th input
# channel), its 2048-d latent in the observation (nasra/perception/encoders.py). Needs nasra[vision].
kind: resnet50
width: 224        # the paper's input size
height: 224
weights: null     # a torchvision resnet50 state dict (.pth); null: look in the torch hub cache
pretrained: true  # false: the same frozen network from a seeded random init (no weights needed)
