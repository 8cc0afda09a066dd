"""`nasra <command> [hydra overrides]`: the first word picks a command, the rest goes to its Hydra app.

Every command composes its config (conf/<config>.yaml), validates it against the typed schemas and
runs in a Hydra run dir (`hydra.run.dir=...` works everywhere). Bad input ends with one line on
stderr and exit code 2.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from pathlib import Path

import hydra
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from nasra.config import ConfigError, NasraConfig, load

CONF_DIR = Path(__file__).parent / "conf"

# command -> (config name, "module:function", one-line help)
COMMANDS: dict[str, tuple[str, str, str]] = {
    "train": ("train", "nasra.rl.train:main", "train the NASRA policy (TorchRL PPO): nasra train controller=ppo"),
    "eval": ("eval", "nasra.evaluate:main", "paired N-trial evaluation of a controller: nasra eval controller=pid_rigid [+objects=unseen]"),
    "report": ("report", "nasra.report:main", "regenerate Table 1, the unseen table and Figure 2 from MLflow"),
    "server": ("server", "nasra.server:main", "MLflow tracking server for sweeps (127.0.0.1:5000): logger.tracking_uri=http://127.0.0.1:5000"),
    "sim": ("sim", "nasra.rollout:simulate", "roll out a controller and print per-episode stats"),
    "export-xml": ("sim", "nasra.rollout:export_xml", "write the composed cell as MJCF (for MuJoCo's viewer): out=cell.xml"),
    "gripper": ("sim", "nasra.rollout:gripper", "characterize the gripper: tip stiffness vs alpha (table + PNG)"),
    "bench": ("sim", "nasra.bench:main", "speed figures: physics ceiling, env overhead"),
    "demos": ("demos", "nasra.rl.demos:record", "record scripted demonstrations for the warm start (controller.hparams.init=bc)"),
}


class UserError(Exception):
    """Bad input found while running (a missing checkpoint, an unknown set): one line, exit 2."""


def fail(command: str, message: str) -> None:
    print(f"nasra {command}: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def one_line(e: BaseException) -> str:
    """Hydra/OmegaConf errors span lines; keep the reason and the available options."""
    lines = [ln.strip() for ln in str(e).splitlines() if ln.strip()]
    cause = e.__cause__
    while cause is not None and not lines:
        lines = [ln.strip() for ln in str(cause).splitlines() if ln.strip()]
        cause = cause.__cause__
    if not lines:
        return type(e).__name__
    head = lines[0]
    options = [ln for ln in lines[1:] if not ln.startswith(("Available", "To append", "full_key", "object_type", "Set the environment"))]
    if any(ln.startswith("Available options") for ln in lines):
        i = next(i for i, ln in enumerate(lines) if ln.startswith("Available options"))
        opts = []
        for ln in lines[i + 1 :]:
            if ln.startswith("Config search path"):
                break
            opts.append(ln)
        return f"{head} (available: {', '.join(opts)})"
    if cause is not None and str(cause).strip():
        return f"{head} {str(cause).strip().splitlines()[0]}"
    return f"{head} {options[0]}" if options else head


def compose_raw(config_name: str, overrides: list[str], hydra_config: bool = False) -> DictConfig:
    """Hydra's compose of nasra/conf/<config_name>.yaml with overrides, outside a Hydra app (hydra_config:
    with the `hydra` node, which a sweep's pre-flight reads for its launcher and sweep dir)."""
    from hydra import compose, initialize_config_dir

    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(config_name, overrides=overrides, return_hydra_config=hydra_config)
    finally:
        GlobalHydra.instance().clear()


def compose_config(config_name: str, overrides: list[str]) -> NasraConfig:
    """Compose and validate a config without running (used for pre-flight checks and by the API)."""
    return load(compose_raw(config_name, overrides))


def _resolve(target: str) -> Callable[[NasraConfig, Path], int | None]:
    module, func = target.split(":")
    return getattr(importlib.import_module(module), func)


def _usage() -> str:
    width = max(len(c) for c in COMMANDS)
    rows = "\n".join(f"  {c:<{width}}  {h}" for c, (_, _, h) in COMMANDS.items())
    return f"usage: nasra <command> [hydra overrides ...]\n\ncommands:\n{rows}\n\n`nasra <command> --help` shows the command's config and groups."


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(_usage())
        return
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        fail(command, f"unknown command '{command}' (choose from {', '.join(COMMANDS)})")
    config_name, target, _ = COMMANDS[command]
    if not any(a.startswith("hydra.job.name=") for a in rest):
        # run dirs: runs/<command>/<time>. Hydra's parser wants the overrides contiguous: before the first one
        # (after flags such as -m), or first of all when there is none (`nasra sim --cfg job`)
        at = next((i for i, a in enumerate(rest) if "=" in a and not a.startswith("-")), 0)
        rest = [*rest[:at], f"hydra.job.name={command}", *rest[at:]]
    passthrough = any(a.startswith("-") and a not in ("-m", "--multirun") for a in rest)
    if not passthrough:
        from nasra.sweep import preflight

        try:  # pre-flight: bad overrides or values (every value of a sweep), an unreachable tracking store or
            # Ray cluster fail here with one line, before Hydra makes a run dir or launches a job
            preflight(command, config_name, rest)
        except (HydraException, OmegaConfBaseException, ConfigError) as e:
            fail(command, one_line(e))
        except UserError as e:
            fail(command, str(e))
        GlobalHydra.instance().clear()
    run = _resolve(target)

    def task(raw: DictConfig) -> None:
        try:
            cfg = load(raw)
            run_dir = Path(HydraConfig.get().runtime.output_dir)
            code = run(cfg, run_dir)
        except (ConfigError, UserError) as e:
            fail(command, str(e))
        except KeyboardInterrupt:
            print(f"nasra {command}: interrupted (what was written so far is kept)", file=sys.stderr)
            raise SystemExit(130) from None
        if code:
            raise SystemExit(code)

    sys.argv = [f"nasra {command}", *rest]
    hydra.main(config_path=str(CONF_DIR), config_name=config_name, version_base="1.3")(task)()


if __name__ == "__main__":  # python -m nasra.cli: run the package's module, so that its UserError is the class the
    from nasra.cli import main as package_main  # other modules raise (this file, run as __main__, has its own copy)

    package_main()
