"""MLflow: one place that knows the store (embedded sqlite under runs/ unless logger.tracking_uri)."""

from __future__ import annotations

import fcntl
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
    if not uri.startswith("sqlite:///"):
        return _get_or_create(logger.experiment, None)
    db = Path(uri[len("sqlite:///") :])
    # Two processes that open a new sqlite store at once both create its tables, and one fails (`table
    # experiments already exists`): jobs started side by side by hand, not only through `-m`. A lock file
    # beside the store makes the first contact one at a time.
    with open(db.with_name(db.name + ".lock"), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            return _get_or_create(logger.experiment, (db.parent / "mlartifacts").resolve().as_uri())
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _get_or_create(name: str, artifacts: str | None) -> str:
    import mlflow
    from mlflow.exceptions import MlflowException

    exp = mlflow.get_experiment_by_name(name)
    if exp is not None:
        return exp.experiment_id
    try:
        return mlflow.create_experiment(name, artifact_location=artifacts)
    except MlflowException:  # another client of a remote server made it first
        exp = mlflow.get_experiment_by_name(name)
        if exp is None:
            raise
        return exp.experiment_id


def check_store(logger: LoggerConfig, timeout_s: float = 5.0) -> None:
    """Fail early, in one line (UserError), when logger.tracking_uri cannot work: an HTTP(S) tracking
    server that does not answer /health, or a sqlite file whose directory cannot be made. (MLflow itself
    retries an unreachable server for minutes, then raises a traceback.)"""
    import urllib.error
    import urllib.request

    from nasra.cli import UserError

    uri = logger.tracking_uri
    if not uri:
        return
    scheme = uri.split(":", 1)[0].lower() if ":" in uri else ""
    if scheme in ("http", "https"):
        try:
            with urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=timeout_s) as r:  # noqa: S310 - the user's own URI
                r.read(16)
        except urllib.error.HTTPError as e:
            raise UserError(f"logger.tracking_uri={uri}: answers, but not as an MLflow tracking server (HTTP {e.code} on /health)") from None
        except (urllib.error.URLError, OSError, ValueError) as e:
            reason = getattr(e, "reason", e)
            raise UserError(f"logger.tracking_uri={uri}: no MLflow tracking server answers ({reason}); start one with `nasra server`") from None
    elif scheme == "sqlite":
        path = uri[len("sqlite:///") :] if uri.startswith("sqlite:///") else ""
        if path and path != ":memory:":
            try:
                Path(path).parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise UserError(f"logger.tracking_uri={uri}: cannot make the store's directory ({e.strerror})") from None


def git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent)
        commit = out.stdout.strip() or "unknown"
        return commit + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
