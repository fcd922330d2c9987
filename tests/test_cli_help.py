"""Every command, argument and option of the CLI says what it is (issue 29): non-empty help,
none of it pointing at an issue tracker; ``--version``."""
from __future__ import annotations

import re

import typer

import rocklab
from rocklab.cli import app


def _commands(cmd, path: tuple[str, ...] = ()):
    """Every command under ``cmd`` (typer's click, or click itself for a plugin analysis)."""
    yield path, cmd
    if hasattr(cmd, "list_commands"):
        ctx = cmd.context_class(cmd)
        for name in cmd.list_commands(ctx):
            sub = cmd.get_command(ctx, name)
            if sub is not None:
                yield from _commands(sub, path + (name,))


def test_every_command_and_parameter_has_help_and_none_names_an_issue():
    root = typer.main.get_command(app)
    seen, problems = 0, []
    for path, cmd in _commands(root):
        where = "rocklab " + " ".join(path)
        text = (cmd.help or "") + (cmd.short_help or "")
        if not text.strip():
            problems.append(f"{where}: no help")
        if re.search(r"\bissues?\b", text, re.I):
            problems.append(f"{where}: help refers to an issue: {text!r}")
        for p in cmd.params:
            seen += 1
            help_text = getattr(p, "help", None) or ""
            if not help_text.strip():
                problems.append(f"{where} {p.name}: no help")
            if re.search(r"\bissues?\b", help_text, re.I):
                problems.append(f"{where} {p.name}: help refers to an issue: {help_text!r}")
    assert seen > 50
    assert not problems, "\n".join(problems)


def test_version_prints_rocklabs_version_and_exits_0(cli):
    res = cli.invoke(app, ["--version"])
    assert res.exit_code == 0
    assert res.output.strip() == f"rocklab {rocklab.__version__}"


def test_the_readme_leads_with_the_quick_demo_and_lists_every_command():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "README.md").read_text()
    first = re.search(r"rocklab run (\S+)", text)  # the first command a reader meets
    assert first.group(1) == "specs/quick_demo.yaml"
    table = text[text.index("## Commands"):]
    for name in typer.main.get_command(app).list_commands(None):
        assert f"`rocklab {name}" in table, name
    for link in re.findall(r"\]\(([^)#]+)\)", text):
        if not link.startswith("http"):
            assert (root / link).exists(), link
    assert "design/lab-dataset-format.md" not in text
