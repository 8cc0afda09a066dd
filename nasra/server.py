"""`nasra server`: MLflow's own tracking server (`mlflow server`), bound to 127.0.0.1 by default, with a
sqlite (or PostgreSQL) backend and a served artifact root, for the runs of a sweep on many processes or
machines: `logger.tracking_uri=http://<host>:<port>` on every run. It runs until Ctrl-C."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
from pathlib import Path

from nasra.config import NasraConfig

STORE = Path("runs/tracking")  # default backend (mlflow.db) and artifact root (mlartifacts), git-ignored like all of runs/


def command(cfg: NasraConfig) -> list[str]:
    """The `mlflow server` command line for cfg.server (checked; raises UserError)."""
    from nasra.cli import UserError

    s = cfg.server
    if not 0 < s.port < 65536:
        raise UserError(f"server.port: must lie in 1..65535, got {s.port}")
    if s.workers < 1:
        raise UserError(f"server.workers: must be >= 1, got {s.workers}")
    backend = s.backend_store_uri
    if not backend:
        STORE.mkdir(parents=True, exist_ok=True)
        backend = f"sqlite:///{(STORE / 'mlflow.db').resolve()}"
    elif backend.startswith(("postgresql", "postgres")):
        try:
            import psycopg2  # noqa: F401
        except ImportError:
            raise UserError("server.backend_store_uri: PostgreSQL needs psycopg2: pip install 'nasra[postgres]'") from None
    artifacts = s.artifacts_destination or str((STORE / "mlartifacts").resolve())
    with socket.socket(socket.AF_INET6 if ":" in s.host else socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind((s.host, s.port))
        except OSError as e:
            raise UserError(f"server: cannot listen on {s.host}:{s.port} ({e.strerror}); pick another server.port") from None
    mlflow = shutil.which("mlflow", path=str(Path(sys.executable).parent)) or shutil.which("mlflow")
    exe = [mlflow] if mlflow else [sys.executable, "-m", "mlflow"]
    cmd = [*exe, "server", "--host", s.host, "--port", str(s.port), "--workers", str(s.workers),
           "--backend-store-uri", backend, "--artifacts-destination", artifacts]  # fmt: skip
    if s.allowed_hosts:
        cmd += ["--allowed-hosts", s.allowed_hosts]
    return cmd


def main(cfg: NasraConfig, run_dir: Path) -> int:
    cmd = command(cfg)
    s = cfg.server
    backend, artifacts = cmd[cmd.index("--backend-store-uri") + 1], cmd[cmd.index("--artifacts-destination") + 1]
    host = "127.0.0.1" if s.host in ("0.0.0.0", "::") else s.host
    print(f"nasra server: MLflow tracking server on http://{s.host}:{s.port} (backend {backend}, artifacts {artifacts})")
    print(f"  log to it:   nasra eval -m controller=pid_rigid,impedance_soft,ppo logger.tracking_uri=http://{host}:{s.port}")
    print(f"  report:      nasra report logger.tracking_uri=http://{host}:{s.port}   (Ctrl-C stops the server)", flush=True)
    if s.host not in ("127.0.0.1", "localhost", "::1"):
        print("nasra server: warning: listening beyond loopback, without authentication; use it on a trusted network only", file=sys.stderr)
    (run_dir / "server.txt").write_text(" ".join(cmd) + "\n")
    proc = subprocess.Popen(cmd)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
        print("nasra server: stopped")
        return 0
