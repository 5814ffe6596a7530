"""Candidate effects: named physical extensions of a lumped body model.

Each effect turns a base :class:`~seatvib.models.LumpedModel` (the paper's 6-DoF by default)
into an *extended* model with a few parameters of its own. Extensions are themselves
``LumpedModel`` objects (extra masses, extra links, re-routed links), plus at most a structural
loss factor (complex stiffness) or a frequency-dependent damping law; every response, base or
extended, is the FRF of Eqs 7-11 (:func:`extended_magnitudes`, identical to
:func:`seatvib.frf.body_frf` when no damping law is set, and vectorised over a population and
the frequency grid when one is).

Every effect parameter has a *prior*: a normal distribution on a transformed coordinate
(``log10`` for positive quantities, ``logit`` for fractions, ``linear`` otherwise) whose central
95 % interval is [lower, upper] unless a prior mean and sd are given. These priors enter the
Bayesian evidence of :mod:`seatvib.discovery` (their width is the Occam penalty of the effect).

Effects in :data:`EFFECTS`, each parametrised generally enough to fit the effect when it comes
in a slightly different form than the textbook one:

``backrest_support``
    A spring k_b (N/m) and a damper c_b (N s/m) from the back segment (m5) to the seat frame:
    the paper and Boileau's data have no backrest; a subject leaning on one adds this path.
    The seat force then includes the backrest force (a force plate under the whole seat).
    m5 is the only back segment of the 6-DoF, so the contact point is not a parameter.
``visceral_mode``
    A visceral mass m_v = phi_v m2 hung on the abdomen m2 with resonance frequency f_v and
    damping ratio zeta_v (k_v = m_v (2 pi f_v)^2, c_v = 2 zeta_v sqrt(k_v m_v)). The mass is
    taken out of the body so that the total is unchanged: the share w_abd from the abdomen,
    the rest from every body segment in proportion to its mass. w_abd = 1 is "the viscera are
    part of the abdomen segment", w_abd -> 0 "the viscera's mass was spread over the whole
    body's segments" (a visceral mode that redistributes the whole body's mass): both forms,
    and mixtures, are one candidate.
``hysteretic_damping``
    Structural loss factors, k -> k (1 + j eta): eta_seat on the links to the seat (the
    buttock-thigh tissue under the pelvis) and eta_body on every other spring. Rate-independent
    tissue damping concentrated in the seat contact or spread through the body are both covered.
    Each eta is a fraction in (0, 1) (logit-normal prior): more loss than storage is not tissue.
``seat_cushion``
    A compliant cushion, spring k_c parallel to damper c_c, with a cushion mass m_c (kg),
    between the seat platform and every link of the body that rested on it (the pelvis link):
    a foam seat instead of a rigid one. The cushion mass is carried by the platform, so
    APM -> body + m_c; m_c -> 0 (log prior down to 0.05 kg) is the massless cushion.
``frequency_dependent_damping``
    Every damper follows a power law c(f) = c (f / f_ref)^(-alpha): the frequency dependence
    of the damping coefficients implied by Muksian & Nash (J. Biomech. 7, 1974, 209-215) and
    the nonlinear dampers of the Muksian model the paper cites (its ref. [5]). alpha = 0 is the
    base. f_ref (where the dampers keep their base values) is a parameter: a power law about
    another frequency is the same law with every damper rescaled, which a base known to a few
    per cent cannot absorb.

``NONE`` is the base model itself (no extra parameter) so the same code path scores it.
Two effects combine with :func:`combine` (``"visceral_mode+backrest_support"``; forward
selection in :mod:`seatvib.discovery`): topology-changing effects are applied first (cushion,
visceral mode, backrest), then the loss factors and the damping law over all links of the result.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.special import expit, logit

from .frf import body_frf
from .io import positive_number
from .models import SEAT, LumpedModel, model_from_dict

F_REF_HZ = 5.0  # default reference frequency of the power-law damping (estimated: Boileau's STHT peak)
TRANSFORMS = ("log10", "logit", "linear")


@dataclass(frozen=True)
class EffectParam:
    """One parameter of a candidate effect: SI unit, prior, start value and provenance.

    The prior is normal on the transformed coordinate (``transform``); by default its mean and
    sd put [lower, upper] at the 2.5 % / 97.5 % points (mean +- 1.96 sd).
    """

    name: str
    unit: str
    lower: float
    upper: float
    start: float
    transform: str      # "log10", "logit" (a fraction in (0, 1)) or "linear"
    source: str         # "estimated" / "literature: ..." -- where the prior comes from
    meaning: str
    prior_mean: float | None = None   # in the transformed coordinate
    prior_sd: float | None = None

    def __post_init__(self):
        if self.transform not in TRANSFORMS:
            raise ValueError(f"effect parameter {self.name}: transform must be one of {TRANSFORMS}")
        if self.transform == "log10" and self.lower <= 0:
            raise ValueError(f"effect parameter {self.name}: log-scaled bounds need lower > 0")
        if self.transform == "logit" and not (0 < self.lower < self.upper < 1):
            raise ValueError(f"effect parameter {self.name}: a fraction needs 0 < lower < upper < 1")
        if not (self.lower < self.upper) or not (self.lower <= self.start <= self.upper):
            raise ValueError(f"effect parameter {self.name}: need lower < upper and start within "
                             f"[{self.lower}, {self.upper}], got start {self.start}")
        if self.prior_sd is not None:
            positive_number(self.prior_sd, f"effect parameter {self.name}: prior_sd")

    @property
    def log(self) -> bool:
        return self.transform == "log10"

    def encode(self, v):
        v = np.asarray(v, dtype=float)
        if self.transform == "log10":
            return np.log10(v)
        if self.transform == "logit":
            return logit(v)
        return v

    def decode(self, x):
        x = np.asarray(x, dtype=float)
        if self.transform == "log10":
            return 10.0 ** x
        if self.transform == "logit":
            return expit(x)
        return x

    @property
    def mean(self) -> float:
        if self.prior_mean is not None:
            return float(self.prior_mean)
        return float(0.5 * (self.encode(self.lower) + self.encode(self.upper)))

    @property
    def sd(self) -> float:
        if self.prior_sd is not None:
            return float(self.prior_sd)
        return float((self.encode(self.upper) - self.encode(self.lower)) / (2 * 1.959964))


@dataclass(frozen=True)
class Mapped:
    """Extended parameter vectors for a population, plus the non-LumpedModel parts of an effect.

    theta : (N, P_ext) in ``model.param_names`` order, SI.
    loss_factor : (N, L_ext) structural loss factor per link, or None.
    damping_exponent : (N,) alpha of c(f) = c (f/f_ref)^(-alpha), or None.
    damping_ref_hz : (N,) f_ref of that law (Hz), or None (then F_REF_HZ).
    """

    theta: np.ndarray
    loss_factor: np.ndarray | None = None
    damping_exponent: np.ndarray | None = None
    damping_ref_hz: np.ndarray | None = None


@dataclass
class BoundEffect:
    """An effect attached to one base model: the extended topology and the parameter map."""

    effect: "Effect"
    base: LumpedModel
    model: LumpedModel
    _map: Callable[[Mapped, np.ndarray], Mapped] = field(repr=False)

    @property
    def name(self) -> str:
        return self.effect.name

    def map(self, base_theta: np.ndarray, eff: np.ndarray | None = None) -> Mapped:
        """Extended parameters for base vectors (Pb,) or (N, Pb) and effect vectors (Pe,) or (N, Pe)."""
        bt = np.atleast_2d(np.asarray(base_theta, dtype=float))
        if bt.shape[1] != len(self.base.params):
            raise ValueError(f"base_theta: model {self.base.name!r} takes {len(self.base.params)} parameters, "
                             f"got {bt.shape[1]}")
        pe = len(self.effect.params)
        e = np.zeros((1, 0)) if eff is None else np.atleast_2d(np.asarray(eff, dtype=float))
        if e.shape[1] != pe:
            raise ValueError(f"effect {self.name!r} takes {pe} parameters "
                             f"({[p.name for p in self.effect.params]}), got {e.shape[1]}")
        n = max(bt.shape[0], e.shape[0])
        bt = np.broadcast_to(bt, (n, bt.shape[1]))
        e = np.broadcast_to(e, (n, pe))
        return self._map(Mapped(np.array(bt, dtype=float)), e)

    def response(self, base_theta: np.ndarray, eff: np.ndarray | None, freq_hz: np.ndarray) -> dict[str, np.ndarray]:
        """Magnitudes {'stht' (-), 'dpmi' (N s/m), 'apm' (kg)}, each (N, F), of the extended model."""
        return extended_magnitudes(self.model, self.map(base_theta, eff), freq_hz)


@dataclass(frozen=True)
class Effect:
    """A named candidate effect: its parameters and how it extends a base model."""

    name: str
    meaning: str                      # one line, physical
    params: tuple[EffectParam, ...]
    bind_fn: Callable[..., BoundEffect] = field(repr=False, compare=False)
    acts_on: str = ""                 # in words: where in the body/seat it acts
    order: int = 0                    # position when combined with another effect (topology first)

    @property
    def param_names(self) -> list[str]:
        return [p.name for p in self.params]

    @property
    def param_units(self) -> list[str]:
        return [p.unit for p in self.params]

    def bind(self, base: LumpedModel, body: tuple[str, ...] | None = None) -> BoundEffect:
        """Attach to ``base``; ``body``: names of the body's own masses (default: all of ``base``)."""
        return self.bind_fn(base, self, tuple(body) if body is not None else tuple(base.mass_names))

    # the prior's coordinates
    def encode(self, values: np.ndarray) -> np.ndarray:
        v = np.atleast_1d(np.asarray(values, dtype=float))
        if not self.params:
            return np.zeros(v.shape[:-1] + (0,))
        return np.stack([p.encode(v[..., i]) for i, p in enumerate(self.params)], axis=-1)

    def decode(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if not self.params:
            return np.zeros(x.shape[:-1] + (0,))
        return np.stack([p.decode(x[..., i]) for i, p in enumerate(self.params)], axis=-1)

    @property
    def prior_mean(self) -> np.ndarray:
        return np.array([p.mean for p in self.params], dtype=float)

    @property
    def prior_sd(self) -> np.ndarray:
        return np.array([p.sd for p in self.params], dtype=float)

    @property
    def lower(self) -> np.ndarray:
        return np.array([p.lower for p in self.params], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        return np.array([p.upper for p in self.params], dtype=float)

    @property
    def start(self) -> np.ndarray:
        return np.array([p.start for p in self.params], dtype=float)

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(self.name.split("+"))


# ----------------------------------------------------------------- the one response function
def extended_magnitudes(model: LumpedModel, mapped: Mapped, freq_hz: np.ndarray) -> dict[str, np.ndarray]:
    """Response magnitudes of ``model`` at ``mapped`` parameters (Eqs 7-11), each (N, F).

    Without a damping law this is :func:`seatvib.frf.body_frf`. With one, every damper (and the
    seat-link damping vector b_c) is scaled by (f/f_ref)^(-alpha) at each frequency, assembled
    for the whole population and grid at once.
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if mapped.damping_exponent is None:
        return body_frf(model, mapped.theta, f, loss_factor=mapped.loss_factor).magnitudes()
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise ValueError("freq_hz: frequencies must be positive and finite")
    N = mapped.theta.shape[0]
    alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-1), (N,))
    fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
    fref = np.broadcast_to(fref, (N,))
    scale = (f[None, :] / fref[:, None]) ** (-alpha[:, None])            # (N, F)
    M, C, K, b_k, b_c = model.matrices(mapped.theta, loss_factor=mapped.loss_factor)
    w = 2 * np.pi * f
    jws = 1j * w[None, :] * scale                                          # (N, F)
    A = K[:, None] - (w**2)[None, :, None, None] * M[:, None] + jws[:, :, None, None] * C[:, None]
    rhs = b_k[:, None, :] + jws[:, :, None] * b_c[:, None, :]
    T = np.linalg.solve(A, rhs[..., None])[..., 0]
    force = np.sum(rhs * (1.0 - T), axis=-1)
    jw = 1j * w[None, :]
    return {"stht": np.abs(T[..., model.stht_output]), "dpmi": np.abs(force / jw), "apm": np.abs(force / jw**2)}


# ----------------------------------------------------------------- topology helpers
def _mass_index(base: LumpedModel, name: str, effect: str) -> int:
    if name not in base.mass_names:
        raise ValueError(f"effect {effect!r}: base model {base.name!r} has no mass {name!r} "
                         f"(masses: {list(base.mass_names)}); this effect needs it")
    return base.mass_names.index(name)


def _extended_model(base: LumpedModel, suffix: str, new_masses: list[dict], new_links: list[dict],
                    reroute_seat_to: str | None = None, description: str = "") -> LumpedModel:
    """Copy of ``base`` (as a dict) with masses and links appended; optionally every seat link re-routed."""
    d = base.to_dict()
    if reroute_seat_to is not None:
        for link in d["links"]:
            link["between"] = [reroute_seat_to if b == SEAT else b for b in link["between"]]
    d["masses"] = d["masses"] + new_masses
    d["links"] = d["links"] + new_links
    d["name"] = f"{base.name}+{suffix}"
    d["description"] = description or d.get("description", "")
    d["stht_output"] = base.mass_names[base.stht_output]
    d["total_mass_kg"] = base.total_mass_kg
    return model_from_dict(d, f"<{base.name}+{suffix}>")


def _link(a: str, b: str, k: str, c: str, kval: float, cval: float) -> dict:
    return {"between": [a, b], "k": {"name": k, "value": kval, "unit": "N/m", "source": "effect parameter"},
            "c": {"name": c, "value": cval, "unit": "N s/m", "source": "effect parameter"}}


def _split(base: LumpedModel, bt: np.ndarray):
    return bt[:, base.mass_slice], bt[:, base.k_slice], bt[:, base.c_slice]


def _append(base: LumpedModel, mp: Mapped, masses=(), ks=(), cs=()) -> np.ndarray:
    m, k, c = _split(base, mp.theta)
    col = lambda xs: [np.asarray(x, float).reshape(-1, 1) for x in xs]  # noqa: E731
    return np.hstack([m, *col(masses), k, *col(ks), c, *col(cs)])


# ----------------------------------------------------------------- the effects
def _bind_none(base: LumpedModel, eff: "Effect", body) -> BoundEffect:
    return BoundEffect(eff, base, base, lambda mp, e: mp)


def _bind_backrest(base: LumpedModel, eff: "Effect", body, back: str = "m5") -> BoundEffect:
    _mass_index(base, back, eff.name)
    model = _extended_model(base, "backrest", [], [_link(SEAT, back, "k_b", "c_b", 2000.0, 100.0)],
                            description="base model plus a backrest spring-damper from the back segment to the seat")

    def fmap(mp, e):
        return Mapped(_append(base, mp, ks=[e[:, 0]], cs=[e[:, 1]]))

    return BoundEffect(eff, base, model, fmap)


def _bind_visceral(base: LumpedModel, eff: "Effect", body, host: str = "m2") -> BoundEffect:
    j = _mass_index(base, host, eff.name)
    body_idx = np.array([base.mass_names.index(b) for b in body if b in base.mass_names])
    model = _extended_model(base, "viscera",
                            [{"name": "m_v", "label": "Viscera", "value": 1.0, "unit": "kg", "source": "effect parameter"}],
                            [_link(host, "m_v", "k_v", "c_v", 3000.0, 50.0)],
                            description="base model plus a visceral mass (taken from the body) hung on the abdomen")

    def fmap(mp, e):
        m = np.array(mp.theta[:, base.mass_slice], dtype=float)
        phi, fv, zeta, w = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
        mv = phi * m[:, j]
        mb = m[:, body_idx]
        share = mb / mb.sum(axis=1, keepdims=True)
        m[:, body_idx] -= ((1.0 - w) * mv)[:, None] * share
        m[:, j] -= w * mv
        kv = mv * (2 * np.pi * fv) ** 2
        cv = 2 * zeta * np.sqrt(kv * mv)
        _, k, c = _split(base, mp.theta)
        return Mapped(np.hstack([m, mv[:, None], k, kv[:, None], c, cv[:, None]]))

    # the extended model's own values: the base defaults with the effect at its start values
    # (the visceral mass taken from the body), not placeholders
    th0 = fmap(Mapped(np.asarray(base.defaults, dtype=float)[None]), eff.start[None]).theta[0]
    model = model.with_values(th0)
    return BoundEffect(eff, base, model, fmap)


def _seat_links(model: LumpedModel) -> np.ndarray:
    return np.array([(-1 in l) for l in model.links], dtype=bool)


def _bind_hysteretic(base: LumpedModel, eff: "Effect", body) -> BoundEffect:
    seat = _seat_links(base)

    def fmap(mp, e):
        eta = np.where(seat[None, :], e[:, :1], e[:, 1:2])
        return Mapped(mp.theta, loss_factor=eta, damping_exponent=mp.damping_exponent,
                      damping_ref_hz=mp.damping_ref_hz)

    return BoundEffect(eff, base, base, fmap)


def _bind_cushion(base: LumpedModel, eff: "Effect", body) -> BoundEffect:
    model = _extended_model(base, "cushion",
                            [{"name": "m_c", "label": "Seat cushion", "value": 1.0, "unit": "kg", "source": "effect parameter"}],
                            [_link(SEAT, "m_c", "k_c", "c_c", 1.0e5, 500.0)], reroute_seat_to="m_c",
                            description="base model on a compliant seat cushion (mass, spring, damper) above the platform")

    def fmap(mp, e):
        return Mapped(_append(base, mp, masses=[e[:, 0]], ks=[e[:, 1]], cs=[e[:, 2]]))

    return BoundEffect(eff, base, model, fmap)


def _bind_freqdamp(base: LumpedModel, eff: "Effect", body) -> BoundEffect:
    def fmap(mp, e):
        return Mapped(mp.theta, loss_factor=mp.loss_factor, damping_exponent=e[:, 0], damping_ref_hz=e[:, 1])

    return BoundEffect(eff, base, base, fmap)


_EST = "estimated (prior wide enough for any seated subject; no published value for this seat)"

NONE = Effect("none", "the base model as it is (no extra effect)", (), _bind_none, "—")

EFFECTS: dict[str, Effect] = {
    e.name: e for e in (
        Effect("backrest_support",
               "a spring and a damper from the back segment (m5) to the seat frame: the subject leans on a backrest",
               (EffectParam("k_b", "N/m", 30.0, 1.0e5, 2000.0, "log10", _EST, "backrest contact stiffness"),
                EffectParam("c_b", "N s/m", 3.0, 3000.0, 100.0, "log10", _EST, "backrest contact damping")),
               _bind_backrest, "back segment m5 to the seat frame", order=2),
        Effect("visceral_mode",
               "a visceral mass hung on the abdomen (m2) by a spring and a damper, its mass taken out of the body "
               "(from the abdomen and/or every segment)",
               (EffectParam("phi_v", "-", 0.03, 0.8, 0.25, "logit", _EST, "visceral mass as a fraction of m2"),
                EffectParam("f_v", "Hz", 2.0, 15.0, 5.0, "log10",
                            "estimated (prior spans 2-15 Hz; literature puts the visceral resonance near 4-8 Hz)",
                            "resonance frequency of the viscera on the abdomen, sqrt(k_v/m_v)/(2 pi)"),
                EffectParam("zeta_v", "-", 0.05, 1.0, 0.25, "log10", _EST, "damping ratio of the visceral mode"),
                EffectParam("w_abd", "-", 0.05, 0.95, 0.5, "logit", _EST,
                            "share of the visceral mass taken from the abdomen (the rest from every body segment "
                            "in proportion to its mass)")),
               _bind_visceral, "abdomen m2 (internal mode)", order=1),
        Effect("hysteretic_damping",
               "structural loss factors, k -> k(1 + j eta), on the seat contact and on every other spring: "
               "rate-independent tissue damping",
               (EffectParam("eta_seat", "-", 1.0e-3, 0.9, 0.05, "logit",
                            "estimated (soft tissue loss factors are of order 0.05-0.5; a fraction below 1: "
                            "more loss than storage per cycle is not tissue)",
                            "loss factor of the links to the seat (buttock-thigh tissue)"),
                EffectParam("eta_body", "-", 1.0e-3, 0.9, 0.05, "logit",
                            "estimated (soft tissue loss factors are of order 0.05-0.5; a fraction below 1)",
                            "loss factor of every other spring of the body")),
               _bind_hysteretic, "every spring of the body (seat contact and the rest separately)", order=3),
        Effect("seat_cushion",
               "a compliant cushion (spring parallel to a damper, with a cushion mass) between the platform and the pelvis link",
               (EffectParam("m_c", "kg", 0.05, 3.0, 1.0, "log10", "estimated (foam cushions weigh 0.5-2 kg)", "cushion mass"),
                EffectParam("k_c", "N/m", 1.0e3, 1.0e6, 1.0e5, "log10", _EST, "cushion stiffness"),
                EffectParam("c_c", "N s/m", 10.0, 1.0e4, 500.0, "log10", _EST, "cushion damping")),
               _bind_cushion, "between the seat platform and the pelvis link", order=0),
        Effect("frequency_dependent_damping",
               "every damper follows c(f) = c (f/f_ref)^(-alpha): frequency-dependent damping after Muksian & Nash (1974)",
               (EffectParam("alpha", "-", -1.0, 1.0, 0.3, "linear",
                            "literature: Muksian & Nash, J. Biomech. 7 (1974) 209-215 imply frequency-dependent "
                            "damping; the power-law form and the prior N(0, 0.51) are estimated", "damping power-law exponent",
                            prior_mean=0.0),
                EffectParam("f_ref", "Hz", 2.0, 12.5, 5.0, "log10",
                            "estimated (the frequency where the dampers keep their base values; prior 2-12.5 Hz "
                            "around Boileau's STHT peak)", "reference frequency of the power law")),
               _bind_freqdamp, "every damper of the body", order=4),
    )
}


def combine(names) -> Effect:
    """The effect of several candidates at once (``"a+b"``), applied in the canonical order."""
    effs = sorted((EFFECTS[n] if n in EFFECTS else _unknown(n) for n in names), key=lambda e: e.order)
    if len({e.name for e in effs}) != len(effs):
        raise ValueError(f"combine: an effect appears twice in {list(names)}")
    params = tuple(p for e in effs for p in e.params)
    sizes = [len(e.params) for e in effs]

    def bind_fn(base, eff, body):
        bounds, model = [], base
        for e in effs:
            b = e.bind(model, body)
            bounds.append(b)
            model = b.model

        def fmap(mp, ev):
            i = 0
            for b, k in zip(bounds, sizes):
                mp = b._map(mp, ev[:, i:i + k])
                i += k
            return mp

        return BoundEffect(eff, base, model, fmap)

    return Effect("+".join(e.name for e in effs), "; ".join(e.meaning for e in effs), params, bind_fn,
                  "; ".join(e.acts_on for e in effs), order=max(e.order for e in effs))


def _unknown(name):
    raise ValueError(f"unknown effect {name!r}; known: {['none', *EFFECTS]}")


def get_effect(name: str) -> Effect:
    """The effect called ``name`` (``"none"`` is the base model; ``"a+b"`` combines two)."""
    if name == NONE.name:
        return NONE
    if name in EFFECTS:
        return EFFECTS[name]
    if "+" in name:
        return combine(name.split("+"))
    return _unknown(name)


def effect_size(bound: BoundEffect, base_theta: np.ndarray, eff: np.ndarray, freq_hz: np.ndarray,
                responses=("stht", "dpmi", "apm")) -> np.ndarray:
    """RMS over ``responses`` and frequencies of ln(|H_extended| / |H_base|), (N,): how strong an effect is."""
    ext = bound.response(base_theta, eff, freq_hz)
    base = body_frf(bound.base, np.atleast_2d(base_theta), freq_hz).magnitudes()
    d = np.concatenate([np.log(ext[r] / base[r]) for r in responses], axis=1)
    return np.sqrt(np.mean(d**2, axis=1))


def log_response_jacobian(model: LumpedModel, mapped: Mapped, freq_hz: np.ndarray, responses=("stht", "dpmi", "apm")):
    """ln|H| of ``responses`` (N, R*F) and its analytic derivative with respect to the model's
    parameter vector theta (N, R*F, P), at fixed loss factors and damping law.

    With A = K - w^2 M + j w s C (s = (f/f_ref)^(-alpha), or 1) and T = A^-1 b:
    dT/dtheta_p = A^-1 (db/dtheta_p - dA/dtheta_p T) (one batched solve with P right-hand sides),
    dF/dtheta_p = sum_i db_i/dtheta_p (1 - T_i) - b_i dT_i/dtheta_p, and d ln|H| = Re(dH / H).
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    th = np.atleast_2d(mapped.theta)
    N, P = th.shape
    n, L = model.n_dof, model.n_links
    D, s = model._incidence()                                  # (L, n), (L,)
    Bs = np.abs(D) * s[:, None]                                # (L, n) seat-link selector
    if mapped.damping_exponent is None:
        scale = np.ones((N, f.size))
    else:
        alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-1), (N,))
        fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
        fref = np.broadcast_to(fref, (N,))
        scale = (f[None, :] / fref[:, None]) ** (-alpha[:, None])
    eta = np.zeros((N, L)) if mapped.loss_factor is None else np.broadcast_to(mapped.loss_factor, (N, L))
    M, C, K, b_k, b_c = model.matrices(th, loss_factor=None if mapped.loss_factor is None else eta)
    w = 2 * np.pi * f
    jws = 1j * w[None, :] * scale                                          # (N, F)
    A = K[:, None] - (w**2)[None, :, None, None] * M[:, None] + jws[:, :, None, None] * C[:, None]
    rhs = b_k[:, None, :] + jws[:, :, None] * b_c[:, None, :]              # (N, F, n)
    T = np.linalg.solve(A, rhs[..., None])[..., 0]                         # (N, F, n)
    force = np.sum(rhs * (1.0 - T), axis=-1)                               # (N, F)
    # G[..., :, p] = db/dtheta_p - dA/dtheta_p T
    G = np.zeros((N, f.size, n, P), dtype=complex)
    idx = np.arange(n)
    G[:, :, idx, idx] = (w**2)[None, :, None] * T                          # masses: dA = -w^2 E_ii
    DT = np.einsum("ln,Nfn->Nfl", D, T)                                    # relative displacements per link
    kfac = (1.0 + 1j * eta)[:, None, :]                                     # (N, 1, L)
    link_term = Bs[None, None].transpose(0, 1, 3, 2) - D.T[None, None, :, :] * DT[:, :, None, :]  # (N, F, n, L)
    G[..., n:n + L] = kfac[:, :, None, :] * link_term
    G[..., n + L:] = jws[:, :, None, None] * link_term
    dT = np.linalg.solve(A, G)                                             # (N, F, n, P)
    drhs = np.zeros((N, f.size, n, P), dtype=complex)
    drhs[..., n:n + L] = kfac[:, :, None, :] * Bs.T[None, None]
    drhs[..., n + L:] = jws[:, :, None, None] * Bs.T[None, None]
    dF = np.einsum("Nfnp,Nfn->Nfp", drhs, 1.0 - T) - np.einsum("Nfn,Nfnp->Nfp", rhs, dT)
    dlogF = np.real(dF / force[..., None])
    head = model.stht_output
    out, jac = [], []
    jw = 1j * w[None, :]
    for r in responses:
        if r == "stht":
            out.append(np.log(np.abs(T[..., head])))
            jac.append(np.real(dT[:, :, head, :] / T[..., head, None]))
        elif r == "dpmi":
            out.append(np.log(np.abs(force / jw)))
            jac.append(dlogF)
        elif r == "apm":
            out.append(np.log(np.abs(force / jw**2)))
            jac.append(dlogF)
        else:
            raise ValueError(f"responses: unknown {r!r}")
    return np.concatenate(out, axis=1), np.concatenate(jac, axis=1)
