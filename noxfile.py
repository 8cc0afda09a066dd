"""nox sessions. They run in the project's own .venv (venv_backend none): the stack (torch, MuJoCo,
TorchRL, MLflow) is large, and one environment keeps every session on the same versions."""

import nox

nox.options.default_venv_backend = "none"
nox.options.sessions = ["tests", "lint", "typing"]


@nox.session
def tests(session: nox.Session) -> None:
    session.run("python", "-m", "pytest", "-n", "auto", "--dist", "loadfile", *session.posargs)  # the README's command


@nox.session
def lint(session: nox.Session) -> None:
    session.run("ruff", "check", "nasra", "tests", "noxfile.py")


@nox.session
def typing(session: nox.Session) -> None:
    session.run("mypy", "nasra")


@nox.session(default=False)
def bench(session: nox.Session) -> None:
    """Speed figures (not a test): nox -s bench -- [hydra overrides]."""
    session.run("nasra", "bench", *session.posargs)
