"""Controllers: every one is built from the `controller` config group with `_target_`."""

from __future__ import annotations

from hydra.utils import instantiate

from nasra.config import ConfigError, NasraConfig


def make_controller(cfg: NasraConfig):
    spec = dict(cfg.controller or {})
    if "_target_" not in spec:
        raise ConfigError(f"controller '{spec.get('name', '?')}' is not runnable here (no _target_ in its config)")
    name = spec.pop("name", spec["_target_"].rsplit(".", 1)[-1])
    controller = instantiate(spec, _convert_="all")
    controller.name = name
    return controller
