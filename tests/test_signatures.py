"""Narrow signatures (issue 30 item 3): no function or method of rocklab (nor of the example
plugins' sources) takes more than :data:`MAX_PARAMETERS` parameters, read with ``ast``, never run.

Every parameter counts: positional-only, positional, keyword-only, ``*args``, ``**kwargs`` and
``self``/``cls``; nested functions, methods and lambdas too. Where more values belong together
they travel as a validated object, a NamedTuple or a small dataclass
(``SpecimenSpec``/``Genesis`` for genesis, ``BlindProgramme`` for a synthetic data set,
``DiagnosisOptions``, ``KernelBook``...). The one exception is a typer command of
``rocklab/cli/``, which has one parameter per command-line option: a function there that is
decorated ``@<app>.command(...)`` or registered ``<app>.command(...)(f)``.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE_ROOTS = [ROOT / "rocklab", *sorted((ROOT / "plugins").glob("*/src"))]
CLI = ROOT / "rocklab" / "cli"
MAX_PARAMETERS = 12

FUNCTIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)


def parameter_count(node: ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda) -> int:
    a = node.args
    return (len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None)
            + (a.kwarg is not None))


def _command_call(node: ast.expr) -> bool:
    """``<app>.command(...)``: typer's registration of a command."""
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
            and node.func.attr == "command")


def typer_commands(sources: dict[str, str]) -> set[str]:
    """Names of the functions the files ``sources`` ({name: text}) register as typer commands:
    decorated ``@<app>.command(...)``, or passed to one, ``<app>.command(...)(module.f)``."""
    names = set()
    for rel, text in sources.items():
        for node in ast.walk(ast.parse(text, rel)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and any(
                    _command_call(d) for d in node.decorator_list):
                names.add(node.name)
            elif isinstance(node, ast.Call) and _command_call(node.func) and node.args:
                arg = node.args[0]
                if isinstance(arg, (ast.Name, ast.Attribute)):
                    names.add(arg.id if isinstance(arg, ast.Name) else arg.attr)
    return names


def wide_functions(source: str, rel: str, commands: frozenset[str] = frozenset()) -> list[str]:
    """``rel:line name (count)`` of each function in ``source`` over :data:`MAX_PARAMETERS`
    but those named in ``commands`` (the typer commands, for a file of ``rocklab/cli/``)."""
    out = []
    for node in ast.walk(ast.parse(source, rel)):
        if isinstance(node, FUNCTIONS) and parameter_count(node) > MAX_PARAMETERS:
            name = getattr(node, "name", "<lambda>")
            if name not in commands:
                out.append(f"{rel}:{node.lineno} {name} ({parameter_count(node)} parameters)")
    return out


def _cli_commands() -> frozenset[str]:
    return frozenset(typer_commands({str(p): p.read_text(encoding="utf-8")
                                     for p in sorted(CLI.rglob("*.py"))}))


def _sources() -> list[Path]:
    return sorted(p for root in SOURCE_ROOTS for p in root.rglob("*.py"))


def test_no_function_takes_more_than_twelve_parameters():
    wide, commands = [], _cli_commands()
    for path in _sources():
        wide += wide_functions(path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)),
                               commands if CLI in path.parents else frozenset())
    assert not wide, "functions over 12 parameters (group them: a validated object, a " \
                     "NamedTuple or a dataclass):\n" + "\n".join(wide)


def test_the_walk_sees_every_kind_of_function_and_exempts_only_typer_commands():
    src = (
        "import typer\n"
        "app = typer.Typer()\n"
        "def f(a, b, c, d, e, f, g, h, i, j, k, l, m): pass\n"
        "class C:\n"
        "    def m(self, a, b, c, d, e, f, g, h, i, j, k): pass\n"
        "    def n(self, a, b, c, d, e, f, g, h, i, j, *rest, k=1, **kw): pass\n"
        "def outer():\n"
        "    def inner(a, /, b, c, d, e, f, g, h, i, j, k, *, l, m): pass\n"
        "g = lambda a, b, c, d, e, f, g, h, i, j, k, l, m: 0\n"
        "@app.command('x')\n"
        "def cmd(" + ", ".join(f"o{k}=typer.Option(1)" for k in range(13)) + "): pass\n"
        "def registered(" + ", ".join(f"o{k}=1" for k in range(13)) + "): pass\n"
        "def plain(" + ", ".join(f"o{k}=typer.Option(1)" for k in range(13)) + "): pass\n"
        "app.command()(registered)\n"
    )
    commands = frozenset(typer_commands({"x.py": src}))
    assert commands == {"cmd", "registered"}
    names = sorted(w.split()[1] for w in wide_functions(src, "x.py", commands))
    # 13 parameters are too many, 12 (self included) are not; *args and **kwargs count; a
    # function with typer options that is no command is held to the rule
    assert names == sorted(["f", "n", "inner", "<lambda>", "plain"])
    # outside rocklab/cli/ no function is exempt
    assert {"cmd", "registered"} <= {w.split()[1] for w in wide_functions(src, "x.py")}


def test_the_walk_reads_the_whole_package():
    files = _sources()
    assert ROOT / "rocklab" / "engine" / "kernel_template.py" in files
    assert any("rocklab_hertz" in str(p) for p in files)
    # the exemption is used: the calibrate command has one parameter per option
    commands = (CLI / "commands.py").read_text(encoding="utf-8")
    calibrate = next(n for n in ast.walk(ast.parse(commands))
                     if isinstance(n, ast.FunctionDef) and n.name == "calibrate")
    assert parameter_count(calibrate) > MAX_PARAMETERS and "calibrate" in _cli_commands()
