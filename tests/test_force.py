"""One meaning of --force (issue #23, point 3): quadsym replaces only the files it wrote (its manifest says
which), never deletes the user's, never puts a folder where a file is, replaces a set as a set, and a
run killed at any rename leaves the complete old or the complete new set (after the next run settles it)."""

import json
import os
import subprocess
import sys
import textwrap
import shutil
from pathlib import Path

import pytest

from quadsym.common.errors import OutputExistsError
import quadsym.common.files as files
from quadsym.common.files import check_out, write_staged

MANIFEST, COMMIT, STAGE_PREFIX = ".quadsym-manifest.json", ".quadsym-commit", ".quadsym-stage."

OLD = {"a.txt": "old a\n", "b.txt": "old b\n", "c.txt": "old c\n"}
NEW = {"a.txt": "new a\n", "b.txt": "new b\n", "d.txt": "new d\n"}  # c.txt is not written again: stale


def _writer(contents):
    def write(directory):
        directory.mkdir(exist_ok=True)
        for name, text in contents.items():
            (directory / name).write_text(text)
        return {name: directory / name for name in contents}

    return write


def _files(out):
    """The visible files of ``out`` and their text (the manifest and staging folders are not outputs)."""
    return {p.name: p.read_text() for p in Path(out).iterdir() if not p.name.startswith(".")}


def test_force_keeps_user_files_and_refuses_to_replace_them(tmp_path):
    out = tmp_path / "out"
    write_staged(out, False, _writer(OLD), command="t")
    (out / "notes.txt").write_text("mine\n")
    with pytest.raises(OutputExistsError, match="--force"):
        write_staged(out, False, _writer(NEW), command="t")
    write_staged(out, True, _writer(NEW), command="t")
    assert _files(out) == {**NEW, "notes.txt": "mine\n"}  # c.txt (quadsym's, stale) gone, the user's kept
    assert set(files.read_manifest(out)) == set(NEW)
    # a file of a name quadsym writes but did not write (or one changed since) is never replaced
    (out / "a.txt").write_text("edited by hand\n")
    with pytest.raises(OutputExistsError, match="changed since quadsym wrote it"):
        write_staged(out, True, _writer(NEW), command="t")
    other = tmp_path / "other"
    other.mkdir()
    (other / "a.txt").write_text("the user's a\n")
    with pytest.raises(OutputExistsError, match="not written by quadsym"):
        check_out(other, ["a.txt"], force=True)
    with pytest.raises(OutputExistsError, match="not written by quadsym"):
        write_staged(other, True, _writer(NEW))
    assert _files(other) == {"a.txt": "the user's a\n"}


def test_a_file_is_never_replaced_by_a_folder_and_a_dangling_link_is_refused(tmp_path):
    (tmp_path / "f").write_text("my notes\n")
    for force in (False, True):
        with pytest.raises(OutputExistsError, match="not a directory"):
            write_staged(tmp_path / "f", force, _writer(NEW))
    assert (tmp_path / "f").read_text() == "my notes\n"
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    with pytest.raises(OutputExistsError, match="dangling"):
        check_out(tmp_path / "link", force=True)
    with pytest.raises(OutputExistsError, match="dangling"):
        write_staged(tmp_path / "link", True, _writer(NEW))
    assert not (tmp_path / "nowhere").exists()


def test_commands_sharing_a_folder_keep_each_others_files(tmp_path):
    out = tmp_path / "out"
    write_staged(out, False, _writer({"flight.csv": "1\n"}))
    write_staged(out, False, _writer(OLD), command="t")
    write_staged(out, True, _writer(NEW), command="t")
    assert _files(out) == {**NEW, "flight.csv": "1\n"}


