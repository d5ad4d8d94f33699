"""A design name is data, never code (hardening issue, point 1).

Each injection below was shown to work before the name rule and the escapes: a name
closing a C comment compiled an ``__attribute__((constructor))`` into the export and ran it
in-process under ``simulate --backend c``, and a line break in a name added a Markdown heading
to ``certificate.md``. Two walls are tested separately:

1. the rule (:func:`quadsym.common.escape.check_name`): such a name is refused by the API
   (a ``ValueError`` subclass) and by every command (exit 2, one line, nothing written);
2. the escapes, in case a name ever passes the rule: each language's own parser (the C
   compiler and preprocessor, markdown-it, tomllib) is the independent judge that the text
   stayed text.
"""

import copy
import shutil
import subprocess
import tomllib
from dataclasses import replace

import pytest

from quadsym import preset
from quadsym.common.errors import ParameterError
from quadsym.common.escape import (NAME_RULE, c_comment, c_string, check_name, file_name, markdown_code,
                                   markdown_text, toml_string)
from quadsym.design.params import Design

MARK = "EVILMARK"

#: The injections of the issue, one per language, and a few more of each kind.
INJECTIONS = {
    "c comment close": f"x */ __attribute__((constructor)) static void {MARK}(void) {{ }} /*",
    "c comment open and close": f"a /* b */ int {MARK}; /* c",
    "preprocessor line": f"x\n#define {MARK} 1\nint {MARK}_2;",
    "c trigraph": f"x ??/\nint {MARK};",
    "markdown newline heading": f"x\n# {MARK} heading",
    "markdown table pipe": f"x | {MARK} | y",
    "markdown backtick": f"x` **{MARK}** `y",
    "markdown html": f"<script>{MARK}</script>",
    "toml quote": f'x"\n{MARK} = 1\nname = "y',
    "path": f"../../{MARK}",
    "non-ascii": f"x\u202e{MARK}",
}

GOOD_NAMES = ["ardrone2", "crazyflie", "my-quad_2", "S250.identified", "a" * 64, "0x"]
BAD_NAMES = list(INJECTIONS.values()) + ["", " lead", "-dash", ".dot", "a" * 65, "with space", "tab\t", 7, None]


@pytest.mark.parametrize("name", GOOD_NAMES)
def test_good_names_pass_the_rule(name):
    assert check_name("design name", name) == name
    assert Design(preset("ardrone2").vehicle, x=preset("ardrone2").x, y=preset("ardrone2").y,
                  z=preset("ardrone2").z, name=name).name == name


@pytest.mark.parametrize("name", BAD_NAMES, ids=lambda n: repr(n)[:20])
def test_bad_names_are_refused_by_the_api(name):
    base = preset("ardrone2")
    with pytest.raises(ParameterError) as err:
        if name == "":  # an empty design name takes the vehicle's: refuse it on the vehicle
            replace(base.vehicle, name=name)
        else:
            replace(base, name=name)
    assert isinstance(err.value, ValueError)
    assert "name" in str(err.value) and NAME_RULE in str(err.value)


def _design_file(tmp_path, name):
    path = tmp_path / "evil.toml"
    path.write_text(f'name = {toml_string(name)}\npreset = "ardrone2"\n')
    assert tomllib.loads(path.read_text())["name"] == name  # the file really carries the injection
    return path


@pytest.mark.parametrize("kind", ["c comment close", "preprocessor line", "markdown newline heading",
                                  "markdown table pipe", "toml quote"])
@pytest.mark.parametrize("command", [
    ["simulate", "--backend", "c", "--duration", "10"],
    ["export-c", "--out", "{out}"],
    ["verify", "--out", "{out}"],
    ["gains"],
])
def test_commands_refuse_a_design_file_with_an_injected_name(tmp_path, quadsym_exe, clean_env, kind, command):
    design = _design_file(tmp_path, INJECTIONS[kind])
    out = tmp_path / "out"
    argv = [quadsym_exe, *[a.format(out=out) for a in command], "--design", str(design)]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=120, env=clean_env, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "name" in lines[0] and "Traceback" not in proc.stderr, proc.stderr
    assert MARK not in proc.stdout
    assert not out.exists()


# --- the second wall: the escapes, judged by each language's own parser -----------------------------------

