"""Controllers: every one is built from the `controller` config group with `_target_`."""

from __future__ import annotations

from hydra.errors import InstantiationException
from hydra.utils import instantiate

from nasra.config import ConfigError, NasraConfig


def make_controller(cfg: NasraConfig):
    from nasra.cli import UserError as UserErrorBase

    spec = dict(cfg.controller or {})
    if "_target_" not in spec:
        raise ConfigError(f"controller '{spec.get('name', '?')}' is not runnable here (no _target_ in its config)")
    name = spec.setdefault("name", spec["_target_"].rsplit(".", 1)[-1])  # passed on: a learned policy finds its checkpoint by it
    spec.pop("hparams", None)  # training hyperparameters (nasra train); `debug=smoke` adds them to any controller
    try:
        controller = instantiate(spec, _convert_="all")
    except InstantiationException as e:
        cause = e.__cause__
        while cause is not None and not isinstance(cause, (ConfigError, UserErrorBase)):
            cause = cause.__cause__
        if cause is not None:
            raise cause from None
        raise ConfigError(f"controller '{name}': {str(e).splitlines()[-1]}") from None
    controller.name = name
    return controller
