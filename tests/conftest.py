"""Shared fixtures: the real, composed and validated project config."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

import nasra
from nasra.config import NasraConfig, load

CONF_DIR = str((Path(nasra.__file__).parent / "conf").resolve())


def compose_cfg(config_name: str = "sim", overrides: Sequence[str] = ()) -> NasraConfig:
    """Compose `nasra/conf/<config_name>.yaml` with Hydra's compose API and validate it."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return load(compose(config_name, overrides=list(overrides)))


@pytest.fixture
def cfg_factory() -> Callable[..., NasraConfig]:
    """`cfg_factory(config_name="sim", overrides=[...])` -> NasraConfig; Hydra's global state is
    cleared after each composition and again at teardown."""

    def make(config_name: str = "sim", overrides: Sequence[str] = ()) -> NasraConfig:
        return compose_cfg(config_name, overrides)

    yield make
    GlobalHydra.instance().clear()
