"""The test suite's own hygiene (issue 30 item 6): read with ``ast``, never run.

* No test file imports another file of the test folders (a test module, a conftest, a helper
  such as the old ``tests/results/_fakes.py``), by name (``import test_x``, ``from test_x
  import``, ``from tests... import``, a relative import, ``importlib.import_module("test_x")``)
  or by path (``spec_from_file_location``, ``SourceFileLoader``, ``runpy.run_path``): that
  works only while pytest puts the folder on ``sys.path`` and ties the files together. What
  several files share is a fixture of the nearest common ``conftest.py``.
* The CLI runner is defined once, the ``cli`` fixture of ``tests/conftest.py``: no
  ``CliRunner()`` anywhere else (module level or inside a test).
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TEST_ROOTS = [ROOT / "tests", *sorted((ROOT / "plugins").glob("*/tests"))]

#: imports of a test-folder file that stay, with the reason
ALLOWED_IMPORTS = {
    # the bonded case of the threaded-kernel tests is a script run in a fresh process per
    # thread count (numba sizes its pool at start); the test builds the same case in process
    ("tests/engine/test_threads.py", "threads_case"),
}
#: CliRunner() outside tests/conftest.py that stays, with the reason (none: the hypothesis
#: properties of test_fuzz_inputs.py take the session-scoped fixture too)
ALLOWED_CLI_RUNNERS: set[str] = set()

LOADERS_BY_PATH = {"spec_from_file_location", "SourceFileLoader", "SourcelessFileLoader",
                   "run_path"}


def _test_files() -> list[Path]:
    return sorted(p for root in TEST_ROOTS for p in root.rglob("*.py"))


def _local_modules() -> set[str]:
    """The names a file of the test folders is importable as while pytest runs."""
    return {p.stem for p in _test_files()} | {"tests"}


def _callee(node: ast.Call) -> str:
    f = node.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""


def problems(source: str, rel: str, local: set[str]) -> list[str]:
    """What in ``source`` (the file ``rel``) breaks the rules above."""
    out = []
    tree = ast.parse(source, rel)
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                out.append(f"{rel}:{node.lineno}: relative import")
                continue
            names = [node.module or ""]
        elif isinstance(node, ast.Call):
            callee = _callee(node)
            if callee in LOADERS_BY_PATH:
                out.append(f"{rel}:{node.lineno}: {callee}() loads a file by path")
            elif callee == "import_module" and node.args and isinstance(node.args[0], ast.Constant):
                names = [str(node.args[0].value)]
            elif callee == "CliRunner" and Path(rel).name != "conftest.py" \
                    and rel not in ALLOWED_CLI_RUNNERS:
                out.append(f"{rel}:{node.lineno}: CliRunner() (use the cli fixture of tests/conftest.py)")
        for name in names:
            top = name.split(".")[0]
            if (top in local or top.startswith("test_")) and (rel, top) not in ALLOWED_IMPORTS:
                out.append(f"{rel}:{node.lineno}: imports the test-folder module {name!r}")
    return out


def test_no_test_file_imports_another_and_the_cli_runner_is_the_fixture():
    files = _test_files()
    assert len(files) > 50 and (ROOT / "tests" / "conftest.py") in files
    local = _local_modules()
    found = [msg for p in files
             for msg in problems(p.read_text(encoding="utf-8"), p.relative_to(ROOT).as_posix(), local)]
    assert not found, "\n".join(found)


def test_every_allowed_import_is_still_there():
    """An exception that is no longer needed is removed from the list."""
    for rel, name in ALLOWED_IMPORTS:
        tree = ast.parse((ROOT / rel).read_text(encoding="utf-8"))
        assert any(isinstance(n, ast.Import) and any(a.name == name for a in n.names)
                   for n in ast.walk(tree)), (rel, name)
    for rel in ALLOWED_CLI_RUNNERS:
        assert "CliRunner(" in (ROOT / rel).read_text(encoding="utf-8"), rel


@pytest.mark.parametrize("source", [
    "from test_run_spec import BASE, write\n",
    "import test_effects\n",
    "from tests.results import _fakes\n",
    "import _fakes\n",
    "from . import helpers\n",
    "import importlib\nimportlib.import_module('test_effects')\n",
    "import importlib.util\nimportlib.util.spec_from_file_location('f', 'tests/results/f.py')\n",
    "from typer.testing import CliRunner\nrunner = CliRunner()\n",
    "from typer.testing import CliRunner\ndef test_x():\n    CliRunner().invoke(None)\n",
])
def test_the_checker_sees_each_kind_of_violation(source):
    assert problems(source, "tests/test_x.py", {"_fakes", "tests"}), source


def test_the_checker_lets_the_package_and_conftest_runners_be():
    ok = ("import rocklab.runner\nfrom rocklab.cli import app\nimport json\n"
          "code = 'from typer.testing import CliRunner; CliRunner()'\n")
    assert problems(ok, "tests/test_x.py", {"_fakes", "tests"}) == []
    assert problems("from typer.testing import CliRunner\nr = CliRunner()\n", "tests/conftest.py",
                    set()) == []
