"""Shared fixtures: the real, composed and validated project config, and a migrated MLflow store in each tmp_path."""

from __future__ import annotations

import shutil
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


@pytest.fixture(scope="session")
def empty_store(tmp_path_factory) -> Path:
    """An empty sqlite MLflow store, its tables made by MLflow's own migrations once per session."""
    from mlflow.tracking import MlflowClient

    path = tmp_path_factory.mktemp("template") / "mlflow.db"
    MlflowClient(f"sqlite:///{path}").search_experiments()
    return path


@pytest.fixture(autouse=True)
def _migrated_store(request) -> None:
    """Each test with a tmp_path finds tmp_path/mlflow.db as a copy of empty_store: MLflow's migrations took 7-8 s per
    new store here under load (alembic), about two dozen times a suite. Other names in tmp_path (other.db, db, store/mlflow.db:
    test_jobs_that_open_a_new_store_at_once_all_get_one_experiment) stay new, so creating a store is still tested."""
    if "tmp_path" in request.fixturenames:
        shutil.copy(request.getfixturevalue("empty_store"), request.getfixturevalue("tmp_path") / "mlflow.db")
