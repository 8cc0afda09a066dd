"""Typed schemas of every config group, and their validation.

Hydra composes `conf/`; `load()` merges the result onto these dataclasses (an unknown key or a wrong
type fails there) and `validate()` checks values. The sim, task and runners take these objects
directly, so each parameter has exactly one definition.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

COUPLINGS = ("paper", "decoupled")
TASKS = ("assemble", "reach")
ACTION_SPACES = ("joint", "tool")
TOOL_TILTS = ("free", "level")
SEAT_LAYOUTS = ("fixed", "shuffle")
UNHELD_SEAT = ("current", "at_release", "no_gain")
GRASP_TERMS = ("first_stage", "both_stages")
FAILURES = ("end", "absorbing")
SEAT_PATHS = ("euclid", "manhattan")
INITS = ("scratch", "bc", "policy")
BC_LOSSES = ("mse", "nll")
BC_SCHEDULES = ("cosine", "constant")
EXPERTS = ("reactive", "planner", "teacher")
COLLECTORS = ("local", "processes", "ray")
PERCEPTIONS = ("state", "pointcloud", "resnet50", "cnn")


class ConfigError(ValueError):
    """A bad config value: the CLI prints it on one line and exits with code 2."""


@dataclass
class CellConfig:
    task: str = "assemble"  # assemble: pick and seat the part; reach: bring the tool to the grasp point (easy variant)
    reach_tol: float = 0.03  # reach: success when the tool is this close to the reach target, m
    reach_height: float = 0.1  # reach: the target is this far above the grasp point (open fingers clear the part), m
    timestep: float = 0.002  # physics step, s
    action_filter: float = 0.2  # a policy's joint-velocity action is applied as w*a + (1-w)*(previous applied); 1: as given, the paper (scripted commands bypass it)
    action_space: str = "joint"  # a policy's six arm entries: joint velocities (the paper), or tool, the tool's twist in the world frame (AssemblyTask._tool_to_joints)
    tool_speed: float = 0.5  # tool: the linear entries' 1.0 (before the policy's joint_speed_scale), m/s
    tool_rate: float = 2.0  # tool: the angular entries' 1.0 (before joint_speed_scale), rad/s
    tool_tilt: str = "free"  # tool: free, the policy's three angular entries turn the tool; level, its roll and pitch entries are unused and the tool is turned back to straight down (AssemblyTask._tool_to_joints)
    tcp_floor: bool = False  # a safety plane for policies: the part of a joint-velocity action that would take the TCP below gripper.MIN_TCP_Z (where the open tips touch the table) within a control step is projected out (scripted commands bypass it)
    control_hz: float = 25.0  # policy rate (the paper's 25 Hz); substeps = 1 / (control_hz * timestep)
    horizon_s: float = 10.0  # episode time limit (truncation), s
    integrator: str = "implicit"  # MuJoCo integrator; implicitfast (no Coriolis derivatives) lets held parts spin up and diverge
    impratio: float = 5.0  # friction-to-normal impedance ratio (elliptic cones; helps grasps hold)
    table_center: list[float] = field(default_factory=lambda: [0.35, 0.0])
    table_half_size: list[float] = field(default_factory=lambda: [0.7, 0.7, 0.02])
    table_friction: float = 0.8
    pick_center: list[float] = field(default_factory=lambda: [0.45, -0.25])
    pick_half_extent: list[float] = field(default_factory=lambda: [0.06, 0.06])
    fixture_pos: list[float] = field(default_factory=lambda: [0.45, 0.3])
    fixture_half_size: list[float] = field(default_factory=lambda: [0.15, 0.15])
    fixture_height: float = 0.02
    seat_offsets: dict[str, list[float]] = field(
        default_factory=lambda: {"pin": [-0.075, -0.075], "bore": [0.075, -0.075], "boss": [-0.075, 0.075], "cradle": [0.075, 0.075]}
    )
    seat_layout: str = "fixed"  # fixed: each seat at its seat_offsets corner; shuffle: the four seats dealt to those corners in a random order per trial (nasra.sim.cell.shuffled_seats), so the target in the observation moves
    seat_clearance: float = 0.003  # radial clearance of every seat, m
    seat_nominal: dict[str, dict[str, float]] = field(
        default_factory=lambda: {
            "pin": {"bore_radius": 0.01},
            "bore": {"radius": 0.013},
            "boss": {"inner_radius": 0.029},
            "cradle": {},
        }
    )
    lateral_tol: float = 0.005  # seated: base centre within this of the seat point, m
    cradle_lateral_tol: float = 0.02  # the cradle is wider than its parts
    depth_tol: float = 0.006  # seated: base within this of the seat height, m
    tilt_tol_deg: float = 10.0  # seated: part axis within this of vertical
    hold_s: float = 0.2  # seated, released and still for this long
    camera_height: float = 1.2
    camera_fovy: float = 60.0
    collision_filter_s: float = 0.005  # time constant of the low-pass on the collision force (see metrics)
    f_limit_n: float = 140.0  # ISO/TS 15066 quasi-static limit, hand/fingers (safety index)

    @property
    def substeps(self) -> int:
        return max(1, int(round(1.0 / (self.control_hz * self.timestep))))


@dataclass
class RobotConfig:
    kv: list[float] = field(default_factory=lambda: [400.0, 400.0, 250.0, 40.0, 40.0, 40.0])  # velocity-servo gain, N*m*s/rad
    armature: list[float] = field(default_factory=lambda: [0.4, 0.4, 0.2, 0.05, 0.05, 0.05])  # rotor inertia, kg*m^2
    damping: float = 0.5  # joint viscous friction, N*m*s/rad
    base_pos: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    home: list[float] = field(default_factory=lambda: [2.78, -1.9, 1.9, -1.571, -1.571, 0.0])  # rad
    home_noise: float = 0.05  # uniform +- randomization of the home pose, rad
    speed_scale: float = 1.0  # action 1.0 = this fraction of the joint speed limit


@dataclass
class GripperConfig:
    coupling: str = "paper"  # paper: closure c = alpha (7-D action); decoupled: separate closure (8-D)
    alpha_min: float = 0.0  # alpha range the action maps to
    alpha_max: float = 1.0
    k_soft: float = 0.2  # finger-joint stiffness un-jammed (alpha=0), N*m/rad
    kappa: float = 10.0  # jammed / un-jammed stiffness ratio
    b_soft: float = 0.01  # joint damping at alpha=0, N*m*s/rad (constant damping ratio above)
    max_torque: float = 3.0  # pneumatic torque limit per joint, N*m
    response_s: float = 0.1  # pneumatic regulator time constant, s: alpha and closure follow the command as a first-order lag (0: instantly, as in the paper)
    palm_radius: float = 0.04
    finger_radius: float = 0.036  # radius of the finger roots on the palm
    link_lengths: list[float] = field(default_factory=lambda: [0.045, 0.04, 0.035])
    link_radius: float = 0.009
    link_mass: float = 0.02  # kg per segment
    palm_mass: float = 0.35
    theta_open: list[float] = field(default_factory=lambda: [-0.35, 0.0, 0.0])  # rest angles at c=0 (positive curls in)
    theta_closed: list[float] = field(default_factory=lambda: [1.0, -1.0, 0.0])  # rest angles at c=1: distal links stay parallel
    pad_solref: list[float] = field(default_factory=lambda: [0.01, 1.0])  # soft pads: time constant, damping ratio
    pad_friction: float = 1.0
    tcp_offset: float = 0.11  # grasp centre below the flange, m

    def stiffness(self, alpha):
        return self.k_soft * (1.0 + (self.kappa - 1.0) * alpha)

    def damping(self, alpha):
        return self.b_soft * np.sqrt(self.stiffness(alpha) / self.k_soft)

    def rest_angles(self, closure: float) -> np.ndarray:
        lo, hi = np.asarray(self.theta_open), np.asarray(self.theta_closed)
        return lo + closure * (hi - lo)


@dataclass
class PartConfig:
    name: str = "???"
    kind: str = "???"  # gear | shaft | housing | cylinder | sphere (nasra.sim.parts.KINDS)
    dims: dict[str, float] = field(default_factory=dict)  # kind-specific dimensions, m
    mass: float | None = None  # kg; None: from density 1000
    friction: float = 0.8


@dataclass
class ObjectsConfig:
    name: str = "seen"
    parts: list[PartConfig] = field(default_factory=list)


@dataclass
class RandomizationConfig:
    mass_scale: list[float] = field(default_factory=lambda: [0.8, 1.2])  # [1, 1] switches it off
    friction_scale: list[float] = field(default_factory=lambda: [0.8, 1.2])
    size_scale: list[float] = field(default_factory=lambda: [0.97, 1.03])


@dataclass
class NoiseConfig:
    q: float = 0.002  # joint position std, rad
    qd: float = 0.02  # joint velocity std, rad/s
    f_ext: float = 1.0  # external-force estimate std, N (torques: N*m)
    tactile: float = 0.05  # touch sensor std, N
    part_pos: float = 0.002  # perceived part position std, m
    part_yaw: float = 0.03  # perceived part yaw std, rad
    target_pos: float = 0.0005  # perceived seat position std, m
    depth: float = 0.002  # perception=pointcloud|cnn: per-pixel depth std of the overhead camera, m
    occlusion: float = 0.0  # perception=pointcloud|cnn: probability per frame that a random rectangle of the depth image is lost


@dataclass
class PerturbationConfig:
    rate_hz: float = 0.3  # mean rate of random pushes (Poisson), 1/s; 0 switches them off
    force_n: list[float] = field(default_factory=lambda: [5.0, 25.0])  # magnitude range, N
    duration_s: float = 0.15
    links: list[str] = field(default_factory=lambda: ["link3", "link4", "link5"])


@dataclass
class RewardConfig:
    w1: float = 1.0  # weight of R_task, the negative staged distance to the current target (m)
    w2: float = 1e-4  # weight of ||F_col||^2, the squared collision force (N^2)
    w3: float = 0.01  # weight of ||delta a||^2, the squared action change
    w4: float = 50.0  # weight of I_success, the sparse assembly reward
    unheld_seat: str = "at_release"  # R_task's part-to-seat term while the part is not held: current (pushing it counts), at_release (frozen at the last held step, at the start before any grasp) or no_gain (the worse of the two: moving the part without holding it earns nothing, and a part that falls or rolls away after a release costs)
    tilt_length: float = 0.1  # R_task as a distance to the target pose: the tool's tilt from straight down counts this many m per rad (0: position only, the paper)
    collision_linear: float = 0.0  # not in Eq. 1 (0: off): a charge per N of F_col on each step, which bites on the 1-10 N contacts that w2's squared term barely charges (3 N: 0.009 at w2 = 1e-3)
    hold_potential: float = 0.0  # c of the shaping c * (Phi(s') - Phi(s)), Phi = 1 while held (0: Eq. 1 exactly; nasra.task.rewards.hold_shaping)
    grasp_term: str = "first_stage"  # R_task's tool-to-grasp-pose distance: first_stage (until the part is held, the paper's staging) or both_stages (while held too: an off-centre grasp costs its offset through the carry)
    seat_when_lifted: bool = False  # R_task's part-to-seat term moves only while the held part is off the table (with unheld_seat at_release or no_gain): dragging a held part along the table earns nothing, only lifting it toward the seat does
    seat_approach_height: float = 0.0  # m (0: the straight line, the paper): R_task's seat distance, outside the seat's lateral tolerance, runs via the point this high above the seat, so a part is lifted over the pin, sleeve or boss (3.5, 3.0, 1.5 cm) before it is lowered (nasra.task.rewards.seat_path_distance)
    seat_path: str = "euclid"  # how seat_approach_height's leg to the point above the seat is measured: euclid (the straight line) or manhattan (lateral distance to the axis plus height from that point: centring earns 1:1 at any height; nasra.task.rewards.seat_path_distance)
    grasp_fingers: int = 2  # fingers pressing on the part for R_task's hand-over to the seat stage (and hold_potential's Phi): 2 counts a two-finger pinch, 3 only an enveloping grasp; "held" in the metrics and stats stays >= 2
    failure: str = "absorbing"  # a failure (part off the table, divergence): end (the episode's rewards stop) or absorbing (its distance cost, w1 R_task plus any seat-precision cost, charged for every step left to the horizon; nasra.task.rewards.absorbing_term)
    seat_precision: float = 0.0  # not in Eq. 1 (0: off): weight of the cost tanh(d / seat_precision_scale) of R_task's seat distance d, steep near the seat where R_task's linear distance earns little (nasra.task.rewards.precision_term)
    seat_precision_scale: float = 0.05  # m: the distance over which seat_precision's cost goes from 0 to 0.76 of its weight
    grasp_precision: float = 0.0  # not in Eq. 1 (0: off): weight of the cost tanh(d / grasp_precision_scale) of R_task's tool-to-grasp-pose distance d while the part is not held (0 once it is), steep over the last cm of the reach where R_task earns 1 cm per cm
    grasp_precision_scale: float = 0.02  # m: the distance over which grasp_precision's cost goes from 0 to 0.76 of its weight
    approach_stiffness: float = 0.0  # not in Eq. 1 (0: off): weight of the cost alpha * tanh(d / approach_stiffness_scale) while the part is not held (alpha in [0, 1], d the tool-to-grasp-pose distance): the paper's compliant approach, a hand that closes short of the part pays (nasra.task.rewards.approach_stiffness_term)
    approach_stiffness_scale: float = 0.02  # m: approach_stiffness's cost is 0.76 alpha at this distance from the grasp pose


@dataclass
class PerceptionConfig:
    kind: str = "state"  # state: noisy true poses; pointcloud: part pose from the overhead depth camera; resnet50 | cnn: an image latent (nasra/perception)
    width: int = 320  # rendered image size, pixels (at most the model's 640x480 offscreen buffer)
    height: int = 240
    held_z: bool = True  # pointcloud: correct a held part's height from its top face seen past the palm (false: carried rigidly, as before 2026-12-15)
    weights: str | None = None  # resnet50: a torchvision ResNet-50 state dict; None: the torch hub cache
    pretrained: bool = True  # resnet50: false runs the frozen network from a seeded random init


@dataclass
class LoggerConfig:
    tracking_uri: str | None = None  # None: the embedded sqlite store runs/mlflow.db
    experiment: str = "nasra"


@dataclass
class EvalConfig:
    trials: int = 500
    seed: int = 0  # trial i uses seed + i
    workers: int | None = None  # None: one per core
    videos: int = 0
    deterministic: bool = True


@dataclass
class ReportConfig:
    """`nasra report`: which MLflow runs make Table 1, the unseen table and Figure 2, and where they go."""

    out_dir: str = "reports"  # the files land here, all together, once every one is made
    controllers: list[str] = field(default_factory=lambda: ["pid_rigid", "impedance_soft", "ppo"])  # Table 1 rows, in order
    extras: list[str] = field(default_factory=lambda: ["ppo_in_hand", "bc_dagger", "ppo_bc", "ppo_bc_w2c", "ppo_bc_w2s_floor", "bc_dagger_mse", "bc_w2t", "ppo_bc_w2t_fls4", "sac"])  # extra, labelled rows: shown when an eval exists
    # explicit eval runs, object set -> controller -> MLflow run id; null: the latest FINISHED eval by start time
    eval_runs: dict[str, dict[str, str | None]] = field(
        default_factory=lambda: {objs: {"pid_rigid": None, "impedance_soft": None, "ppo": None} for objs in ("seen", "unseen")}
    )
    train_runs: list[str] = field(default_factory=list)  # explicit PPO training runs; empty: <policy_dir>/runs.txt, else latest per seed
    policy_dir: str = "reports/policy"  # the shipped policy (policy.pt, policy.yaml, runs.txt)
    min_trials: int = 1  # ignore eval runs with fewer trials when picking the latest
    allow_missing: bool = False  # development only: make the tables from the runs present, marked incomplete
    alpha_figure: bool = True  # roll out one episode per controller (trial 0 of its eval) for the alpha figure
    log_mlflow: bool = True  # log the files as artifacts of a `report` run
    sweep: str | None = None  # only runs of this multirun (tag nasra.sweep, printed at its end; `latest`: the newest); null: any run


@dataclass
class ServerConfig:
    """`nasra server`: an MLflow tracking server for the runs of a sweep (logger.tracking_uri=http://host:port)."""

    host: str = "127.0.0.1"  # loopback only; 0.0.0.0 exposes it (no authentication: a trusted network only)
    port: int = 5000
    backend_store_uri: str | None = None  # null: sqlite under runs/tracking/; or postgresql://user:pw@host/db (nasra[postgres])
    artifacts_destination: str | None = None  # null: runs/tracking/mlartifacts; or s3://..., a shared directory
    workers: int = 2  # server worker processes
    allowed_hosts: str | None = None  # MLflow's --allowed-hosts (needed when clients use a name or public IP)


REVERSE_GATES = ("per_kind", "pooled")  # controller.hparams.reverse_gate (nasra.rl.curriculum)
REVERSE_REPLAYS = ("uniform", "failing")  # controller.hparams.reverse_replay (nasra.rl.curriculum)
REVERSE_ENDS = {"in_hand": 1.0, "pick": 2.0}  # controller.hparams.reverse_end -> the deepest frontier (AssemblyTask.reset's depth)


@dataclass
class CollectorConfig:
    """controller.hparams.collector (conf/collector/): where `nasra train` collects its frames."""

    kind: str = "local"  # (conf/train.yaml picks collector=processes) local: TorchRL Collector on this process's batched env; processes: TorchRL's multi-process collector; ray: TorchRL RayCollector (nasra[dist])
    num_collectors: int = 2  # processes: local processes sharing the num_envs; ray: remote collectors, each stepping its own batched env of num_envs
    env_threads: int | None = None  # processes: env threads of each process; null: controller.hparams.env_threads
    cpus_per_collector: float = 1.0  # ray: CPUs each remote collector reserves on the cluster
    address: str | None = None  # ray: host:port, ray://host:10001 or auto; null: RAY_ADDRESS, else this machine's cluster or a new local one


@dataclass
class TrainConfig:
    """What every `nasra train` algorithm shares (`controller.hparams`; comments in conf/controller/*.yaml)."""

    algorithm: str = "ppo"  # ppo or sac: which schema and learner
    total_frames: int = 2_000_000
    num_envs: int = 32
    frames_per_batch: int = 4096
    env_threads: int = 2
    update_threads: int = 1  # torch threads of the learner's update (the env threads wait meanwhile); collection uses 1
    env_workers: int = 1  # >1: TorchRL ParallelEnv of that many processes, each a batched env of num_envs / env_workers
    lr: float = 3e-4
    gamma: float = 0.99
    max_grad_norm: float = 0.5
    hidden: list[int] = field(default_factory=lambda: [256, 256])
    init_log_std: float = -0.5
    joint_speed_scale: float = 0.5
    reward_scale: float = 0.1
    checkpoint_every_frames: int = 100_000
    eval_every_frames: int = 200_000
    eval_trials: int = 20
    eval_seed: int = 1_000_000
    init: str = "scratch"  # scratch (the paper); bc: behaviour cloning on recorded demos first; policy: start from init_policy
    init_policy: str | None = None  # policy: a trained policy or checkpoint file (its actor and observation normalization); bc: clone starting from it
    demos: list[str] = field(default_factory=list)  # bc: `nasra demos` run dirs; empty: the latest under runs/demos
    bc_epochs: int = 30  # bc: passes over the demonstrations
    bc_lr: float = 1.0e-3  # bc: Adam learning rate
    bc_batch: int = 512  # bc: minibatch size
    bc_lr_schedule: str = "cosine"  # bc: cosine (lr annealed to 0 over the cloning) or constant (every clone before 2026-12-19)
    bc_loss: str = "mse"  # bc: mse (the mode's squared error in action units; the NLL fits the scale) or nll (before 2026-12-19)
    critic_warmup_iters: int = 0  # iterations that train only the critic(s) (after bc: keep the cloned actor)
    init_alpha: float | None = 0.2  # scratch: the initial mode of alpha (None: 0.5, the middle of its bounds)
    in_hand_starts: float = 0.0  # curriculum: fraction of training episodes that start with the part grasped (evals never)
    over_seat_starts: float = 0.0  # curriculum: fraction that start with the part held above its seat (evals never)
    reverse_starts: float = 0.0  # reverse curriculum (nasra.rl.curriculum): fraction that start held on the path seat -> pick pose
    reverse_step: float = 0.025  # reverse: how far (share of the path) the frontier moves when its band succeeds
    reverse_band: float = 0.05  # reverse: the frontier band's width (share of the path)
    reverse_advance_at: float = 0.5  # reverse: the band's success rate that moves the frontier on
    reverse_window: int = 64  # reverse: band episodes per decision
    reverse_gate: str = "per_kind"  # reverse: per_kind (the worst part kind's band success decides) or pooled (all episodes')
    reverse_replay: str = "uniform"  # reverse: the replayed half's depths on [0, frontier]: uniform, or failing (weighted by each bin's failure rate)
    reverse_end: str = "in_hand"  # reverse: where the path ends: in_hand (depth 1, held at the pick pose) or pick (depth 2: on past it with the hand open, back to the pick start)
    reverse_closing: float = 0.0  # reverse_end=pick: depths (1, 1 + this] are the grasp closing at the grasp pose, arm still (nasra.task.assembly.start_grip); 0: none
    collector: CollectorConfig = field(default_factory=CollectorConfig)  # `collector=local|ray` (conf/collector/)


def start_fractions(hp: TrainConfig) -> dict[str, float]:
    """The curricula's fractions of training episodes per start kind other than pick (AssemblyTask.reset)."""
    return {"in_hand": hp.in_hand_starts, "over_seat": hp.over_seat_starts, "reverse": hp.reverse_starts}


@dataclass
class PPOConfig(TrainConfig):
    """controller=ppo (conf/controller/ppo.yaml)."""

    epochs: int = 5
    minibatch_size: int = 512
    lmbda: float = 0.95
    clip_epsilon: float = 0.2
    entropy_coeff: float = 1e-3
    critic_coeff: float = 0.5
    desired_kl: float | None = None  # None: constant lr (the paper); a KL: lr adapted per epoch toward it (rsl_rl's schedule)
    bc_anchor: float = 0.0  # init=bc: weight of the demonstrations' NLL added to every minibatch's PPO loss (0: none)
    gripper_log_std: float | None = None  # None: as init_log_std (or the warm start's); a value: the log std (before tanh) of the gripper entries (alpha, and closure if decoupled) at a run's start, learned after: a mode near a bound squashes their spread against it
    fixed_log_std: float | None = None  # warm starts: the actor's log std (before tanh) set to this and frozen, so PPO moves only the mode
    log_std_final: float | None = None  # None: the log std is learned; a value: not learned, but on a line from init_log_std to this
    log_std_decay_frames: list[int] = field(default_factory=lambda: [0, 2_000_000])  # ... between these frame counts (held after)


@dataclass
class SACConfig(TrainConfig):
    """controller=sac (conf/controller/sac.yaml)."""

    algorithm: str = "sac"
    batch_size: int = 256  # transitions per gradient step
    updates_per_frame: float = 0.125  # gradient steps per environment frame (the update-to-data ratio)
    buffer_size: int = 1_000_000
    init_random_frames: int = 10_000  # uniform random actions first; the observation statistics freeze after them
    tau: float = 0.005  # target-network soft-update rate
    alpha_init: float = 0.2  # initial entropy temperature (tuned automatically toward -|A|)


@dataclass
class DemosConfig:
    """`nasra demos`: scripted demonstrations for the warm start (nasra/rl/demos.py); the expert is
    `controller` (pid_rigid) re-expressed in the policy's 7-D action space."""

    expert: str = "reactive"  # reactive: observation-only phases (nasra.rl.reactive); planner: PID-Rigid's planner; teacher: demos.teacher
    teacher: str | None = None  # teacher: a trained state policy (file, run dir, MLflow id) acting on the privileged observation
    episodes: int = 500
    seed: int = 2_000_000  # episode i uses seed + i: apart from the evals (0..) and training evals (1e6..)
    joint_speed_scale: float = 0.5  # policy action 1.0 = this fraction of the speed limit; must match the policy's
    squeeze: float = 1.0  # planner squeeze under c = alpha: full closure, so alpha = 1 while holding
    reactive: dict[str, float] = field(default_factory=dict)  # reactive: nasra.rl.reactive.ReactiveParams fields to change
    learner: str | None = None  # DAgger: a policy checkpoint that acts in the expert's shadow
    beta: float = 0.5  # DAgger: probability that the expert's action is executed at a step
    keep_failed: bool = False  # keep unsuccessful episodes too (DAgger labels are useful either way)
    workers: int | None = None  # None: one per core


@dataclass
class BenchConfig:
    sections: list[str] = field(default_factory=lambda: ["physics", "env", "train", "sb3", "latency"])
    num_envs: int = 32  # batched env and SB3 vec env size (the same on both sides)
    frames: int = 16384  # frames per training measurement (ours and SB3's)
    env_steps: int = 100  # batched steps per env-rate measurement


@dataclass
class SimRunConfig:
    episodes: int = 3


@dataclass
class NasraConfig:
    cell: CellConfig = field(default_factory=CellConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    objects: ObjectsConfig = field(default_factory=ObjectsConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    perturbation: PerturbationConfig = field(default_factory=PerturbationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    controller: Any = None  # built with _target_ (see conf/controller)
    eval: EvalConfig = field(default_factory=EvalConfig)
    sim: SimRunConfig = field(default_factory=SimRunConfig)
    train: Any = None
    report: ReportConfig = field(default_factory=ReportConfig)
    bench: BenchConfig = field(default_factory=BenchConfig)
    demos: DemosConfig = field(default_factory=DemosConfig)
    server: ServerConfig = field(default_factory=ServerConfig)
    experiment: Any = None
    debug: Any = None
    seed: int = 0
    resume: str | None = None  # train: a run dir to continue from its last checkpoint
    out: str | None = None  # output path of export-xml / gripper (default: the run dir)
    noise_enabled: bool = True  # master switches, for quick ablations
    perturbation_enabled: bool = True
    randomization_enabled: bool = True


def register_schema() -> None:
    """Make `nasra_schema` available to the defaults lists: composition itself is then typed."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="nasra_schema", node=NasraConfig)


register_schema()


def load(cfg: DictConfig | dict) -> NasraConfig:
    """Composed Hydra config -> validated dataclasses. Raises ConfigError with a one-line reason."""
    from omegaconf.errors import OmegaConfBaseException

    try:
        merged = OmegaConf.merge(OmegaConf.structured(NasraConfig), cfg)
        obj = OmegaConf.to_object(merged)
    except OmegaConfBaseException as e:
        raise ConfigError(_one_line(e)) from None
    assert isinstance(obj, NasraConfig)
    validate(obj)
    return obj


ALGORITHMS: dict[str, type[TrainConfig]] = {"ppo": PPOConfig, "sac": SACConfig}


def train_hparams(c: NasraConfig) -> PPOConfig | SACConfig:
    """controller.hparams, typed (by its `algorithm`: ppo or sac) and checked."""
    from omegaconf.errors import OmegaConfBaseException

    raw = (c.controller or {}).get("hparams", {})
    algo = raw.get("algorithm", "ppo")
    _check(algo in ALGORITHMS, "controller.hparams.algorithm", f"unknown algorithm '{algo}' (choose from {', '.join(ALGORITHMS)})")
    try:
        hp = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(ALGORITHMS[algo]), raw))
    except OmegaConfBaseException as e:
        raise ConfigError(f"controller.hparams: {_one_line(e)}") from None
    assert isinstance(hp, PPOConfig | SACConfig)
    _check(hp.init in INITS, "controller.hparams.init", f"unknown init '{hp.init}' (choose from {', '.join(INITS)})")
    _check(hp.total_frames > 0 or hp.init == "bc", "controller.hparams.total_frames", "must be > 0 (0 only with init=bc: cloning alone)")
    _check(hp.init != "policy" or hp.init_policy is not None, "controller.hparams.init_policy", "init=policy needs a policy file, got null")
    _check(hp.init_policy is None or os.path.isfile(hp.init_policy), "controller.hparams.init_policy", f"no policy file {hp.init_policy}")
    _check(hp.bc_lr_schedule in BC_SCHEDULES, "controller.hparams.bc_lr_schedule", f"unknown schedule '{hp.bc_lr_schedule}' (choose from {', '.join(BC_SCHEDULES)})")
    _check(hp.bc_loss in BC_LOSSES, "controller.hparams.bc_loss", f"unknown loss '{hp.bc_loss}' (choose from {', '.join(BC_LOSSES)})")
    _check(hp.init_alpha is None or 0.0 < hp.init_alpha < 1.0, "controller.hparams.init_alpha", f"a value in (0, 1), got {hp.init_alpha}")
    positive = ("num_envs", "frames_per_batch", "update_threads") + (("epochs", "minibatch_size") if isinstance(hp, PPOConfig) else ("batch_size", "buffer_size", "updates_per_frame"))
    for k in positive:
        _check(getattr(hp, k) > 0, f"controller.hparams.{k}", "must be > 0")
    _check(hp.frames_per_batch % hp.num_envs == 0, "controller.hparams.frames_per_batch", "must be a multiple of num_envs")
    _check(hp.env_workers >= 1 and hp.num_envs % hp.env_workers == 0, "controller.hparams.env_workers", "must be >= 1 and divide num_envs")
    col = hp.collector
    threads = (col.env_threads or hp.env_threads) if col.kind == "processes" else hp.env_threads  # per process
    _check(threads == 1 or c.perception.kind == "state", "controller.hparams.env_threads",
           f"perception={c.perception.kind} renders, and Mesa's software GL segfaulted with two rendering threads in one process: "
           "set env_threads=1 (collector=processes: collector.env_threads=1; collector=local: with env_workers=<processes>)")  # fmt: skip
    _check(0 < hp.gamma <= 1, "controller.hparams.gamma", "must lie in (0, 1]")
    _check(0 <= hp.in_hand_starts <= 1, "controller.hparams.in_hand_starts", "must lie in [0, 1]")
    _check(0 <= hp.over_seat_starts <= 1 - hp.in_hand_starts, "controller.hparams.over_seat_starts",
           f"must lie in [0, 1 - in_hand_starts] = [0, {1 - hp.in_hand_starts:g}] (both are fractions of the episodes), got {hp.over_seat_starts}")  # fmt: skip
    rest = 1 - hp.in_hand_starts - hp.over_seat_starts
    _check(0 <= hp.reverse_starts <= rest + 1e-12, "controller.hparams.reverse_starts",
           f"must lie in [0, 1 - in_hand_starts - over_seat_starts] = [0, {rest:g}] (fractions of the episodes), got {hp.reverse_starts}")  # fmt: skip
    _check(hp.reverse_starts == 0 or hp.env_workers == 1, "controller.hparams.reverse_starts",
           "the reverse curriculum moves its frontier in the collectors' envs, which a ParallelEnv (env_workers > 1) does not reach: set env_workers=1")  # fmt: skip
    for k in ("reverse_step", "reverse_band", "reverse_advance_at"):
        _check(0 < getattr(hp, k) <= 1, f"controller.hparams.{k}", f"must lie in (0, 1], got {getattr(hp, k)}")
    _check(hp.reverse_window >= 1, "controller.hparams.reverse_window", f"must be >= 1, got {hp.reverse_window}")
    _check(hp.reverse_end in REVERSE_ENDS, "controller.hparams.reverse_end", f"one of {', '.join(REVERSE_ENDS)}, got '{hp.reverse_end}'")
    _check(0 <= hp.reverse_closing < 1, "controller.hparams.reverse_closing", f"must lie in [0, 1) (a share of the depths 1 to 2), got {hp.reverse_closing}")
    _check(hp.reverse_closing == 0 or hp.reverse_end == "pick", "controller.hparams.reverse_closing",
           f"the closing stage lies past depth 1: set controller.hparams.reverse_end=pick (got {hp.reverse_end})")  # fmt: skip
    _check(hp.reverse_gate in REVERSE_GATES, "controller.hparams.reverse_gate", f"one of {', '.join(REVERSE_GATES)}, got '{hp.reverse_gate}'")
    _check(hp.reverse_replay in REVERSE_REPLAYS, "controller.hparams.reverse_replay", f"one of {', '.join(REVERSE_REPLAYS)}, got '{hp.reverse_replay}'")
    if isinstance(hp, PPOConfig):
        _check(0 <= hp.lmbda <= 1, "controller.hparams.lmbda", "must lie in [0, 1]")
        _check(hp.desired_kl is None or hp.desired_kl > 0, "controller.hparams.desired_kl", f"a KL target > 0 or null, got {hp.desired_kl}")
        _check(hp.bc_anchor >= 0, "controller.hparams.bc_anchor", f"must be >= 0, got {hp.bc_anchor}")
        _check(hp.bc_anchor == 0 or hp.init == "bc", "controller.hparams.bc_anchor", f"anchors to the cloned demonstrations: needs init=bc, got init={hp.init}")
        _check(hp.fixed_log_std is None or hp.init != "scratch", "controller.hparams.fixed_log_std",
               "fixes the exploration of a warm-started actor: needs init=bc or init=policy")  # fmt: skip
        _check(hp.fixed_log_std is None or hp.log_std_final is None, "controller.hparams.log_std_final",
               "a scheduled log std and fixed_log_std exclude each other: set one")  # fmt: skip
        _check(hp.gripper_log_std is None or (hp.fixed_log_std is None and hp.log_std_final is None), "controller.hparams.gripper_log_std",
               "fixed_log_std and log_std_final set every entry's log std: use one of them or gripper_log_std")  # fmt: skip
        start_end = list(hp.log_std_decay_frames)
        _check(len(start_end) == 2 and 0 <= start_end[0] < start_end[1], "controller.hparams.log_std_decay_frames",
               f"[start, end] frame counts with 0 <= start < end, got {start_end}")  # fmt: skip
    else:
        _check(0 < hp.tau <= 1, "controller.hparams.tau", "must lie in (0, 1]")
    _check(hp.lr > 0, "controller.hparams.lr", "must be > 0")
    _check(col.kind in COLLECTORS, "controller.hparams.collector.kind", f"unknown collector '{col.kind}' (choose from {', '.join(COLLECTORS)})")
    if col.kind == "processes":
        _check(col.num_collectors > 0 and hp.num_envs % col.num_collectors == 0, "controller.hparams.collector.num_collectors",
               f"the processes share num_envs = {hp.num_envs}: must divide it, got {col.num_collectors}")  # fmt: skip
        _check(col.env_threads is None or col.env_threads > 0, "controller.hparams.collector.env_threads", "must be > 0 (or null)")
        _check(hp.env_workers == 1, "controller.hparams.env_workers",
               "collector=processes already steps the envs in processes: leave env_workers at 1 (or collector=local)")  # fmt: skip
    if col.kind == "ray":
        _check(col.num_collectors > 0 and col.cpus_per_collector > 0, "controller.hparams.collector.num_collectors", "collectors and their CPUs must be > 0")
        _check(hp.frames_per_batch % (col.num_collectors * hp.num_envs) == 0, "controller.hparams.frames_per_batch",
               f"must be a multiple of collector.num_collectors x num_envs = {col.num_collectors * hp.num_envs}")  # fmt: skip
    return hp




def _one_line(e: Exception) -> str:
    msg = str(e).strip().splitlines()
    return msg[0] if msg else type(e).__name__


def _check(cond: bool, key: str, why: str) -> None:
    if not cond:
        raise ConfigError(f"{key}: {why}")


def validate(c: NasraConfig) -> None:
    from nasra.sim.parts import KINDS

    _check(c.cell.task in TASKS, "cell.task", f"unknown task '{c.cell.task}' (choose from {', '.join(TASKS)})")
    _check(c.cell.action_space in ACTION_SPACES, "cell.action_space", f"unknown '{c.cell.action_space}' (choose from {', '.join(ACTION_SPACES)})")
    _check(c.cell.tool_tilt in TOOL_TILTS, "cell.tool_tilt", f"unknown '{c.cell.tool_tilt}' (choose from {', '.join(TOOL_TILTS)})")
    _check(c.cell.seat_layout in SEAT_LAYOUTS, "cell.seat_layout", f"unknown '{c.cell.seat_layout}' (choose from {', '.join(SEAT_LAYOUTS)})")
    _check(c.cell.tool_speed > 0 and c.cell.tool_rate > 0, "cell.tool_speed", f"tool_speed and tool_rate must be > 0, got {c.cell.tool_speed}, {c.cell.tool_rate}")
    _check(c.cell.timestep > 0, "cell.timestep", f"must be > 0, got {c.cell.timestep}")
    _check(0.0 < c.cell.action_filter <= 1.0, "cell.action_filter", f"a weight in (0, 1], got {c.cell.action_filter}")
    _check(c.cell.control_hz > 0, "cell.control_hz", f"must be > 0, got {c.cell.control_hz}")
    _check(c.cell.horizon_s > 0, "cell.horizon_s", f"must be > 0, got {c.cell.horizon_s}")
    _check(c.cell.seat_clearance >= 0, "cell.seat_clearance", "must be >= 0")
    for w in ("w1", "w2", "w3", "w4", "collision_linear", "hold_potential", "tilt_length", "seat_precision", "grasp_precision", "approach_stiffness"):
        v = getattr(c.reward, w)
        _check(v >= 0, f"reward.{w}", f"weights are non-negative (Eq. 1 carries the signs), got {v}")
    _check(c.reward.unheld_seat in UNHELD_SEAT, "reward.unheld_seat", f"unknown '{c.reward.unheld_seat}' (choose from {', '.join(UNHELD_SEAT)})")
    _check(c.reward.grasp_term in GRASP_TERMS, "reward.grasp_term", f"unknown '{c.reward.grasp_term}' (choose from {', '.join(GRASP_TERMS)})")
    _check(not (c.reward.seat_when_lifted and c.reward.unheld_seat == "current"), "reward.seat_when_lifted", "needs reward.unheld_seat at_release or no_gain (under current the seat term always moves)")
    _check(c.reward.seat_approach_height >= 0, "reward.seat_approach_height", f"a height above the seat, m (0: off), got {c.reward.seat_approach_height}")
    _check(c.reward.seat_path in SEAT_PATHS, "reward.seat_path", f"unknown '{c.reward.seat_path}' (choose from {', '.join(SEAT_PATHS)})")
    _check(c.reward.seat_path == "euclid" or c.reward.seat_approach_height > 0, "reward.seat_path", "manhattan measures seat_approach_height's path: set reward.seat_approach_height > 0")
    _check(c.reward.seat_precision_scale > 0, "reward.seat_precision_scale", f"a distance, m (> 0), got {c.reward.seat_precision_scale}")
    _check(c.reward.approach_stiffness_scale > 0, "reward.approach_stiffness_scale", f"a distance, m (> 0), got {c.reward.approach_stiffness_scale}")
    _check(c.reward.grasp_precision_scale > 0, "reward.grasp_precision_scale", f"a distance, m (> 0), got {c.reward.grasp_precision_scale}")
    _check(c.reward.grasp_fingers in (2, 3), "reward.grasp_fingers", f"must be 2 or 3 (of the hand's three fingers), got {c.reward.grasp_fingers}")
    _check(c.reward.failure in FAILURES, "reward.failure", f"unknown '{c.reward.failure}' (choose from {', '.join(FAILURES)})")
    g = c.gripper
    _check(g.response_s >= 0.0, "gripper.response_s", f"must be >= 0 s (got {g.response_s})")
    _check(g.coupling in COUPLINGS, "gripper.coupling", f"unknown coupling '{g.coupling}' (choose from {', '.join(COUPLINGS)})")
    for k in ("alpha_min", "alpha_max"):
        v = getattr(g, k)
        _check(0.0 <= v <= 1.0, f"gripper.{k}", f"alpha bounds lie in [0, 1], got {v}")
    _check(g.alpha_min <= g.alpha_max, "gripper.alpha_min", "must not exceed gripper.alpha_max")
    _check(g.kappa >= 1.0, "gripper.kappa", f"stiffness ratio must be >= 1, got {g.kappa}")
    _check(g.k_soft > 0, "gripper.k_soft", "must be > 0")
    n = len(g.link_lengths)
    _check(n >= 3, "gripper.link_lengths", f"a finger needs at least 3 links, got {n}")
    _check(len(g.theta_open) == n and len(g.theta_closed) == n, "gripper.theta_open", "one rest angle per finger link")
    _check(len(c.objects.parts) > 0, "objects.parts", "the object set is empty")
    for i, p in enumerate(c.objects.parts):
        _check(p.kind in KINDS, f"objects.parts[{i}].kind", f"unknown part kind '{p.kind}' (choose from {', '.join(KINDS)})")
        _check(p.mass is None or p.mass > 0, f"objects.parts[{i}].mass", "must be > 0")
    _check(c.perception.kind in PERCEPTIONS, "perception.kind", f"unknown perception '{c.perception.kind}' (available: {', '.join(PERCEPTIONS)})")
    _check(0 < c.perception.width <= 640 and 0 < c.perception.height <= 480, "perception.width", "image size within 640x480")
    _check(c.perception.kind != "cnn" or min(c.perception.width, c.perception.height) >= 36, "perception.width", "the cnn needs images of at least 36x36")
    weights = c.perception.weights
    _check(not (weights and c.perception.pretrained) or os.path.isfile(os.path.expanduser(weights)), "perception.weights", f"no such file: {weights}")
    _check(c.noise.depth >= 0, "noise.depth", "must be >= 0")
    _check(0.0 <= c.noise.occlusion <= 1.0, "noise.occlusion", f"a probability in [0, 1], got {c.noise.occlusion}")
    for k in ("mass_scale", "friction_scale", "size_scale"):
        lo_hi = getattr(c.randomization, k)
        _check(len(lo_hi) == 2 and 0 < lo_hi[0] <= lo_hi[1], f"randomization.{k}", f"needs [low, high] with 0 < low <= high, got {lo_hi}")
    _check(c.perturbation.rate_hz >= 0, "perturbation.rate_hz", "must be >= 0")
    _check(c.eval.trials > 0, "eval.trials", f"must be > 0, got {c.eval.trials}")
    _check(c.eval.workers is None or c.eval.workers > 0, "eval.workers", "must be > 0")
    _check(c.eval.videos >= 0, "eval.videos", "must be >= 0")
    _check(len(c.report.controllers) > 0, "report.controllers", "needs at least one controller")
    _check(c.report.min_trials >= 1, "report.min_trials", "must be >= 1")
    _check(c.demos.expert in EXPERTS, "demos.expert", f"unknown expert '{c.demos.expert}' (choose from {', '.join(EXPERTS)})")
    _check(c.demos.episodes > 0, "demos.episodes", f"must be > 0, got {c.demos.episodes}")
    _check(0.0 <= c.demos.beta <= 1.0, "demos.beta", f"a probability in [0, 1], got {c.demos.beta}")
    _check(c.demos.joint_speed_scale > 0, "demos.joint_speed_scale", "must be > 0")


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
