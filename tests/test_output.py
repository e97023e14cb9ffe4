"""No data lost: every file is replaced whole or not at all, and bad outputs are refused first."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fracpipe import Model, Params, ResponseCurve, maps, primary
from fracpipe.output import atomic, check_path

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _curve(n=20000):
    x = np.linspace(0, 1, n)
    return ResponseCurve(x=x, a=x**2, stable=np.ones(n, bool))


def _leftovers(folder):
    return [f for f in os.listdir(folder) if f.endswith(".part")]


def test_policy_refuses_what_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for bad, why in (("", "not a file name"), (str(tmp_path) + "/", "path separator"),
                     (str(tmp_path / "newdir") + "/", "path separator"), (str(tmp_path), "directory"),
                     (str(fifo), "FIFO"), ("/dev/full", "device"), (str(tmp_path / "no" / "x.csv"), "does not exist")):
        with pytest.raises(ValueError, match=why):
            check_path(bad, "--csv")
    with pytest.raises(ValueError, match="file name"):
        check_path(3.5)
    # the API refuses a FIFO at once instead of blocking in open()
    with pytest.raises(ValueError, match="FIFO"):
        _curve(10).to_csv(fifo)


def test_names_the_system_would_refuse_are_refused_before_the_work(tmp_path, monkeypatch):
    # (before 2026-12-21 these failed only when the file was written, after the computation:
    # a NUL with "embedded null byte", "missing/../x" with ENOENT, a long name with ENAMETOOLONG)
    monkeypatch.chdir(tmp_path)
    for bad, why in (("a\0b.csv", "NUL"), ("missing/../x.csv", "does not exist"),
                     ("x" * 300 + ".csv", "longer than")):
        with pytest.raises(ValueError, match=why):
            check_path(bad, "--csv")
    # a name near the limit is written: the temporary file's name keeps only its start
    near = "y" * (os.pathconf(tmp_path, "PC_NAME_MAX") - 4) + ".csv"
    _curve(10).to_csv(near)
    assert (tmp_path / near).read_text().startswith("sigma,a,stable,point") and not _leftovers(tmp_path)


def test_an_interrupted_write_leaves_the_old_file(tmp_path):
    f = tmp_path / "out.csv"
    f.write_text("OLD\n")
    os.chmod(f, 0o640)
    with pytest.raises(KeyboardInterrupt):
        with atomic(f) as fh:
            fh.write("half a table")
            raise KeyboardInterrupt
    assert f.read_text() == "OLD\n" and not _leftovers(tmp_path)
    _curve(10).to_csv(f)
    assert f.read_text().startswith("sigma,a,stable,point") and oct(os.stat(f).st_mode & 0o777) == "0o640"
    assert not _leftovers(tmp_path)


def test_a_file_size_limit_leaves_the_old_file(tmp_path):
    # a child process under RLIMIT_FSIZE (Python ignores SIGXFSZ: the write fails with EFBIG)
    f = tmp_path / "out.csv"
    f.write_text("OLD\n")
    code = textwrap.dedent(f"""
        import resource, sys, numpy as np
        from fracpipe import ResponseCurve, maps
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        x = np.linspace(0, 1, 20000)
        c = ResponseCurve(x=x, a=x, stable=np.ones(x.size, bool))
        try:
            c.to_csv({str(f)!r})
        except OSError as e:
            print("OSError:", e)
            sys.exit(3)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 3, r.stdout + r.stderr
    assert "could not be written" in r.stdout and "path=" in r.stdout
    assert f.read_text() == "OLD\n" and not _leftovers(tmp_path)


def test_command_line_writes_nothing_on_failure(tmp_path):
    f = tmp_path / "sim.csv"
    f.write_text("OLD\n")
    # the run fails (the response diverges) after the path check: the old file stays whole
    r = subprocess.run([sys.executable, "-m", "fracpipe", "simulate", "--F", "1e300", "--sweep-n", "1", "--settle",
                        "1", "--measure", "1", "--csv", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert f.read_text() == "OLD\n" and not _leftovers(tmp_path)
    for args in (["--csv", "/dev/full"], ["--csv", str(tmp_path / "nodir") + "/"], ["--csv", ""]):
        r = subprocess.run([sys.executable, "-m", "fracpipe", "curve", "primary", "--n", "3", *args],
                           capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 2 and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1, (args, r.stderr)
    r = subprocess.run([sys.executable, "-m", "fracpipe", "figure", "3", "--n-modes", "1000"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "n-modes" in r.stderr


def test_map_and_figure_are_written_atomically(tmp_path):
    m = maps.stable_count("primary", ("sigma", [0.0, 0.1]), ("F", [10.0]), params=Params(), n_modes=1)
    f = tmp_path / "map.csv"
    m.to_csv(f)
    assert f.read_text().splitlines()[1] == "sigma,F,stable_states,undetermined"
    from fracpipe.figures import paper_figure
    png = tmp_path / "fig.png"
    paper_figure(3).savefig(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and not _leftovers(tmp_path)
