"""NASRA policy learning with TorchRL (PPO)."""
