"""The compiled-code cache loads only what this user compiled (hardening issue, point 2).

Before: the cache folder was created under the umask (0755); a planted 0666 library owned by
another user at the cached name was dlopened (its constructor ran) by the simulation loop and
by the C backend; a rewritten index loaded a library from outside the cache; a truncated
library gave SIGBUS on every later run; a zero-byte one a traceback; a read-only cache failed
the command; the cache grew without bound.

Each case runs in a fresh process (as a user's next command would), against a cache folder of
its own. A planted library's constructor writes a marker file: the marker is the independent
witness that foreign code ran.
"""

import os
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on the PATH")

NOBODY = 65534

#: A process that compiles a small CasADi Function through the cache and prints its value at 0.5.
SIM_SCRIPT = textwrap.dedent("""
    import casadi as ca
    from quadsym.sim.compile import compile_function
    x = ca.SX.sym("x")
    f = compile_function(ca.Function("qs_cache_probe", [x], [2 * ca.sin(x) + x * x]))
    print(repr(float(f(0.5))))
""")
EXPECTED = repr(2 * __import__("math").sin(0.5) + 0.25)

#: The same through the key index (compile_by_key), as the simulation loop finds its library.
KEY_SCRIPT = textwrap.dedent("""
    import casadi as ca
    from quadsym.sim.compile import compile_by_key
    x = ca.SX.sym("x")
    f = compile_by_key("cache trust probe", lambda: ca.Function("qs_cache_keyed", [x], [2 * ca.sin(x) + x * x]))
    print(repr(float(f(0.5))))
""")


def _run(script, cache, env_extra=None, timeout=120):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["QUADSYM_CACHE"] = str(cache)
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=timeout)


def _ok(proc):
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == EXPECTED, proc.stdout
    return proc


@pytest.fixture
def cache(tmp_path):
    return tmp_path / "cache"


@pytest.fixture
def evil(tmp_path):
    """A shared library whose constructor writes a marker; returns (library path, marker path)."""
    marker = tmp_path / "foreign-code-ran"
    src = tmp_path / "evil.c"
    src.write_text(f'#include <stdio.h>\n__attribute__((constructor)) static void planted(void) {{\n'
                   f'  FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("ran", f); fclose(f); }}\n}}\n'
                   'int qs_cache_probe(void) { return 0; }\nint qs_cache_keyed(void) { return 0; }\n')
    lib = tmp_path / "evil.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(lib), str(src)], check=True, capture_output=True)
    return lib, marker


def _libraries(cache, stem):
    return sorted(p for p in cache.glob(f"{stem}_*.so"))


def _sha256(path):
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_folder_is_created_private_and_a_loose_one_of_ours_is_made_private(cache):
    _ok(_run(SIM_SCRIPT, cache))
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700
    for path in cache.iterdir():
        assert stat.S_IMODE(path.lstat().st_mode) & 0o077 == 0, path.name
    os.chmod(cache, 0o777)
    _ok(_run(SIM_SCRIPT, cache))
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700


def _plant(cache, evil_lib, mode=0o666, owner=None, record=None):
    """Replace the one cached probe library with the evil one (its hash record kept, or ``record`` written)."""
    (lib,) = _libraries(cache, "qs_cache_probe")
    shutil.copyfile(evil_lib, lib)
    os.chmod(lib, mode)
    if owner is not None:
        os.chown(lib, owner, owner)
    if record is not None:
        (cache / (lib.name + ".sha256")).write_text(record)
    return lib


def _needs_root():
    if os.geteuid() != 0:
        pytest.skip("planting a file owned by another user needs root (chown)")


@pytest.mark.parametrize("case", ["other user's 0666", "other user's 0644 with a forged record", "ours 0644, hash differs",
                                  "ours, group-writable, forged record", "ours 0600, no record"])