def test_staging_litter_of_a_dead_process_is_cleaned_at_the_next_run(tmp_path):
    out = tmp_path / "out"
    write_staged(out, False, _writer(OLD), command="t")
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)
    for parent in (out, tmp_path):
        (parent / f"{STAGE_PREFIX}{pid}.abc").mkdir()
        (parent / f"{STAGE_PREFIX}{pid}.abc" / "x").write_text("half written\n")
    (out / f"{STAGE_PREFIX}{os.getpid()}.live").mkdir()  # a run in progress: kept
    write_staged(out, True, _writer(NEW), command="t")
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [MANIFEST, f"{STAGE_PREFIX}{os.getpid()}.live"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


_KILLER = textwrap.dedent("""
    import os, sys
    from pathlib import Path
    import quadsym.common.files as files

    kill_at, out, contents = int(sys.argv[1]), sys.argv[2], dict(zip(sys.argv[3::2], sys.argv[4::2]))
    calls = [0]
    real = {"rename": os.rename, "replace": os.replace}

    def counted(name):
        def call(*args, **kwargs):
            calls[0] += 1
            if calls[0] == kill_at:
                os._exit(9)  # killed just before this rename
            return real[name](*args, **kwargs)
        return call

    os.rename, os.replace = counted("rename"), counted("replace")

    def write(directory):
        directory.mkdir(exist_ok=True)
        for name, text in contents.items():
            (directory / name).write_text(text)
        return {name: directory / name for name in contents}

    files.write_staged(out, True, write, command="t")
""")


def _kill_at(k, out, contents):
    argv = [sys.executable, "-c", _KILLER, str(k), str(out)]
    for name, text in contents.items():
        argv += [name, text]
    return subprocess.run(argv, capture_output=True, text=True, timeout=60).returncode


@pytest.mark.parametrize("existing", [True, False], ids=["into-an-existing-folder", "a-new-folder"])
def test_a_kill_at_each_rename_leaves_the_old_or_the_new_set(tmp_path, existing):
    """The writer is killed (os._exit) just before its k-th rename, for every k; the next run's
    settle then finds the complete old set or the complete new set, and the user's file intact."""
    k, outcomes = 1, set()
    while True:
        out = tmp_path / f"k{k}" / "out"
        out.parent.mkdir()
        if existing:
            write_staged(out, False, _writer(OLD), command="t")
            (out / "notes.txt").write_text("mine\n")
        code = _kill_at(k, out, NEW)
        files.settle(out)  # what the next run does first
        user = {"notes.txt": "mine\n"} if existing else {}
        old = {**OLD, **user} if existing else None
        got = _files(out) if out.exists() else None
        assert got in (old, {**NEW, **user}), (k, got)
        assert not (out / COMMIT).exists() and not [p for p in out.parent.iterdir() if p.name != "out"]
        if got is not None:
            assert not [p for p in out.iterdir() if p.name.startswith(STAGE_PREFIX)], k
            assert set(files.read_manifest(out)) == set(got) - set(user)  # the manifest lists exactly the set
        outcomes.add("new" if got == {**NEW, **user} else "old")
        if code == 0:  # no k-th rename: every rename was tried
            break
        assert code == 9
        k += 1
    assert outcomes == {"old", "new"} and k >= (4 if existing else 2), (k, outcomes)


def test_a_failing_rename_leaves_the_old_set(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_staged(out, False, _writer(OLD), command="t")
    real = os.rename

    def broken(src, dst):
        if Path(dst).name == COMMIT:
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(os, "rename", broken)
    with pytest.raises(OSError):
        write_staged(out, True, _writer(NEW), command="t")
    assert _files(out) == OLD and sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [MANIFEST]


def test_manifest_is_json_with_the_hashes(tmp_path):
    import hashlib

    out = tmp_path / "out"
    write_staged(out, False, _writer(OLD), command="t")
    data = json.loads((out / MANIFEST).read_text())
    assert data["files"]["a.txt"]["sha256"] == hashlib.sha256(b"old a\n").hexdigest()
    assert data["files"]["a.txt"]["size"] == len(b"old a\n")


# --- the commands ------------------------------------------------------------------------------

def _cli(argv, capsys):
    from quadsym.cli.main import main

    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture(scope="module")
def plain_log(tmp_path_factory):
    from quadsym.identify import synthetic

    model = {"roll": {"wn": 12.0, "zeta": 0.6, "delay_s": 0.02, "gain": 1.0},
             "pitch": {"wn": 10.0, "zeta": 0.7, "delay_s": 0.02, "gain": 1.0}}
    log, _ = synthetic.synthetic_flight(model, seed=1)
    return synthetic.write_plain_csv(log, tmp_path_factory.mktemp("log") / "plain.csv")


def test_identify_force_keeps_user_files_and_never_replaces_a_file_by_a_folder(plain_log, tmp_path, capsys):
    out = tmp_path / "ident"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    assert _cli(["identify", str(plain_log), "--axis", "roll,pitch", "--out", str(out)], capsys)[0] == 0
    code, _, err = _cli(["identify", str(plain_log), "--axis", "roll", "--out", str(out), "--force"], capsys)
    assert code == 0, err
    assert (out / "notes.txt").read_text() == "mine\n"
    assert not (out / "fit_pitch.png").exists()  # the previous identification's set is replaced as a set
    assert (out / "fit_roll.png").exists()
    (tmp_path / "file").write_text("my notes\n")
    code, _, err = _cli(["identify", str(plain_log), "--out", str(tmp_path / "file"), "--force"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "not a directory" in err
    assert (tmp_path / "file").read_text() == "my notes\n"


def test_identify_checks_a_read_only_out_before_the_work(plain_log, tmp_path, capsys, monkeypatch):
    import quadsym.identify.command as command

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    if os.geteuid() == 0:  # root may write anyway: let the permission check see what a user would
        real = os.access
        monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if Path(path) == ro else real(path, mode, **kw))

    def no_work(*args, **kwargs):
        raise AssertionError("identify ran before --out was checked")

    monkeypatch.setattr(command, "identify", no_work)
    try:
        code, _, err = _cli(["identify", str(plain_log), "--out", str(ro / "sub")], capsys)
    finally:
        ro.chmod(0o700)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "permission denied" in err


def test_identify_checks_out_before_the_work(plain_log, tmp_path, capsys, monkeypatch):
    """A clash and a dangling link are found before the logs are read (the read-only case needs a non-root user)."""
    import quadsym.identify.command as command

    def no_work(*args, **kwargs):
        raise AssertionError("identify ran before --out was checked")

    monkeypatch.setattr(command, "identify", no_work)
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    code, _, err = _cli(["identify", str(plain_log), "--out", str(tmp_path / "link"), "--force"], capsys)
    assert code == 2 and "dangling" in err and not (tmp_path / "nowhere").exists()
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "report.md").write_text("my report\n")
    code, _, err = _cli(["identify", str(plain_log), "--out", str(tmp_path / "o"), "--force"], capsys)
    assert code == 2 and "not written by quadsym" in err
    assert (tmp_path / "o" / "report.md").read_text() == "my report\n"


def test_export_force_replaces_its_files_only_without_rmtree(tmp_path, monkeypatch):
    import shutil

    from quadsym import preset
    from quadsym.export.c_export import ExportError, export_c

    out = tmp_path / "ctrl"
    export_c(preset("ardrone2"), out, check=False)
    (out / "main_firmware.c").write_text("int firmware;\n")
    (out / "build").mkdir()
    (out / "build" / "app.o").write_bytes(b"\x7fELF")
    real = shutil.rmtree

    def guarded(path, *args, **kwargs):  # the old export is never removed before its replacement is in place
        assert Path(path).resolve() != out.resolve(), "export_c removed the old export"
        return real(path, *args, **kwargs)

    monkeypatch.setattr(shutil, "rmtree", guarded)
    export_c(preset("ardrone2"), out, law="backstepping", force=True, check=False)
    assert "QUADSYM_LAW_BACKSTEPPING" in (out / "quadsym_config.h").read_text()
    assert (out / "main_firmware.c").read_text() == "int firmware;\n" and (out / "build" / "app.o").exists()
    (out / "Makefile").write_text("# my own Makefile\n")
    with pytest.raises(ExportError, match="changed since quadsym wrote it"):
        export_c(preset("ardrone2"), out, force=True, check=False)
    assert (out / "Makefile").read_text() == "# my own Makefile\n"
    (tmp_path / "link").symlink_to(tmp_path / "elsewhere" / "ctrl")
    with pytest.raises(ExportError, match="dangling"):
        export_c(preset("ardrone2"), tmp_path / "link", force=True, check=False)
    assert not (tmp_path / "elsewhere").exists()


def test_section8_writes_its_set_through_the_manifest(tmp_path, monkeypatch, capsys):
    """python -m quadsym.experiments.section8: the flights and the tables as one set, the user's files kept."""
    import quadsym.experiments.section8 as section8

    def fake(design, out, force, only=None):  # one "flight" file, as write_flight would write it
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "hover_pid.csv").write_text("t\n0\n")
        return [{"scenario": "hover", "paths": {"csv": str(Path(out) / "hover_pid.csv")}}]

    monkeypatch.setattr(section8, "run_experiments", fake)
    monkeypatch.setattr(section8, "experiments_markdown", lambda rows, name: "# table\n")
    out = tmp_path / "paper"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    assert section8.main(["--out", str(out)]) == 0
    assert section8.main(["--out", str(out)]) == 2 and "--force" in capsys.readouterr().err
    assert section8.main(["--out", str(out), "--force"]) == 0
    assert _files(out) == {"notes.txt": "mine\n", "hover_pid.csv": "t\n0\n", "experiments.md": "# table\n",
                           "experiments.json": (out / "experiments.json").read_text()}
    rows = json.loads((out / "experiments.json").read_text())
    assert rows[0]["paths"]["csv"] == str(out / "hover_pid.csv")  # the final path, not the staging folder's
    assert set(files.read_manifest(out)) == {"hover_pid.csv", "experiments.md", "experiments.json"}


def test_check_out_of_an_existing_read_only_folder_fails_before_the_work(tmp_path, monkeypatch):
    """An existing --out is staged inside itself: its own permission is what matters, not its parent's."""
    out = tmp_path / "ctrl"
    out.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if Path(path) == out else real(path, mode, **kw))
    with pytest.raises(OutputExistsError, match="permission denied"):
        check_out(out, where=tmp_path)


