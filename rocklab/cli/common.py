"""The one error helper of the CLI, and its consoles.

Exit codes: 0 ok, 1 the run failed, 2 bad input. A bad input prints one line per problem,
``file:line: field: message (got value)``, and never a traceback. Only typer, rich and the
standard library are imported here, so ``rocklab --help`` stays fast.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any, Iterator, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

err = Console(stderr=True)
out = Console()

_UNSET = object()


class InputError(Exception):
    """Bad input found by the CLI itself: ``file:line: field: message (got value)``."""

    def __init__(self, message: str, *, file: Any = None, line: int | None = None,
                 field: str | None = None, value: Any = _UNSET):
        self.file, self.line, self.field, self.value = file, line, field, value
        super().__init__(format_problem(message, file=file, line=line, field=field, value=value))


def format_problem(message: str, *, file: Any = None, line: int | None = None,
                   field: str | None = None, value: Any = _UNSET) -> str:
    """``file:line: field: message (got value)``; absent parts are left out."""
    where = "" if file is None else (f"{file}:{line}" if line is not None else str(file))
    text = message if value is _UNSET else f"{message} (got {_short(value)})"
    parts = [p for p in (where, field, text) if p]
    return ": ".join(parts)


def _short(value: Any, limit: int = 60) -> str:
    item = getattr(value, "item", None)  # numpy scalars print as plain numbers
    if callable(item) and getattr(value, "shape", None) == ():
        value = item()
    s = repr(value)
    return s if len(s) <= limit else s[: limit - 3] + "..."


def bad_input(message: str, *, file: Any = None, line: int | None = None,
              field: str | None = None, value: Any = _UNSET) -> NoReturn:
    """Print an input error and exit with code 2."""
    text = format_problem(message, file=file, line=line, field=field, value=value)
    err.print(f"[bold red]error:[/] {escape(text)}", highlight=False, soft_wrap=True)
    raise typer.Exit(2)


def failed(message: str) -> NoReturn:
    """Print a failed run and exit with code 1."""
    err.print(f"[bold red]run failed:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(1)


def warn(message: str) -> None:
    """A visible warning on stderr (the command goes on)."""
    err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)


def note(message: str) -> None:
    """A notice on stderr (the command goes on)."""
    err.print(f"note: {escape(message)}", highlight=False, soft_wrap=True)


@contextlib.contextmanager
def input_errors(prefix: str = "") -> Iterator[None]:
    """Turn the input errors of rocklab (spec, data set, CLI) into exit 2.

    ``prefix`` (for example ``"--start"``) is put in front of the message.
    """
    from rocklab.spec.loader import SpecError

    try:
        yield
    except (SpecError, InputError) as exc:
        bad_input(f"{prefix}: {exc}" if prefix else str(exc))
    except ValueError as exc:
        from rocklab.data.dataset import DatasetError

        if isinstance(exc, DatasetError):
            bad_input(f"{prefix}: {exc}" if prefix else str(exc))
        raise


MAX_WORKERS = 1024
"""Most worker processes a command may start (far beyond any machine; more is a typo)."""


def validated_options(model_cls: Any, values: dict[str, Any], flags: dict[str, str]) -> Any:
    """Command-line options validated by their pydantic model, as a spec file is: exit 2 naming
    the option (``flags``: field -> ``--option``) and the value given."""
    from pydantic import ValidationError

    try:
        return model_cls(**values)
    except ValidationError as exc:
        e = exc.errors()[0]
        name = str(e["loc"][0]) if e.get("loc") else ""
        msg = e["msg"].removeprefix("Value error, ")
        bad_input(msg, field=flags.get(name, "--" + name.replace("_", "-")),
                  value=e.get("input", _UNSET) if not isinstance(e.get("input"), dict) else _UNSET)


def workers_option(help: str) -> Any:
    """The ``--workers`` option of a command that starts worker processes (1 to
    :data:`MAX_WORKERS`; default ``None``: the command's own, one per core); ``help`` says what
    the workers run."""
    return typer.Option(None, "--workers", min=1, max=MAX_WORKERS, help=help)


def check_output_dir(path: Path, option: str = "--out") -> Path:
    """An output folder that exists as a folder or can be made; exit 2 otherwise."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        bad_input("names an existing file, not a folder", field=option, value=str(path))
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        bad_input(f"cannot make a folder under the file {probe}", field=option, value=str(path))
    if probe.exists() and not os.access(probe, os.W_OK | os.X_OK):
        bad_input(f"{probe} is not writable", field=option, value=str(path))
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        bad_input(f"cannot create the folder: {exc.strerror or exc}", field=option, value=str(path))
    return path


def check_output_file(path: Path, option: str) -> Path:
    """An output file whose folder exists or can be made and that is not a folder; exit 2 otherwise."""
    path = Path(path)
    if path.is_dir():
        bad_input("names a folder; give a file name", field=option, value=str(path))
    check_output_dir(path.parent if str(path.parent) else Path("."), option)
    if path.exists() and not os.access(path, os.W_OK):
        bad_input("the file is not writable", field=option, value=str(path))
    return path
