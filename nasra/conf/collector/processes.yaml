# @package controller.hparams.collector
# TorchRL's multi-process collector (Collector(backend="process"), a MultiSyncCollector): the num_envs envs split
# over num_collectors local processes, each a TorchRL Collector with its own copy of the actor, in sync (every
# PPO batch is on-policy: the weights go out before each batch); the default. Each process runs its own inference while the
# others step physics, and they meet once a batch rather than once a step (nasra bench measures it against
# collector=local). The observation normalizer is averaged over the processes after each batch.
kind: processes
num_collectors: 2        # processes (must divide controller.hparams.num_envs)
env_threads: 1           # env threads of each process (null: controller.hparams.env_threads); 1 per core is the fit
