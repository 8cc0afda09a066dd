#!/usr/bin/env bash
# Distil a trained state policy (the teacher) into a student that sees only its own perception, by DAgger
# with a privileged teacher (demos.expert=teacher), timed stage by stage:
#   bash scripts/distill_pipeline.sh <out name> <teacher policy> [overrides for every stage ...]
# e.g. bash scripts/distill_pipeline.sh pc reports/policy/ppo_bc_w2c.pt perception=pointcloud experiment=paper_mdp
# (experiment=paper_mdp: that teacher was trained under the paper's MDP, without the regulator lag and action filter)
# Round r = 1..ROUNDS (default 4): the student of round r-1 (round 1: the teacher itself) acts on its own
# observation in EPISODES (default 300) episodes, every step labelled by the teacher from the privileged
# state view (demos.beta=0: the teacher never acts); then a clone that starts from the teacher's weights and
# normalization, on all rounds so far, BC_EPOCHS (default 30) passes at Adam lr BC_LR (default 1e-4: small steps
# from a trained policy; on the first round's labels, 1e-3, the default from scratch, took the first epoch's mean
# |mode - label| from the teacher's 0.020 up to 0.028 and ended at 0.0155, against 0.0144 at 1e-4).
# The clones fit the likelihood at a constant lr (bc_loss=nll, bc_lr_schedule=constant: how pc_student.pt was made, and
# pinned here; the defaults since 2026-12-19 are mse and cosine, not measured for distillation).
# Writes runs/demos/<name>_d<r>, runs/train/<name>_r<r> and the stage times (seconds, wall clock) to
# runs/train/<name>_times.txt.
set -euo pipefail
[ -d nasra/conf ] || { echo "distill_pipeline.sh: run it from the repository root" >&2; exit 2; }
name=${1:?usage: bash scripts/distill_pipeline.sh <out name> <teacher policy> [overrides...]}
teacher=${2:?usage: bash scripts/distill_pipeline.sh <out name> <teacher policy> [overrides...]}; shift 2
[ -f "$teacher" ] || { echo "distill_pipeline.sh: no teacher policy file $teacher" >&2; exit 2; }
rounds=${ROUNDS:-4}; episodes=${EPISODES:-300}; bc_lr=${BC_LR:-1e-4}; bc_epochs=${BC_EPOCHS:-30}
times=runs/train/${name}_times.txt; mkdir -p runs/train; : > "$times"
stage() { local label=$1; shift; local t0=$SECONDS; "$@"; echo "$label $((SECONDS - t0))" >> "$times"; }
learner=$teacher; demos=""
for r in $(seq 1 "$rounds"); do
  stage demos_d$r nasra demos demos.expert=teacher demos.teacher="$teacher" demos.learner="$learner" demos.beta=0.0 \
    demos.keep_failed=true demos.episodes="$episodes" demos.seed=$((4000000 + r * 100000)) "$@" hydra.run.dir=runs/demos/${name}_d$r
  demos="${demos:+$demos,}runs/demos/${name}_d$r"
  stage clone_r$r nasra train controller=bc_dagger controller.name="$name" controller.hparams.init_policy="$teacher" \
    "controller.hparams.demos=[$demos]" controller.hparams.bc_lr="$bc_lr" controller.hparams.bc_epochs="$bc_epochs" \
    controller.hparams.bc_loss=nll controller.hparams.bc_lr_schedule=constant controller.hparams.env_threads=1 "$@" hydra.run.dir=runs/train/${name}_r$r
  learner=runs/train/${name}_r$r/policy.pt
done
awk '{s += $2} END {print "total", s}' "$times" >> "$times"
cat "$times"
