"""Fork a training checkpoint with the gripper's or the arm's exploration widened, or its reverse frontier moved, for
`nasra train ... resume=<dir>`:

    python scripts/fork_checkpoint.py <checkpoint.pt> <new run dir> [--gripper-log-std 0.0] [--arm-log-std -0.7]
        [--reverse-frontier 0.25]

writes <new run dir>/checkpoints/last.pt: the same checkpoint (critic, optimizer, normalizer, RNG, frames, curriculum) with
the actor's log std (before tanh) of alpha (and closure, decoupled), or of the six arm entries, set to the value, still
learned after (nasra.rl.models.set_gripper_log_std, set_arm_log_std). controller.hparams.gripper_log_std does the first at a
run's start only, since a resume keeps the learned value. Why: where an entry's mode sits far out on tanh, a small spread
never samples the other side (no sample opens the hand, or stops the carry: reports/README.md, sessions 37, 45 and 46).
--reverse-frontier sets the reverse curriculum's frontier (which a run itself never moves back) and empties the band's
window, so that a stricter reverse_advance_at can be tried from stages the frontier passed before they were mastered
(session 47).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nasra.config import REVERSE_ENDS
from nasra.rl import checkpoint
from nasra.rl.models import log_std_parameter, set_arm_log_std, set_gripper_log_std
from nasra.rl.policy import PPOController


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--gripper-log-std", type=float)
    ap.add_argument("--arm-log-std", type=float)
    ap.add_argument("--reverse-frontier", type=float)
    args = ap.parse_args(argv)
    if args.gripper_log_std is None and args.arm_log_std is None and args.reverse_frontier is None:
        ap.exit(2, "error: give --gripper-log-std, --arm-log-std, --reverse-frontier or several\n")
    deepest = max(REVERSE_ENDS.values())
    if args.reverse_frontier is not None and not 0.0 <= args.reverse_frontier <= deepest:
        ap.exit(2, f"error: --reverse-frontier {args.reverse_frontier} is outside [0, {deepest}]\n")
    out = args.run_dir / "checkpoints" / checkpoint.LAST
    if not args.checkpoint.is_file():
        ap.exit(2, f"error: no checkpoint at {args.checkpoint}\n")
    if out.exists():
        ap.exit(2, f"error: {out} exists: fork into a new run dir\n")
    state = checkpoint.load(args.checkpoint)
    if "critic" not in state or state.get("algorithm", "ppo") != "ppo":
        ap.exit(2, f"error: {args.checkpoint} is not a PPO training checkpoint (no critic): fork a run's checkpoints/last.pt\n")
    if args.reverse_frontier is not None and "reverse_curriculum" not in state:
        ap.exit(2, f"error: {args.checkpoint} has no reverse curriculum (trained with reverse_starts=0): no frontier to set\n")
    actor = PPOController.from_state(state).actor  # the checkpoint's actor, built as nasra eval builds it
    rounded = lambda: [round(float(x), 3) for x in log_std_parameter(actor).detach()]  # noqa: E731
    before = rounded()
    if args.gripper_log_std is not None:
        set_gripper_log_std(actor, args.gripper_log_std)
    if args.arm_log_std is not None:
        set_arm_log_std(actor, args.arm_log_std)
    state["actor"] = actor.state_dict()
    frontier = ""
    if args.reverse_frontier is not None:
        curriculum = state["reverse_curriculum"]
        frontier = f"; reverse frontier {curriculum['frontier']:.3f} -> {args.reverse_frontier:.3f}"
        curriculum["frontier"], curriculum["counts"] = args.reverse_frontier, {}  # a fresh window at the new band
    out.parent.mkdir(parents=True, exist_ok=True)
    checkpoint.save(state, out)
    print(f"{out}: {state['frames']} frames; log std {before} -> {rounded()}{frontier}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
