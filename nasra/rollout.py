"""`nasra sim`, `nasra export-xml`, `nasra gripper`: look at the cell before training on it."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco

from nasra.config import NasraConfig
from nasra.control import make_controller
from nasra.sim.cell import build_spec
from nasra.task.assembly import START_KINDS, AssemblyTask
from nasra.task.metrics import safety_index

ALPHA_PHASES = ("approach", "transport", "insert", "release")  # AssemblyTask.phase() before success


def split_start(args: list[str]) -> tuple[str, float, list[str]]:
    """A probe script's leading `--start KIND [--depth D]` (a curriculum's start, AssemblyTask.reset) and the rest of its
    arguments; ValueError names a bad one. Without them: the trial's own pick start."""
    start, depth = "pick", 0.0
    if args[:1] == ["--start"]:
        if len(args) < 2 or args[1] not in START_KINDS:
            raise ValueError(f"--start: one of {', '.join(START_KINDS)}")
        start, args = args[1], args[2:]
    if args[:1] == ["--depth"]:
        try:
            depth = float(args[1])
        except (IndexError, ValueError):
            depth = -1.0
        if start != "reverse" or not 0.0 <= depth <= 2.0:
            raise ValueError("--depth: a number in [0, 2] (past 1: the hand open), after --start reverse")
        args = args[2:]
    return start, depth, args


def run_episode(task: AssemblyTask, controller, seed: int, on_step: Callable[[AssemblyTask, dict], None] | None = None,
                start: str = "pick", depth: float = 0.0, closing: float = 0.0) -> dict:  # fmt: skip
    """One episode of a controller on the task; returns the per-trial record (the eval's too: start pick).
    Another start (AssemblyTask.reset; depth, closing: a reverse start's) only for probes of a curriculum's starts."""
    obs, info = task.reset(seed, start=start, depth=depth, closing=closing)
    controller.reset(task, obs)
    ret, steps, term, trunc = 0.0, 0, False, False
    alpha_sum, alpha_n = dict.fromkeys(ALPHA_PHASES, 0.0), dict.fromkeys(ALPHA_PHASES, 0)
    over_seat, peak_phase = False, ""
    while not (term or trunc):
        phase = info["phase"]  # the phase in which this step's alpha is chosen
        peak_before = task.peak_collision
        obs, r, term, trunc, info = task.step(controller.act(obs, info))
        if phase in alpha_sum:
            alpha_sum[phase] += info["stiffness"]
            alpha_n[phase] += 1
        over_seat |= info["phase"] == "insert"
        if task.peak_collision > peak_before:  # the trial's peak impact rose in this step
            peak_phase = phase
        ret += r
        steps += 1
        if on_step is not None:
            on_step(task, info)
    success = bool(info["is_success"])
    alpha = {f"alpha_{ph}": alpha_sum[ph] / alpha_n[ph] if alpha_n[ph] else float("nan") for ph in ALPHA_PHASES}
    return {
        "seed": seed,
        "part": info["part"],
        "kind": task.cell.part.kind,
        "success": success,
        "cycle_time_s": float(task.success_time) if task.success_time is not None else float("nan"),
        "peak_impact_force_n": float(task.peak_collision),
        "assembly_force_n": float(task.peak_assembly),
        "safety_index": safety_index(task.peak_collision, task.cfg.cell.f_limit_n),
        "failure_reason": "" if success else (info.get("failure_reason") or "timeout"),
        # how far a trial got (the eval's funnel): ever held in the fingers; ever held within 3 cm of the seat (the insert phase)
        "held": bool(task.ever_held),
        "over_seat": over_seat,
        "peak_impact_phase": peak_phase,  # the phase of the step in which the peak impact force was reached ("": no contact)
        "return": float(ret),
        "steps": steps,
        "sim_time_s": float(info["sim_time"]),
        **alpha,  # mean stiffness over the steps taken in each task phase (nan: the trial never was in it)
    }


def simulate(cfg: NasraConfig, run_dir: Path) -> int:
    task = AssemblyTask(cfg)
    controller = make_controller(cfg)
    print(f"nasra sim: controller={controller.name} objects={cfg.objects.name} episodes={cfg.sim.episodes} run_dir={run_dir}")
    for ep in range(cfg.sim.episodes):
        rec = run_episode(task, controller, cfg.seed + ep)
        print(
            f"episode {ep}: part={rec['part']:<14} success={rec['success']!s:<5} steps={rec['steps']:<4} "
            f"return={rec['return']:9.2f} peak_impact={rec['peak_impact_force_n']:7.2f} N "
            f"cycle_time={rec['cycle_time_s']:.2f} s {rec['failure_reason']}"
        )
    return 0


def export_xml(cfg: NasraConfig, run_dir: Path) -> int:
    """Write the composed cell (first part of the object set) as MJCF."""
    part = cfg.objects.parts[0]
    spec, _ = build_spec(cfg.cell, cfg.robot, cfg.gripper, part)
    spec.compile()
    out = Path(cfg.out) if cfg.out else run_dir / f"nasra_cell_{part.name}.xml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(spec.to_xml())
    mujoco.MjModel.from_xml_path(str(out))  # the file must load on its own
    print(f"wrote {out} (view it: python -m mujoco.viewer --mjcf={out})")
    return 0


def gripper(cfg: NasraConfig, run_dir: Path) -> int:
    from nasra.sim.characterize import characterize

    out = Path(cfg.out) if cfg.out else run_dir
    result = characterize(cfg, out)
    print(Path(result["files"]["md"]).read_text())
    print(f"tip stiffness ratio alpha=1 / alpha=0: {result['ratio']:.2f} (kappa = {result['kappa']:g})")
    for kind, path in result["files"].items():
        print(f"wrote {kind}: {path}")
    return 0



