"""The package's structure: one place for each formula."""
import re
from pathlib import Path

import numpy as np
import pytest

from fracpipe import Model, Params

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "fracpipe"

#: where the fractional damping may meet s^alpha: the operator itself, the independent
#: references (the symbolic derivation, the time integrators' convolution weights), and the
#: compiled copy of Q(s) for the Floquet kernels, checked entry by entry against
#: Model.dynamic_stiffness (tests/test_floquet.py::test_compiled_kernels_agree_with_the_numpy_reference)
Q_HOME = {"model/galerkin.py", "model/fractional.py", "mms/symbolic.py", "simulate/cq.py", "simulate/gl.py",
          "hb/compiled.py"}


def test_dynamic_stiffness_is_the_only_place_that_forms_Q():
    pattern = re.compile(r"\*\*\s*\(?\s*alpha\b|\*\*\s*a\b|harmonic_factor\(|\.c3\)?\s*\*|\bc3\s*\*\s*s")
    for sample in ("L = C1 + c3 * s**alpha", "d = c3 * harmonic_factor(w, a)", "x = s ** (alpha - 1.0)"):
        assert pattern.search(sample), sample        # the pattern does catch the old forms
    offenders = []
    for f in PKG.rglob("*.py"):
        rel = f.relative_to(PKG).as_posix()
        if rel in Q_HOME:
            continue
        for i, line in enumerate(f.read_text().splitlines(), 1):
            code = line.split("#")[0]
            if pattern.search(code):
                offenders.append(f"{rel}:{i}: {line.strip()}")
    assert not offenders, "Q(s) formed outside Model.dynamic_stiffness:\n" + "\n".join(offenders)


@pytest.mark.parametrize("alpha", [0.3, 1.0])
def test_dynamic_stiffness_against_its_definition(alpha):
    m = Model(Params(alpha=alpha, u=1.5), n_modes=3)
    s = np.array([0.3 + 2.0j, 4.0j, -0.5 + 1e-3j, 2.5])
    Q, dQ = m.dynamic_stiffness(s, derivative=True)
    for k, sk in enumerate(s):
        ref = sk**2 * np.eye(3) + sk * m.gyro + np.diag(m.c1) + np.diag(m.c3) * sk**alpha
        assert np.allclose(Q[k], ref, rtol=1e-14, atol=1e-12)
        h = 1e-6
        fd = (m.dynamic_stiffness(sk + h) - m.dynamic_stiffness(sk - h)) / (2 * h)
        assert np.allclose(dQ[k], fd, rtol=1e-7, atol=1e-6)
    # on the imaginary axis, (i w)^alpha = w^alpha e^{i alpha pi/2} (Eq. (29)) exactly
    w = 3.7
    ref = m.c3[0] * w**alpha * np.exp(0.5j * np.pi * alpha)
    assert abs(m.fractional_stiffness(1j * w)[0, 0] - ref) <= 1e-15 * abs(ref)
    assert m.dynamic_stiffness(np.zeros((2, 5))).shape == (2, 5, 3, 3)


def test_validity_warnings_carry_their_fields_and_the_strongest_is_kept():
    import warnings
    from fracpipe import ValidityWarning, superharmonic
    from fracpipe.mms import validity
    m2 = Model(Params(u=3.0, xi0=0.25, alpha=0.3), n_modes=2)
    with pytest.warns(ValidityWarning) as rec:
        superharmonic(m2, 2, Lambda=1.0)
    w = [r.message for r in rec if r.message.quantity == "hard nonlinearity"][0]
    assert w.value > validity.LIMIT == w.limit and w.convention == "gyroscopic"
    assert f"{w.value:.3g}" in str(w) and "superharmonic resonance of mode 2" in w.where
    # a sweep re-emits the strongest by value (the hard-response warnings used to rank as 0)
    where = validity.Where("test (paper)", "paper")
    with pytest.warns(ValidityWarning) as rec:
        with validity.collected("sweep"):
            validity.warn(f"{where}: the damping is 0.3", quantity="damping", value=0.3, where=where)
            validity.warn(f"{where}: the hard response by 0.9", quantity="hard nonlinearity", value=0.9,
                          where=where)
    (only,) = [r.message for r in rec]
    assert only.value == 0.9 and only.quantity == "hard nonlinearity" and only.convention == "paper"
    assert str(only).startswith("sweep (the strongest of 2 warnings): the hard response")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert validity.strength(ValueError("x")) == 0.0


def test_every_chapter_numbers_its_own_figures_and_equations():
    # the book's own figures and equations are numbered with a chapter prefix (papereq): one
    # prefix per chapter, so "Fig. B1" cannot name two figures
    import yaml
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    prefixes = cfg["sphinx"]["config"]["papereq_prefixes"]
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    docs = [toc["root"]] + [c["file"] for part in toc["parts"] for c in part["chapters"]]
    notebooks = [d for d in docs if (ROOT / f"{d}.ipynb").exists()]
    assert set(notebooks) <= set(prefixes), set(notebooks) - set(prefixes)
    used = [prefixes[d] for d in notebooks]
    assert len(set(used)) == len(used)
