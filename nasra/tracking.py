"""MLflow: one place that knows the store (embedded sqlite under runs/ unless logger.tracking_uri)."""

from __future__ import annotations

import subprocess
from pathlib import Path

from nasra.config import LoggerConfig

DEFAULT_STORE = Path("runs")


def tracking_uri(logger: LoggerConfig) -> str:
    if logger.tracking_uri:
        return logger.tracking_uri
    DEFAULT_STORE.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{(DEFAULT_STORE / 'mlflow.db').resolve()}"


def experiment_id(logger: LoggerConfig) -> str:
    """Set the tracking URI and return the experiment id (created with a local artifact root if new)."""
    import mlflow

    uri = tracking_uri(logger)
    mlflow.set_tracking_uri(uri)
    exp = mlflow.get_experiment_by_name(logger.experiment)
    if exp is not None:
        return exp.experiment_id
    artifacts = None
    if uri.startswith("sqlite:///"):
        root = Path(uri[len("sqlite:///") :]).parent / "mlartifacts"
        artifacts = root.resolve().as_uri()
    return mlflow.create_experiment(logger.experiment, artifact_location=artifacts)


def git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent)
        commit = out.stdout.strip() or "unknown"
        return commit + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
