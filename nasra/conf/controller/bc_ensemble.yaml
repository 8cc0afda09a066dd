# "BC ensemble" (a probe, session 26): the mean action of several cloned policies, e.g. the final clones of independent
# scripts/bc_pipeline.sh replicates: `nasra eval controller=bc_ensemble controller.checkpoints=[a.pt,b.pt,c.pt]`.
_target_: nasra.rl.policy.EnsembleController
name: bc_ensemble
checkpoints: []        # two or more policy files, training run dirs or MLflow run ids (as ppo's controller.checkpoint)
deterministic: true    # every member acts with its distribution's mode
