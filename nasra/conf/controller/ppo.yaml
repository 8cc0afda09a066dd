# The NASRA policy (TorchRL PPO). Training comes with the PPO issue; keys are added there.
name: ppo