@pytest.fixture(scope="module")
def cc():
    found = shutil.which("cc") or shutil.which("gcc")
    if not found:
        pytest.skip("no C compiler (cc) on the PATH")
    return found


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_c_comment_stays_a_comment(tmp_path, cc, kind):
    src = tmp_path / "t.c"
    src.write_text(f"/* design {c_comment(INJECTIONS[kind])} */\nint quadsym_ok;\n")
    flags = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wcomment", "-Wtrigraphs"]
    proc = subprocess.run([cc, *flags, "-E", "-P", str(src)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    # after the preprocessor (comments removed) nothing of the name is left: it was all comment
    assert proc.stdout.split() == ["int", "quadsym_ok;"]
    proc = subprocess.run([cc, *flags, "-c", str(src), "-o", str(tmp_path / "t.o")], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_c_string_is_the_same_bytes(tmp_path, cc, kind):
    text = INJECTIONS[kind]
    src = tmp_path / "t.c"
    src.write_text('#include <stdio.h>\nint main(void) { fputs(' + c_string(text) + ', stdout); return 0; }\n')
    exe = tmp_path / "t"
    proc = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wtrigraphs", str(src),
                           "-o", str(exe)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert subprocess.run([str(exe)], capture_output=True, timeout=10).stdout == text.encode("utf-8")


def _markdown(text):
    from markdown_it import MarkdownIt

    return MarkdownIt("commonmark").enable("table").parse(text)


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_markdown_text_and_code_stay_one_heading(kind):
    text = INJECTIONS[kind]
    folded = " ".join(text.split())
    for escaped, want in ((markdown_text(text), "text"), (markdown_code(text), "code_inline")):
        tokens = _markdown(f"# Certificate {escaped}\n\nbody\n")
        assert [t.type for t in tokens if t.type.endswith("_open")] == ["heading_open", "paragraph_open"]
        inline = tokens[1].children
        if want == "text":
            assert "".join(c.content for c in inline if c.type == "text") == f"Certificate {folded}"
        else:
            code = [c.content for c in inline if c.type == "code_inline"]
            assert len(code) == 1 and code[0].replace("\\|", "|") == folded
        assert all(c.type in ("text", "code_inline") for c in inline)


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_markdown_in_a_table_cell_stays_one_cell(kind):
    for escaped in (markdown_text(INJECTIONS[kind]), markdown_code(INJECTIONS[kind])):
        tokens = _markdown(f"| a | b |\n|---|---|\n| {escaped} | 2 |\n")
        cells = [t for t in tokens if t.type == "td_open"]
        rows = [t for t in tokens if t.type == "tr_open"]
        assert len(cells) == 2 and len(rows) == 2


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_toml_string_reads_back_as_one_key(kind):
    text = INJECTIONS[kind]
    data = tomllib.loads(f"name = {toml_string(text)}\nafter = 1\n")
    assert data == {"name": text, "after": 1}


@pytest.mark.parametrize("kind", sorted(INJECTIONS))
def test_file_name_is_one_safe_component(kind):
    name = file_name(INJECTIONS[kind])
    assert "/" not in name and "\\" not in name and not name.startswith(".") and 0 < len(name) <= 64
    assert check_name("file", name) == name


def test_export_with_a_name_that_slipped_past_the_rule_is_still_only_text(tmp_path, cc):
    """The whole export, built with the strict flags, with a name forced past the rule."""
    from markdown_it import MarkdownIt

    from quadsym.export.c_export import export_c

    design = copy.copy(preset("ardrone2"))  # a copy: the preset itself stays clean for other tests
    evil = INJECTIONS["c comment close"] + INJECTIONS["preprocessor line"] + INJECTIONS["markdown newline heading"]
    object.__setattr__(design, "name", evil)  # what a bug in the rule would let through
    export_c(design, tmp_path / "ctrl", check=True)  # compiled with -Werror: the comments stayed comments
    for c_file in sorted((tmp_path / "ctrl").glob("*.[ch]")):
        proc = subprocess.run([cc, "-std=c99", "-E", "-P", "-I", str(tmp_path / "ctrl"), str(c_file)],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
        assert MARK not in proc.stdout, c_file.name  # nothing of the name survived outside a comment
    tokens = MarkdownIt("commonmark").parse((tmp_path / "ctrl" / "README.md").read_text())
    headings = [tokens[i + 1].content for i, t in enumerate(tokens) if t.type == "heading_open" and t.tag == "h1"]
    assert len(headings) == 1 and MARK in headings[0]  # one title, the name inside it
