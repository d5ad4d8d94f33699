"""The README shows real output: its `quadsym gains` and `simulate` examples are re-run and compared line for line."""

import re
import shlex
import subprocess
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _console_examples():
    """(command, expected output) for every `$ quadsym gains|simulate ...` line of a console block."""
    text = README.read_text()
    examples = []
    for block in re.findall(r"```console\n(.*?)```", text, flags=re.S):
        lines = block.splitlines()
        for k, line in enumerate(lines):
            if not line.startswith(("$ quadsym gains", "$ quadsym simulate")):
                continue
            output = []
            for following in lines[k + 1:]:
                if following.startswith("$ "):
                    break
                output.append(following)
            examples.append((line[2:], output))
    return examples


EXAMPLES = _console_examples()


def test_readme_has_console_examples():
    assert len(EXAMPLES) >= 3


@pytest.mark.parametrize("command, expected", EXAMPLES, ids=[c for c, _ in EXAMPLES])
def test_console_example_is_real_output(command, expected, quadsym_exe, clean_env, tmp_path):
    argv = shlex.split(command)
    done = subprocess.run([quadsym_exe, *argv[1:]], capture_output=True, text=True, env=clean_env, cwd=tmp_path,
                          timeout=120)
    shown = (done.stdout + done.stderr).splitlines()
    timing = "  wall_time_s"  # the one line that differs between runs
    assert [x for x in shown if not x.startswith(timing)] == [x for x in expected if not x.startswith(timing)]


PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


@pytest.mark.parametrize("code", PYTHON_BLOCKS, ids=[f"python block {k}" for k in range(len(PYTHON_BLOCKS))])
def test_python_examples_run(code, tmp_path, monkeypatch, capsys):
    assert PYTHON_BLOCKS
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    printed = capsys.readouterr().out
    assert "AxisGains(x: Kr=0.635 kg/s" in printed  # the comment's figures are the real ones
