#!/usr/bin/env bash
# The "PPO + BC init" pipeline of reports/policy/README.md in one command, timed stage by stage:
# 600 reactive-expert episodes, a clone, four DAgger rounds (300 episodes each, beta 0.5, 0.2, 0, 0, each
# followed by a clone on all demos so far), then controller=ppo_bc on all five demo sets.
#   bash scripts/bc_pipeline.sh <out name> [overrides ...]
# Overrides of demos.* (or +demos.*) go to every `nasra demos` call; experiment=, gripper.* and cell.* to every
# command (the demonstrations, the clones and PPO must see the same hand); controller.hparams.bc_* (how to clone)
# to every clone and the final nasra train; the others to the final nasra train.
# replicate=K (K = 1..99; default 0) makes an independent repeat: every demonstration seed moves (x0 by K * 10 000, round r by
# K * 1 000, so no episode is shared with replicate 0 or another K) and the intermediate clones get seed=K.
# With replicate=0 the seeds are those of every pipeline run before 2026-12-20.
# The shipped ppo_bc*.pt were made under the paper's MDP (before 2026-12-17's defaults) and cloned by the likelihood at a
# constant lr (before 2026-12-19's bc_loss=mse, bc_lr_schedule=cosine), so to remake them add $OLD_BC:
#   OLD_BC="controller.hparams.bc_loss=nll controller.hparams.bc_lr_schedule=constant"
#   bash scripts/bc_pipeline.sh w2c experiment=paper_mdp controller.name=ppo_bc_w2c reward.w2=1e-3 seed=6 $OLD_BC
#   bash scripts/bc_pipeline.sh w2r +demos.reactive.release_depth=0.03 controller.name=ppo_bc_w2r reward.w2=1e-3 seed=6 $OLD_BC
# Writes runs/demos/<name>_x{0..4}, runs/train/<name>_bc_r{0..3}, runs/train/<name> and the stage times
# (seconds, wall clock) to runs/train/<name>_times.txt.
set -euo pipefail
[ -d nasra/conf ] || { echo "bc_pipeline.sh: run it from the repository root" >&2; exit 2; }
name=${1:?usage: bash scripts/bc_pipeline.sh <out name> [overrides...]}; shift
demos_args=(); train_args=(); common=(); clone_args=(); rep=0
for a in "$@"; do
  if [[ $a =~ ^replicate=([0-9]{1,2})$ ]]; then rep=$((10#${BASH_REMATCH[1]}))
  elif [[ $a =~ ^replicate= ]]; then echo "bc_pipeline.sh: replicate must be a number 0-99, got '${a#replicate=}'" >&2; exit 2
  elif [[ $a =~ ^\+?demos\. ]]; then demos_args+=("$a")
  elif [[ $a =~ ^(experiment=|gripper\.|cell\.) ]]; then common+=("$a")
  elif [[ $a =~ ^controller\.hparams\.bc_ ]]; then clone_args+=("$a")
  else train_args+=("$a"); fi
done
rep_clone=(); [ "$rep" -eq 0 ] || rep_clone=(seed="$rep")
times=runs/train/${name}_times.txt; mkdir -p runs/train; : > "$times"
stage() { local label=$1; shift; local t0=$SECONDS; "$@"; echo "$label $((SECONDS - t0))" >> "$times"; }
demos=runs/demos/${name}_x0
stage demos_x0 nasra demos "${common[@]}" demos.seed=$((2000000 + rep * 10000)) "${demos_args[@]}" demos.episodes=600 hydra.run.dir="$demos"
stage clone_r0 nasra train controller=bc_dagger "${common[@]}" "${clone_args[@]}" "${rep_clone[@]}" "controller.hparams.demos=[$demos]" hydra.run.dir=runs/train/${name}_bc_r0
betas=(0.5 0.2 0.0 0.0)
for r in 1 2 3 4; do
  stage demos_x$r nasra demos "${common[@]}" "${demos_args[@]}" demos.learner=runs/train/${name}_bc_r$((r - 1)) demos.beta=${betas[r-1]} demos.keep_failed=true \
    demos.episodes=300 demos.seed=$((3000000 + r * 100000 + rep * 1000)) hydra.run.dir=runs/demos/${name}_x$r
  demos="$demos,runs/demos/${name}_x$r"
  if [ "$r" -lt 4 ]; then
    stage clone_r$r nasra train controller=bc_dagger "${common[@]}" "${clone_args[@]}" "${rep_clone[@]}" "controller.hparams.demos=[$demos]" hydra.run.dir=runs/train/${name}_bc_r$r
  fi
done
stage ppo_bc nasra train controller=ppo_bc "${common[@]}" "${clone_args[@]}" "controller.hparams.demos=[$demos]" "${train_args[@]}" hydra.run.dir=runs/train/$name
awk '{s += $2} END {print "total", s}' "$times" >> "$times"
cat "$times"
