"""fracpipe.precompile: numba's cache written once, its parts side by side, before the work."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from fracpipe import precompile as pc

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_precompile_refuses_bad_input_naming_the_parameter():
    for bad in ("hb", ["x"], 5, [None], ("hb", 1)):
        with pytest.raises(ValueError, match="parts"):
            pc.precompile(bad)
    for bad in (1, None, "yes"):
        with pytest.raises(ValueError, match="force"):
            pc.precompile((), force=bad)
    for bad in (0, -1.0, float("nan"), float("inf"), "60", None):
        with pytest.raises(ValueError, match="timeout"):
            pc.precompile((), timeout=bad)
    for bad in ("x", None, 1, "HB"):
        with pytest.raises(ValueError, match="part"):
            pc.run_part(bad)


def test_a_copy_without_its_cache_is_cold(tmp_path):
    # the check that decides whether the parts run at all must be able to say no
    shutil.copytree(ROOT / "fracpipe", tmp_path / "fracpipe", ignore=shutil.ignore_patterns("__pycache__"))
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", "import fracpipe.precompile as p, fracpipe; "
                          "print(fracpipe.__file__, p.is_warm())"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    where, warm = out.stdout.split()
    assert pathlib.Path(where).resolve().parents[1] == tmp_path.resolve()
    assert warm == "False"


def test_after_precompile_the_kernels_are_cached():
    # in the README's run the controller has written the cache already: then only the check;
    # on a fresh checkout run serially this compiles the parts (about 45 s on two cores)
    out = pc.precompile()
    assert out["failed"] == []
    assert pc.is_warm()
    from fracpipe.hb import compiled
    for name in pc.WATCHED["fracpipe.hb.compiled"]:
        assert getattr(compiled, name)._cache._cache_file._load_index(), name


def test_a_model_sent_to_a_worker_keeps_read_only_arrays():
    # unpickled arrays are writable, and numba compiles a kernel again for each flag: every
    # worker of an executor would compile its own variants, which no part covers
    import pickle

    import numpy as np

    from fracpipe import Model, Params
    for supports in ("pinned-pinned", "clamped-pinned"):
        m = Model(Params(alpha=0.4), n_modes=3, supports=supports)
        m._matrices                                          # a cache: not sent along
        back = pickle.loads(pickle.dumps(m))
        assert back == m and "_matrices" not in back.__dict__
        for name in ("stiffness", "c1", "c3", "gyro", "force_shape", "wavenumbers"):
            a, b = getattr(m, name), getattr(back, name)
            assert np.array_equal(a, b) and not b.flags.writeable, name
        assert not back.stretching.B.flags.writeable
        assert np.array_equal(back.stretching.B, m.stretching.B)
        # the cubic of some modes alone (the multiple scales' modal problem) is read-only too:
        # with clamped ends its B was writable, and hard_newton was compiled a second time
        assert not m.stretching.restricted([0, 1]).B.flags.writeable


def test_a_part_that_fails_or_hangs_is_reported_not_raised(monkeypatch):
    # the parent's side, with stand-in parts: one writes a message and exits 1, one hangs
    # until the timeout stops it
    scripts = {"hb": "import sys; print('line 1', file=sys.stderr); print('the end', file=sys.stderr); "
                     "sys.exit(1)",
               "floquet": "import time; time.sleep(60)"}
    monkeypatch.setattr(pc, "_command", lambda part: [sys.executable, "-c", scripts[part]])
    out = pc.precompile(force=True, timeout=3.0)
    assert out["warm"] is False and out["seconds"] < 30
    assert sorted(out["failed"]) == ["floquet", "hb"]
    assert out["errors"]["hb"] == ["line 1", "the end"]
    assert out["errors"]["floquet"] == []
    monkeypatch.setattr(pc, "_command", lambda part: [sys.executable, "-c", "pass"])
    assert pc.precompile(force=True) == {"warm": False, "seconds": pytest.approx(0, abs=30),
                                         "failed": [], "errors": {}}


def _kernels():
    """The functions decorated ``@_jit`` in the kernel modules: name -> (module file, node)."""
    import ast
    out = {}
    for rel in ("fracpipe/hb/compiled.py", "fracpipe/mms/compiled.py"):
        for node in ast.parse((ROOT / rel).read_text()).body:
            if isinstance(node, ast.FunctionDef) and any(
                    isinstance(d, ast.Name) and d.id == "_jit" for d in node.decorator_list):
                out[node.name] = (rel, node)
    return out


def test_no_kernel_is_compiled_twice_for_a_literal_flag_or_for_a_shape_error():
    # A literal True/False passed inside compiled code is a type of its own to numba: the callee
    # is compiled once more for it (hb_evaluate was compiled three times, 2-3 s each on a fresh
    # checkout).  An array assigned into a slice compiles numba's shape-error message code
    # (about 2 s per process).  Both only cost compile time, so they are checked here.
    import ast
    kernels = _kernels()
    assert {"hb_evaluate", "hb_newton", "winding", "floquet_warm", "_fill", "hard_newton"} <= set(kernels)
    found = []
    for name, (rel, fn) in kernels.items():
        for node in ast.walk(fn):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in kernels:
                args = list(node.args) + [k.value for k in node.keywords]
                if any(isinstance(a, ast.Constant) and isinstance(a.value, bool) for a in args):
                    found.append(f"{rel}:{node.lineno} {name} calls {node.func.id} with a literal bool")
            if isinstance(node, ast.Assign) and not isinstance(node.value, ast.Constant):
                for t in node.targets:
                    idx = t.slice if isinstance(t, ast.Subscript) else None
                    parts = idx.elts if isinstance(idx, ast.Tuple) else [idx]
                    if any(isinstance(p, ast.Slice) for p in parts):
                        found.append(f"{rel}:{node.lineno} {name} assigns an array into a slice")
    assert not found, "\n".join(found)
