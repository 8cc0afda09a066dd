"""Characterization of the jamming gripper: fingertip stiffness versus the jamming level alpha.

Method (a virtual bench test, like pushing a fingertip with a force gauge):
the cell is built with the arm at its home pose (tool pointing down, above the table centre, the
fingers touching nothing) and the arm is frozen kinematically (its joints are reset to the pose and
zero velocity after every physics step, so only the fingers move). The gripper is set with
`GripperDrive.apply(data, alpha, closure)`. A force of fixed world direction is applied at one
fingertip site — along the tip segment's outward bending direction (local +x of the last segment:
the direction a grasped object pushes the fingertip, opening the finger) — through
`data.xfrc_applied` on the tip segment (force plus the moment r x F that moves it from the body's
centre of mass to the site). For two force levels F1 < F2 the finger is settled to static
equilibrium and the tip displacement along the force, measured in the palm frame, gives the tangent
stiffness  k_tip = (F2 - F1) / ((x2 - x1) . u)  in N/m.

For comparison, each row also carries the stiffness the joint model predicts at the loaded pose,
1 / (u^T J K^-1 J^T u) with J the tip's translational Jacobian over the finger joints and K the
joint stiffness k(alpha), and the model curve k(alpha) / k(0) scaled to the measured alpha = 0 point.
"""

from __future__ import annotations

import csv
from pathlib import Path

import mujoco
import numpy as np

from nasra import names
from nasra.config import NasraConfig
from nasra.sim.cell import build_cell
from nasra.sim.gripper import GripperDrive

N_ARM = 6
DEFAULT_ALPHAS = tuple(np.round(np.linspace(0.0, 1.0, 11), 3))


class _Bench:
    """One compiled cell, its data, and the finger/tip indices used by the measurement."""

    def __init__(self, cfg: NasraConfig, finger: int):
        self.cfg = cfg
        self.model = m = build_cell(cfg.cell, cfg.robot, cfg.gripper, cfg.objects.parts[0]).model
        self.data = mujoco.MjData(m)
        self.drive = GripperDrive(m, cfg.gripper)
        self.q_arm = np.asarray(cfg.robot.home, dtype=float)
        n_seg = len(cfg.gripper.link_lengths)
        self.tip_body = m.body(names.finger_segment(finger, n_seg - 1)).id
        self.tip_site = m.site(names.finger_tip_site(finger)).id
        self.palm = m.body(names.PALM).id
        joints = [m.joint(names.finger_joint(finger, s)).id for s in range(n_seg)]
        self.finger_dofs = np.array([m.jnt_dofadr[j] for j in joints])
        self.gripper_dofs = np.array(
            [m.jnt_dofadr[m.joint(names.finger_joint(f, s)).id] for f in range(names.N_FINGERS) for s in range(n_seg)]
        )
        self.robot_geoms = {m.geom(names.finger_pad(f, s)).id for f in range(names.N_FINGERS) for s in range(n_seg)}
        self.jacp = np.zeros((3, m.nv))

    def reset(self, alpha: float, closure: float) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:N_ARM] = self.q_arm
        self.drive.apply(d, alpha, closure)
        # start the fingers at their rest angles: the settle then only removes the load's deflection
        d.qpos[self.gripper_dofs] = d.ctrl[self.drive.ids]
        d.ctrl[:N_ARM] = 0.0  # arm actuators are velocity servos at zero (the arm is frozen anyway)
        mujoco.mj_forward(m, d)

    def set_load(self, force: np.ndarray) -> None:
        """Force (world frame) at the tip site, as body force + moment about the tip segment's COM."""
        d = self.data
        r = d.site_xpos[self.tip_site] - d.xipos[self.tip_body]
        d.xfrc_applied[self.tip_body, :3] = force
        d.xfrc_applied[self.tip_body, 3:] = np.cross(r, force)

    def settle(self, force: np.ndarray, max_s: float, vel_tol: float) -> None:
        """Step (arm frozen, load refreshed at the moving tip) until the finger is at rest."""
        m, d = self.model, self.data
        min_steps = int(0.05 / m.opt.timestep)
        for i in range(int(max_s / m.opt.timestep)):
            self.set_load(force)
            mujoco.mj_step(m, d)
            d.qpos[:N_ARM] = self.q_arm
            d.qvel[:N_ARM] = 0.0
            if i >= min_steps and np.abs(d.qvel[self.finger_dofs]).max() < vel_tol:
                break
        mujoco.mj_forward(m, d)
        self.set_load(force)
        if any(d.contact[c].geom1 in self.robot_geoms or d.contact[c].geom2 in self.robot_geoms for c in range(d.ncon)):
            raise RuntimeError("a finger touches something during the stiffness bench test; the pose is not free")

    def tip_in_palm(self) -> np.ndarray:
        d = self.data
        rot = d.xmat[self.palm].reshape(3, 3)
        return rot.T @ (d.site_xpos[self.tip_site] - d.xpos[self.palm])

    def outward(self) -> np.ndarray:
        """World direction that opens the finger at the tip: the last segment's local +x."""
        return self.data.xmat[self.tip_body].reshape(3, 3)[:, 0].copy()

    def predicted(self, alpha: float, u: np.ndarray) -> float:
        """Tip stiffness of the joint model along u at the current pose: 1 / (u^T J K^-1 J^T u)."""
        mujoco.mj_jacSite(self.model, self.data, self.jacp, None, self.tip_site)
        j = self.jacp[:, self.finger_dofs]
        compliance = float(u @ j @ j.T @ u) / float(self.cfg.gripper.stiffness(alpha))
        return 1.0 / compliance


