"""Console output and exit helpers shared by the CLI modules (exit 1: run failed, 2: bad input)."""
from __future__ import annotations

import typer
from rich.console import Console

err = Console(stderr=True)
out = Console()


def bad_input(message: str) -> None:
    """Print ``message`` as an input error and exit with code 2."""
    err.print(f"[bold red]error:[/] {message}", highlight=False, markup=True)
    raise typer.Exit(2)


def failed(message: str) -> None:
    """Print ``message`` as a failed run and exit with code 1."""
    err.print(f"[bold red]run failed:[/] {message}", highlight=False)
    raise typer.Exit(1)
