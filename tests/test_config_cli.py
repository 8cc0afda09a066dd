"""Config errors end with one line naming the key and exit code 2; the design card's forms parse."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nasra.cli import CONF_DIR, compose_config, main


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    err = capsys.readouterr().err.strip()
    return int(exc.value.code), err


@pytest.mark.parametrize(
    "override, key",
    [
        ("cell.timstep=0.001", "timstep"),
        ("reward.w2=-1", "reward.w2"),
        ("reward.w4=-0.5", "reward.w4"),
        ("gripper.alpha_max=1.5", "gripper.alpha_max"),
        ("gripper.alpha_min=-0.1", "gripper.alpha_min"),
        ("gripper.coupling=loose", "gripper.coupling"),
        ("cell.seat_layout=random", "cell.seat_layout"),
        ("objects.parts.0.kind=cube", "kind"),
        ("controller=nope", "controller/nope"),
        ("eval.trials=0", "eval.trials"),
        ("+objects=nope", "objects/nope"),
    ],
)
def test_bad_config_is_one_line_exit_2(capsys, override, key):
    code, err = run_cli(capsys, "eval", override)
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert key in err
    assert "Traceback" not in err


def test_real_process_exit_code_and_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "nasra.cli", "sim", "gripper.coupling=loose"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("nasra sim: error: gripper.coupling")
    assert "Traceback" not in proc.stderr


def test_design_card_forms_compose():
    assert compose_config("train", ["controller=ppo"]).controller["name"] == "ppo"
    unseen = compose_config("eval", ["+objects=unseen"]).objects
    assert unseen.name == "unseen" and {p.kind for p in unseen.parts} == {"cylinder", "sphere"}
    assert compose_config("eval", []).objects.name == "seen"
    compose_config("report", [])


def test_every_group_option_composes():
    for group in sorted(p for p in CONF_DIR.iterdir() if p.is_dir() and p.name not in ("hydra",)):
        for option in sorted(group.glob("*.yaml")):
            prefix = "+" if group.name == "objects" else ""
            config = "train" if group.name == "collector" else "sim"  # collector sets controller.hparams.collector (training only)
            cfg = compose_config(config, [f"{prefix}{group.name}={option.stem}"])
            assert cfg is not None, option


def test_switches_turn_sources_off():
    cfg = compose_config("sim", ["noise=off", "perturbation=off", "randomization=off"])
    assert not cfg.noise_enabled and not cfg.perturbation_enabled
    assert cfg.randomization.size_scale == [1.0, 1.0]


def test_help_lists_commands(capsys):
    main(["--help"])
    out = capsys.readouterr().out
    for command in ("train", "eval", "report", "sim", "export-xml", "gripper", "bench"):
        assert command in out


def test_export_xml_loads_in_mujoco(tmp_path: Path):
    import mujoco

    out = tmp_path / "cell.xml"
    main(["export-xml", f"out={out}", f"hydra.run.dir={tmp_path / 'run'}"])
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 6 + 9  # six arm servos, nine finger-joint actuators


def test_bench_latency_runs_under_the_default_mdp():
    from nasra.bench import policy_latency_ms

    ms = policy_latency_ms(compose_config("sim", []), calls=5)  # raised "this policy was trained with ..." before
    assert np.isfinite(ms) and ms > 0.0


def test_the_steal_meter_counts_the_hypervisors_share_of_the_interval_not_of_the_uptime(monkeypatch):
    from collections import namedtuple

    import nasra.steal

    times = namedtuple("scputimes", "user nice system idle iowait irq softirq steal guest guest_nice")
    readings = iter([times(1000, 0, 100, 5000, 0, 0, 0, 900, 50, 0), times(1060, 0, 110, 5010, 0, 0, 0, 920, 80, 0),
                     times(1060, 0, 110, 5010, 0, 0, 0, 920, 80, 0)])  # fmt: skip
    monkeypatch.setattr(nasra.steal.psutil, "cpu_times", lambda: next(readings))
    meter = nasra.steal.StealMeter()
    assert meter.share() == pytest.approx(20 / 100)  # 60 user + 10 system + 10 idle + 20 steal; guest is inside user
    assert np.isnan(meter.share())  # no time passed since the last reading


def test_importing_nasra_makes_openmp_threads_sleep_at_barriers_unless_the_user_chose_a_policy():
    """Spinning OpenMP threads made a 2-thread PPO minibatch step 2-10x slower than PASSIVE beside two busy
    processes (scripts/omp_wait_probe.py hogs=2); libgomp reads the policy when torch loads it, so nasra sets it first."""
    code = "import os, nasra, torch; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    assert subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout.strip() == "PASSIVE"
    mine = subprocess.run([sys.executable, "-c", code], env=env | {"OMP_WAIT_POLICY": "ACTIVE"}, capture_output=True, text=True, check=True)
    assert mine.stdout.strip() == "ACTIVE"