def _measure(bench: _Bench, alpha: float, closure: float, forces: tuple[float, float], max_s: float, vel_tol: float) -> dict:
    bench.reset(alpha, closure)
    zero = np.zeros(3)
    bench.settle(zero, max_s, vel_tol)
    u = bench.outward()
    u_palm = bench.data.xmat[bench.palm].reshape(3, 3).T @ u
    x = []
    for f in forces:
        bench.settle(f * u, max_s, vel_tol)
        x.append(bench.tip_in_palm())
    dx = float((x[1] - x[0]) @ u_palm)
    k_tip = (forces[1] - forces[0]) / dx
    return {
        "alpha": float(alpha),
        "k_tip": float(k_tip),
        "k_pred": bench.predicted(alpha, u),
        "deflection_m": float((x[1] - x[0]) @ u_palm),
    }


def tip_stiffness(cfg: NasraConfig, alphas=DEFAULT_ALPHAS, **kwargs) -> list[tuple[float, float]]:
    """Measured fingertip stiffness (N/m) of one finger at each alpha: a list of (alpha, k_tip)."""
    return [(r["alpha"], r["k_tip"]) for r in tip_stiffness_rows(cfg, alphas, **kwargs)]


def tip_stiffness_rows(
    cfg: NasraConfig,
    alphas=DEFAULT_ALPHAS,
    *,
    closure: float = 0.5,
    forces: tuple[float, float] = (0.01, 0.03),
    finger: int = 0,
    max_settle_s: float = 4.0,
    vel_tol: float = 1e-7,
) -> list[dict]:
    """Like `tip_stiffness`, with the joint-model prediction and the deflection in each row."""
    if not forces[1] > forces[0]:
        raise ValueError(f"forces must be increasing, got {forces}")
    bench = _Bench(cfg, finger)
    return [_measure(bench, float(a), closure, forces, max_settle_s, vel_tol) for a in alphas]


def characterize(cfg: NasraConfig, out_dir: str | Path, alphas=DEFAULT_ALPHAS, closure: float = 0.5) -> dict:
    """Measure tip stiffness versus alpha; write gripper_stiffness.{csv,md,png} to out_dir.

    Returns {"rows": [...], "ratio": k_tip(alpha_max)/k_tip(alpha_min), "kappa": ..., "files": {...}}:
    each row has alpha, k_tip (measured, N/m), k_model (k(alpha)/k(alpha_0) times the measured first
    point), k_pred (joint-model prediction at the loaded pose, N/m) and k_joint (N*m/rad)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = cfg.gripper
    rows = tip_stiffness_rows(cfg, alphas, closure=closure)
    k0, a0 = rows[0]["k_tip"], rows[0]["alpha"]
    for r in rows:
        r["k_joint"] = float(g.stiffness(r["alpha"]))
        r["k_model"] = k0 * float(g.stiffness(r["alpha"]) / g.stiffness(a0))
    ratio = rows[-1]["k_tip"] / rows[0]["k_tip"]
    cols = ("alpha", "k_joint", "k_tip", "k_model", "k_pred", "deflection_m")

    csv_path = out / "gripper_stiffness.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)

    md_path = out / "gripper_stiffness.md"
    lines = [
        f"# Fingertip stiffness versus jamming level (closure {closure}, finger 0, tip load along the opening direction)",
        "",
        "| alpha | joint k (N·m/rad) | measured tip k (N/m) | model k(α)/k(α₀)·k_tip(α₀) (N/m) | J K⁻¹ Jᵀ prediction (N/m) | deflection (mm) |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['alpha']:.2f} | {r['k_joint']:.3f} | {r['k_tip']:.2f} | {r['k_model']:.2f} | {r['k_pred']:.2f} | {1e3 * r['deflection_m']:.3f} |"
        )
    lines += ["", f"Measured ratio k_tip(α={rows[-1]['alpha']:g}) / k_tip(α={a0:g}) = {ratio:.3f} (model κ = {g.kappa:g})."]
    md_path.write_text("\n".join(lines) + "\n")

    png_path = out / "gripper_stiffness.png"
    _plot(rows, png_path, g.kappa)
    return {
        "rows": rows,
        "ratio": ratio,
        "kappa": float(g.kappa),
        "files": {"csv": str(csv_path), "md": str(md_path), "png": str(png_path)},
    }


def _plot(rows: list[dict], path: Path, kappa: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = [r["alpha"] for r in rows]
    fig, ax = plt.subplots(figsize=(5.5, 3.8), dpi=120)
    ax.plot(a, [r["k_tip"] for r in rows], "o", label="measured (sim)")
    ax.plot(a, [r["k_model"] for r in rows], "-", label=f"model k(α), κ = {kappa:g}, scaled at α = {a[0]:g}")
    ax.plot(a, [r["k_pred"] for r in rows], "x", color="gray", label="J K⁻¹ Jᵀ prediction")
    ax.set_xlabel("jamming level α")
    ax.set_ylabel("fingertip stiffness (N/m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