def test_a_planted_library_at_the_cached_name_is_never_loaded(cache, evil, case):
    evil_lib, marker = evil
    _ok(_run(SIM_SCRIPT, cache))
    if case == "other user's 0666":
        _needs_root()
        lib = _plant(cache, evil_lib, 0o666, NOBODY)
    elif case == "other user's 0644 with a forged record":
        _needs_root()
        lib = _plant(cache, evil_lib, 0o644, NOBODY, record=_sha256(evil_lib))
    elif case == "ours 0644, hash differs":
        lib = _plant(cache, evil_lib, 0o644)
    elif case == "ours, group-writable, forged record":
        lib = _plant(cache, evil_lib, 0o664, record=_sha256(evil_lib))
    else:  # as a quadsym from before hash records left it: rebuilt quietly, never loaded
        lib = _plant(cache, evil_lib, 0o600)
        (cache / (lib.name + ".sha256")).unlink()
    proc = _ok(_run(SIM_SCRIPT, cache))
    assert not marker.exists(), "the planted library's constructor ran"
    warnings = [line for line in proc.stderr.splitlines() if "warning" in line]
    if case == "ours 0600, no record":
        assert warnings == [], proc.stderr
    else:
        assert len(warnings) == 1 and lib.name in warnings[0] and "rebuilding" in warnings[0], proc.stderr
    assert lib.stat().st_uid == os.geteuid() and _sha256(lib) == (cache / (lib.name + ".sha256")).read_text().strip()
    assert _sha256(lib) != _sha256(evil_lib)


def test_a_planted_library_is_never_loaded_by_the_c_backend(cache, evil, tmp_path):
    """The C backend's export library, replaced by the planted one: ``simulate --backend c`` rebuilds it."""
    _needs_root()
    evil_lib, marker = evil
    exe = str(Path(sys.executable).with_name("quadsym"))
    argv = [exe, "simulate", "--backend", "c", "--duration", "10", "--json"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["QUADSYM_CACHE"] = str(cache)
    first = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=300)
    assert first.returncode == 0, first.stderr
    (lib,) = _libraries(cache, "quadsym_export")
    shutil.copyfile(evil_lib, lib)
    os.chmod(lib, 0o666)
    os.chown(lib, NOBODY, NOBODY)
    second = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=300)
    assert second.returncode == 0, second.stderr
    assert not marker.exists(), "the planted library's constructor ran"
    import json

    same = ("err_percent", "rms_error_m", "max_error_m", "failed")
    a, b = json.loads(first.stdout), json.loads(second.stdout)
    assert [a[k] for k in same] == [b[k] for k in same]  # the same flight, from the rebuilt library
    assert lib.stat().st_uid == os.geteuid()


def test_an_index_pointing_outside_the_cache_is_ignored(cache, evil):
    evil_lib, marker = evil
    _ok(_run(KEY_SCRIPT, cache))
    (index,) = cache.glob("key_*.txt")
    os.chmod(evil_lib, 0o600)
    for text in (f"qs_cache_keyed\n{evil_lib}\n", f"qs_cache_keyed\n../{evil_lib.name}\n"):
        index.write_text(text)
        proc = _ok(_run(KEY_SCRIPT, cache))
        assert not marker.exists(), f"an index {text!r} loaded the library outside the cache"
        assert "does not name a library of the cache" in proc.stderr
        assert str(evil_lib) not in index.read_text()  # the index was rewritten with a name of the cache


def test_an_index_of_another_user_is_ignored(cache, evil):
    _needs_root()
    evil_lib, marker = evil
    _ok(_run(KEY_SCRIPT, cache))
    (index,) = cache.glob("key_*.txt")
    os.chown(index, NOBODY, NOBODY)
    proc = _ok(_run(KEY_SCRIPT, cache))
    assert "not by this user" in proc.stderr and not marker.exists()


