"""The README shows real output, and every code block in it is run: console examples are re-run and
compared line for line (`...` elides lines), Python blocks are executed, the shell blocks' commands are
run or checked, the C example compiles against an export with the strict flags, and the citation is
well-formed."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text()
BLOCKS = re.findall(r"```(\w+)\n(.*?)```", TEXT, flags=re.S)


def _console_blocks():
    """Per console block, its `$ quadsym ...` commands with the output shown under each."""
    blocks = []
    for kind, block in BLOCKS:
        if kind != "console":
            continue
        lines = block.splitlines()
        examples = []
        for k, line in enumerate(lines):
            if not line.startswith("$ quadsym "):
                continue
            output = []
            for following in lines[k + 1:]:
                if following.startswith("$ "):
                    break
                output.append(following)
            examples.append((line[2:].split("  #")[0].strip(), output))
        if examples:
            blocks.append(examples)
    return blocks


CONSOLE = _console_blocks()
EXAMPLES = [example for block in CONSOLE for example in block]
TIMING = "  wall_time_s"  # the one line that differs between runs


def test_every_block_is_of_a_kind_the_tests_run():
    assert {kind for kind, _ in BLOCKS} <= {"console", "python", "sh", "c", "bibtex", "toml"}
    assert len(EXAMPLES) >= 5


def _matches(shown, expected):
    """``expected`` in order within ``shown``; a line ``...`` stands for any number of lines."""
    if not any(line.strip() == "..." for line in expected):
        return shown == expected
    position = 0
    for line in expected:
        if line.strip() == "...":
            continue
        try:
            position = shown.index(line, position) + 1
        except ValueError:
            return False
    return True


@pytest.mark.parametrize("block", CONSOLE, ids=[b[0][0] for b in CONSOLE])
def test_console_example_is_real_output(block, quadsym_exe, clean_env, tmp_path):
    """Each block's commands in order, in one directory (a later one may read what an earlier one wrote)."""
    for command, expected in block:
        argv = shlex.split(command)
        done = subprocess.run([quadsym_exe, *argv[1:]], capture_output=True, text=True, env=clean_env,
                              cwd=tmp_path, timeout=900)
        shown = [x for x in (done.stdout + done.stderr).splitlines() if not x.startswith(TIMING)]
        if not expected:  # a command shown without its output: it must succeed
            assert done.returncode == 0, (command, done.stderr)
            continue
        assert _matches(shown, [x for x in expected if not x.startswith(TIMING)]), command + "\n" + "\n".join(shown)


PYTHON_BLOCKS = [code for kind, code in BLOCKS if kind == "python"]


@pytest.mark.parametrize("code", PYTHON_BLOCKS, ids=[f"python block {k}" for k in range(len(PYTHON_BLOCKS))])
def test_python_examples_run(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    printed = capsys.readouterr().out
    assert printed.strip()
    if "design_gains" in code:
        assert "AxisGains(x: Kr=0.635 kg/s" in printed  # the comment's figures are the real ones


def test_shell_blocks_name_real_targets_and_the_activation_works(repo, clean_env):
    makefile = (repo / "Makefile").read_text()
    for kind, block in BLOCKS:
        if kind != "sh":
            continue
        for line in block.splitlines():
            words = line.split("#")[0].split()
            if words[:1] == ["make"]:
                assert re.search(rf"^{re.escape(words[1])}:", makefile, flags=re.M), line
    venv = Path(sys.executable).parent
    done = subprocess.run(["bash", "-c", f". {venv}/activate && command -v quadsym && quadsym gains --json"],
                          capture_output=True, text=True, env=clean_env)
    assert done.returncode == 0 and done.stdout.splitlines()[0] == str(venv / "quadsym"), done.stderr
    shown = subprocess.run(["make", "-s", "--no-print-directory", "activate", f"STAMP={repo / 'pyproject.toml'}"],
                           cwd=repo, capture_output=True, text=True)
    assert shown.stdout.strip() == ". .venv/bin/activate"


def test_c_example_compiles_against_an_export(quadsym_exe, clean_env, tmp_path):
    (code,) = [c for kind, c in BLOCKS if kind == "c"]
    export = tmp_path / "controller"
    done = subprocess.run([quadsym_exe, "export-c", "--out", str(export)], capture_output=True, text=True,
                          env=clean_env)
    assert done.returncode == 0, done.stderr
    (tmp_path / "readme.c").write_text(code)
    cc = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-c", "readme.c",
                         "-I", str(export)], cwd=tmp_path, capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr


def test_citation_is_complete():
    (bib,) = [c for kind, c in BLOCKS if kind == "bibtex"]
    for field in ("author", "title", "journal", "volume", "number", "pages", "year", "doi"):
        assert re.search(rf"^\s*{field}\s*=", bib, flags=re.M), field
    assert re.search(r"doi\s*=\s*\{(.*?)\}", bib).group(1) in TEXT.split("```")[0]


SCRIPTS = [block for kind, block in BLOCKS if kind == "console"
           and any(line.startswith("$ ") and not line.startswith("$ quadsym ") for line in block.splitlines())]


@pytest.mark.parametrize("block", SCRIPTS, ids=[f"console script {k}" for k in range(len(SCRIPTS))])
def test_console_blocks_with_other_commands_run_in_order(block, clean_env, tmp_path):
    """A block that mixes quadsym with make, cd, a built program: every `$` line, in order, in one shell."""
    commands = [line[2:].split("  #")[0].strip() for line in block.splitlines() if line.startswith("$ ")]
    env = dict(clean_env, PATH=f"{Path(sys.executable).parent}:{clean_env.get('PATH', '')}")
    done = subprocess.run(["bash", "-ec", "\n".join(commands)], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]


@pytest.mark.parametrize("text", [b for kind, b in BLOCKS if kind == "toml"], ids=lambda t: t.splitlines()[0][:40])
def test_design_file_examples_load(text, tmp_path):
    from quadsym import design_gains, load_design

    path = tmp_path / "design.toml"
    path.write_text(text)
    assert design_gains(load_design(path)).axes
