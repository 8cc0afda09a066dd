# @package controller.hparams.collector
# TorchRL's RayCollector (torchrl.collectors.distributed; pip install 'nasra[dist]'): num_collectors
# remote TorchRL Collectors on a Ray cluster, each stepping its own batched env of num_envs envs, in
# sync (every PPO batch is on-policy: frames_per_batch / num_collectors frames from each). Weights go
# out before each batch; the observation normalizer is averaged over the collectors after it.
kind: ray
num_collectors: 2        # remote collectors (frames_per_batch must be a multiple of num_collectors x num_envs)
cpus_per_collector: 1    # CPUs each reserves on the cluster (its env steps with env_threads threads)
address: null            # host:port, ray://host:10001 or auto; null: RAY_ADDRESS, else this machine's `ray start` cluster, else a new local Ray