@pytest.mark.parametrize("damage", ["truncated", "zero bytes", "not a library"])
def test_a_damaged_library_is_rebuilt_and_heals(cache, damage):
    """Truncated (SIGBUS before), empty (a traceback before), or garbage with a matching record (fails to load)."""
    _ok(_run(SIM_SCRIPT, cache))
    (lib,) = _libraries(cache, "qs_cache_probe")
    data = lib.read_bytes()
    if damage == "truncated":
        lib.write_bytes(data[: len(data) // 2])
    elif damage == "zero bytes":
        lib.write_bytes(b"")
    else:  # passes every check (ours, private, its record matches) yet dlopen refuses it
        lib.write_bytes(b"\x7fELF" + b"\0" * 100)
        (cache / (lib.name + ".sha256")).write_text(_sha256(lib))
    proc = _ok(_run(SIM_SCRIPT, cache))
    assert proc.stderr.count("warning") == 1 and "rebuilding" in proc.stderr, proc.stderr
    assert lib.read_bytes() != b"" and _sha256(lib) == (cache / (lib.name + ".sha256")).read_text().strip()
    healed = _ok(_run(SIM_SCRIPT, cache))
    assert "warning" not in healed.stderr  # healed: the next run loads it without a word


def test_a_cache_folder_of_another_user_is_not_used(cache):
    _needs_root()
    cache.mkdir(mode=0o700)
    os.chown(cache, NOBODY, NOBODY)
    proc = _ok(_run(SIM_SCRIPT, cache))
    assert "not by this user" in proc.stderr and "private temporary folder" in proc.stderr
    assert list(cache.iterdir()) == []


def test_a_cache_that_is_a_link_is_not_used(cache, tmp_path):
    target = tmp_path / "elsewhere"
    target.mkdir(mode=0o700)
    cache.symlink_to(target)
    proc = _ok(_run(SIM_SCRIPT, cache))
    assert "not a folder" in proc.stderr and list(target.iterdir()) == []


def test_a_read_only_cache_falls_back_to_a_private_temporary_one(cache, tmp_path):
    cache.mkdir(mode=0o700)
    if os.geteuid() == 0:  # root writes through mode bits: make the folder immutable instead
        if subprocess.run(["chattr", "+i", str(cache)], capture_output=True).returncode != 0:
            pytest.skip("root, and chattr +i is not available to make the cache read-only")
    else:
        os.chmod(cache, 0o500)
    try:
        proc = _ok(_run(SIM_SCRIPT, cache))
        assert "not writable" in proc.stderr and "private temporary folder" in proc.stderr
    finally:
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(cache)], capture_output=True)
        os.chmod(cache, 0o700)
    assert list(cache.iterdir()) == []
    # a cache path that cannot even be created (under a file) falls back too
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    _ok(_run(SIM_SCRIPT, blocker / "cache"))


EVICT_SCRIPT = textwrap.dedent("""
    import sys
    import casadi as ca
    from quadsym.sim.compile import compile_function
    x = ca.SX.sym("x")
    for k in sys.argv[1:]:
        f = compile_function(ca.Function("qs_cache_lru" + k, [x], [float(k) * ca.sin(x) + x * x]))
        assert abs(float(f(0.5)) - (float(k) * 0.479425538604203 + 0.25)) < 1e-12
""")


def _compile(cache, *ks, max_mb=None):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["QUADSYM_CACHE"] = str(cache)
    if max_mb is not None:
        env["QUADSYM_CACHE_MAX_MB"] = str(max_mb)
    proc = subprocess.run([sys.executable, "-c", EVICT_SCRIPT, *ks], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc


def test_the_cache_is_bounded_least_recently_used_first(cache):
    _compile(cache, "1")
    (one,) = _libraries(cache, "qs_cache_lru1")
    size = one.stat().st_size + 65  # a library and its hash record
    bound_mb = 2.5 * size / 1e6  # room for two
    _compile(cache, "2", max_mb=bound_mb)
    os.utime(one)  # 1 used after 2: 2 is now the least recently used
    (two,) = _libraries(cache, "qs_cache_lru2")
    os.utime(two, (one.stat().st_mtime - 100, one.stat().st_mtime - 100))
    _compile(cache, "3", max_mb=bound_mb)
    names = {p.name.split("_")[2] for p in cache.glob("*.so")}
    assert names == {"lru1", "lru3"}, names
    assert not (cache / (two.name + ".sha256")).exists()
    total = sum(p.stat().st_size for p in cache.iterdir())
    assert total <= bound_mb * 1e6
    _compile(cache, "2", max_mb=bound_mb)  # an evicted library is simply built again
    assert {p.name.split("_")[2] for p in cache.glob("*.so")} == {"lru2", "lru3"}


def test_a_bad_bound_warns_and_takes_the_default(cache):
    proc = _compile(cache, "1", max_mb="lots")
    assert "QUADSYM_CACHE_MAX_MB" in proc.stderr and len(_libraries(cache, "qs_cache_lru1")) == 1


def test_four_processes_compiling_at_once(cache):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["QUADSYM_CACHE"] = str(cache)
    procs = [subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env) for script in (SIM_SCRIPT, KEY_SCRIPT, SIM_SCRIPT, KEY_SCRIPT)]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert out.strip() == EXPECTED and "warning" not in err, err
    for stem in ("qs_cache_probe", "qs_cache_keyed"):
        (lib,) = _libraries(cache, stem)
        assert _sha256(lib) == (cache / (lib.name + ".sha256")).read_text().strip()
    assert not list(cache.glob(".*part")), "a partial file was left behind"
    _ok(_run(SIM_SCRIPT, cache))