def test_a_writer_that_itself_writes_staged_nests(tmp_path):
    """An API writer routed through write_staged, called by a command inside its own write_staged."""
    out = tmp_path / "out"

    def outer(directory):
        return write_staged(directory, False, _writer(NEW))

    write_staged(out, False, outer, command="t")
    assert _files(out) == NEW and set(files.read_manifest(out)) == set(NEW)
    write_staged(out, True, outer, command="t")
    assert _files(out) == NEW and set(files.read_manifest(out)) == set(NEW)


def test_a_set_with_sub_folders_is_replaced_as_a_set_and_never_follows_a_link(tmp_path):
    """An app with ``src/`` (export-c --target crazyflie): its nested files are quadsym's too, replaced with --force;
    a ``src`` that became a link or a file is refused, never followed out of the folder nor replaced."""
    from quadsym.common.errors import OutputExistsError

    def writer(text):
        def write(directory):
            (directory / "src").mkdir(parents=True)
            (directory / "src" / "a.c").write_text(text)
            (directory / "Makefile").write_text(text)
            return {"a": directory / "src" / "a.c", "make": directory / "Makefile"}
        return write

    out = tmp_path / "app"
    files.write_staged(out, False, writer("one\n"))
    assert (out / "src" / "a.c").read_text() == "one\n" and set(files.read_manifest(out)) == {"src/a.c", "Makefile"}
    (out / "src" / "mine.c").write_text("the user's\n")
    with pytest.raises(OutputExistsError):
        files.write_staged(out, False, writer("two\n"))
    files.write_staged(out, True, writer("two\n"))
    assert (out / "src" / "a.c").read_text() == "two\n" and (out / "src" / "mine.c").read_text() == "the user's\n"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    shutil.move(out / "src", tmp_path / "moved")
    (out / "src").symlink_to(elsewhere)
    with pytest.raises(OutputExistsError, match="not a directory"):
        files.write_staged(out, True, writer("three\n"))
    assert list(elsewhere.iterdir()) == []
    (out / "src").unlink()
    (out / "src").write_text("a file\n")
    with pytest.raises(OutputExistsError, match="not a directory"):
        files.write_staged(out, True, writer("three\n"))
    assert (out / "src").read_text() == "a file\n"
