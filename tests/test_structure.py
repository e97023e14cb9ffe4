"""The package's structure: one place for each formula."""
import re
from pathlib import Path

import numpy as np
import pytest

from fracpipe import Model, Params

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "fracpipe"

#: where the fractional damping may meet s^alpha: the operator itself, and the independent
#: references (the symbolic derivation, the time integrators' convolution weights)
Q_HOME = {"model/galerkin.py", "model/fractional.py", "mms/symbolic.py", "simulate/cq.py", "simulate/gl.py"}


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
