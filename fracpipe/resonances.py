r"""The table of the three resonances: what each one is, in one place.

Every analysis reads it: the multiple scales (:mod:`fracpipe.mms`), the harmonic balance
(:mod:`fracpipe.hb`), the time integration sweeps, the maps, the command line and the symbolic
derivation.  For mode n with natural frequency ω_n, the response component that resonates has
the frequency r·Ω, r = ``harmonic``/``period`` (Ω, 3Ω or Ω/3), and the book's detuning σ is
measured on the faster of the two frequencies that meet:

=================  =====  ========  ========  ==================  =====================
resonance          p:q    period ν  harmonic  Ω(σ)                σ(Ω)
=================  =====  ========  ========  ==================  =====================
primary            1:1    1         1         ω_n + σ             Ω − ω_n
superharmonic      3:1    1         3         (ω_n + σ)/3         3Ω − ω_n
subharmonic        1:3    3         1         3ω_n + σ            Ω − 3ω_n
=================  =====  ========  ========  ==================  =====================

``period`` ν: the response repeats after ν forcing periods (its base frequency is Ω/ν);
``harmonic``: the harmonic of Ω/ν that resonates with ω_n.  p:q is the ratio of the response
frequency to the forcing frequency.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import checks

__all__ = ["Resonance", "RESONANCES", "resonance", "NAMES"]


@dataclass(frozen=True)
class Resonance:
    """One row of the table (module text).

    Attributes
    ----------
    name : str
        ``"primary"``, ``"superharmonic"`` or ``"subharmonic"``.
    p, q : int
        The response frequency is p/q times the forcing frequency.
    period : int
        ν: the periodic response repeats after ν forcing periods.
    harmonic : int
        The harmonic of Ω/ν that resonates with ω_n.
    scale : int
        σ = scale·(rΩ − ω_n), r = p/q: the detuning is measured on the faster frequency.
    hard : bool
        The excitation is hard (order ε⁰, Eqs. (49)–(54): the secondary resonances) rather than
        soft (order ε, Eq. (14): the primary resonance).
    detuning : str
        The detuning's name (the CSV column): ``"sigma"``.
    component : str
        The name of the resonant component's amplitude (the CSV column): ``"a"``.
    """

    name: str
    p: int
    q: int
    period: int
    harmonic: int
    scale: int
    hard: bool
    detuning: str = "sigma"
    component: str = "a"

    @property
    def ratio(self) -> float:
        """r = p/q: the response frequency over the forcing frequency."""
        return self.p / self.q

    @property
    def label(self) -> str:
        """``"1:1"``, ``"3:1"`` or ``"1:3"``."""
        return f"{self.p}:{self.q}"

    @property
    def fast(self) -> int:
        """scale·r, an integer: σ = fast·Ω − scale·ω_n."""
        return self.scale * self.p // self.q

    def Omega(self, sigma, omega_n):
        """The forcing frequency at detuning σ (vectorised): (σ + scale·ω_n)/fast."""
        return (np.asarray(sigma, float) + self.scale * omega_n) / self.fast

    def sigma(self, Omega, omega_n):
        """The detuning at forcing frequency Ω (vectorised); the inverse of :meth:`Omega`."""
        return self.fast * np.asarray(Omega, float) - self.scale * omega_n

    def sigma_min(self, omega_n) -> float:
        """The detuning at which Ω = 0 (every σ of the resonance lies above it)."""
        return float(self.sigma(0.0, omega_n))


RESONANCES = {
    "primary": Resonance("primary", 1, 1, period=1, harmonic=1, scale=1, hard=False),
    "superharmonic": Resonance("superharmonic", 3, 1, period=1, harmonic=3, scale=1, hard=True),
    "subharmonic": Resonance("subharmonic", 1, 3, period=3, harmonic=1, scale=3, hard=True),
}
NAMES = tuple(RESONANCES)


def resonance(kind) -> Resonance:
    """The table's row for ``kind`` (a name, or a :class:`Resonance` returned as it is)."""
    if isinstance(kind, Resonance):
        return kind
    checks.choice(kind, "kind", NAMES)
    return RESONANCES[kind]
