"""effects: the documented contracts that the response tests of test_effects.py do not pin down --
the checks of an effect parameter and their messages, the prior's closed forms, the bookkeeping of a
combined effect (names, meanings, order, parameter slices, which masses are the body), the extended
models' names and labels, and the loss factors surviving a damping law applied after them.
"""

from __future__ import annotations

import numpy as np
import pytest

from seatvib.effects import (EFFECTS, NONE, EffectParam, Mapped, combine, extended_magnitudes, get_effect,
                             log_response_jacobian)
from seatvib.frf import body_frf

F = np.geomspace(0.5, 20.0, 7)


def _p(lower=1.0, upper=2.0, start=1.5, transform="linear", **kw):
    return EffectParam("a", "-", lower, upper, start, transform, "test", "test parameter", **kw)


# ----------------------------------------------------------------- EffectParam checks
@pytest.mark.parametrize("kw, msg", [
    (dict(transform="log"), r"^effect parameter a: transform must be one of \('log10', 'logit', 'linear'\)$"),
    (dict(lower=0.0, transform="log10"), r"^effect parameter a: log-scaled bounds need lower > 0$"),
    (dict(lower=-1.0, upper=2.0, start=1.0, transform="log10"), r"log-scaled bounds need lower > 0"),
    (dict(lower=0.0, upper=0.5, start=0.2, transform="logit"), r"^effect parameter a: a fraction needs 0 < lower < upper < 1$"),
    (dict(lower=0.1, upper=1.0, start=0.2, transform="logit"), r"a fraction needs 0 < lower < upper < 1"),
    (dict(lower=0.5, upper=0.5, start=0.5, transform="logit"), r"a fraction needs 0 < lower < upper < 1"),
    (dict(lower=0.1, upper=1.5, start=0.2, transform="logit"), r"a fraction needs 0 < lower < upper < 1"),
    (dict(lower=2.0, upper=2.0, start=2.0), r"^effect parameter a: need lower < upper and start within \[2.0, 2.0\], "
                                             r"got start 2.0$"),
    (dict(lower=3.0, upper=2.0, start=2.5), r"need lower < upper"),
    (dict(start=0.5), r"need lower < upper and start within \[1.0, 2.0\], got start 0.5"),
    (dict(start=2.5), r"got start 2.5"),
    (dict(prior_sd=-1.0), r"^effect parameter a: prior_sd: expected a positive finite number, got -1"),
    (dict(prior_sd=0.0), r"prior_sd"),
])
def test_effect_parameter_rejects_inconsistent_priors(kw, msg):
    with pytest.raises(ValueError, match=msg):
        _p(**kw)


@pytest.mark.parametrize("kw", [
    dict(start=1.0), dict(start=2.0),                                        # start on either bound
    dict(lower=1e-12, upper=1.0, start=0.5, transform="log10"),
    dict(lower=1e-3, upper=0.999, start=1e-3, transform="logit"),
    dict(lower=-5.0, upper=-1.0, start=-2.0),                                # linear: any sign
    dict(lower=0.5, upper=3.0, start=1.0, transform="linear"),              # a fraction check only for logit
    dict(prior_sd=0.3),
])
def test_effect_parameter_accepts_consistent_priors(kw):
    _p(**kw)


def test_prior_closed_forms():
    """Normal prior on the transformed coordinate; by default [lower, upper] at mean -+ 1.959964 sd."""
    p = _p(lower=10.0, upper=1000.0, start=100.0, transform="log10")
    assert p.log is True and _p().log is False
    assert p.encode(100.0) == pytest.approx(2.0) and p.decode(3.0) == pytest.approx(1000.0)
    assert p.mean == pytest.approx(2.0) and p.sd == pytest.approx(2.0 / (2 * 1.959964))
    q = _p(lower=0.2, upper=0.8, start=0.5, transform="logit")
    assert q.encode(0.5) == pytest.approx(0.0, abs=1e-15)
    assert q.encode(0.8) == pytest.approx(np.log(4.0)) and q.decode(np.log(4.0)) == pytest.approx(0.8)
    assert q.mean == pytest.approx(0.0, abs=1e-15) and q.sd == pytest.approx(2 * np.log(4.0) / (2 * 1.959964))
    r = _p(lower=-1.0, upper=3.0, start=0.0)
    assert r.encode(2.5) == 2.5 and r.decode(-0.5) == -0.5
    assert r.mean == pytest.approx(1.0) and r.sd == pytest.approx(4.0 / (2 * 1.959964))
    s = _p(lower=-1.0, upper=3.0, start=0.0, prior_mean=0.25, prior_sd=0.5)
    assert s.mean == 0.25 and s.sd == 0.5


def test_effect_vectors_of_its_parameters():
    e = EFFECTS["visceral_mode"]
    assert e.param_names == ["phi_v", "f_v", "zeta_v", "w_abd"]
    assert e.param_units == ["-", "Hz", "-", "-"]
    np.testing.assert_array_equal(e.lower, [0.03, 2.0, 0.05, 0.05])
    np.testing.assert_array_equal(e.upper, [0.8, 15.0, 1.0, 0.95])
    np.testing.assert_array_equal(e.start, [0.25, 5.0, 0.25, 0.5])
    np.testing.assert_allclose(e.prior_mean, [p.mean for p in e.params], rtol=0)
    np.testing.assert_allclose(e.prior_sd, [p.sd for p in e.params], rtol=0)
    x = e.encode(np.array([[0.5, 10.0, 0.1, 0.5]]))
    np.testing.assert_allclose(x, [[0.0, 1.0, -1.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(e.decode(x), [[0.5, 10.0, 0.1, 0.5]], rtol=1e-14)
    assert NONE.encode(np.zeros((3, 0))).shape == (3, 0) and NONE.decode(np.zeros((3, 0))).shape == (3, 0)
    assert NONE.prior_mean.shape == (0,) and NONE.parts == ("none",)
    assert get_effect("backrest_support+seat_cushion").parts == ("seat_cushion", "backrest_support")


# ----------------------------------------------------------------- names, errors, extended models
def test_unknown_effect_lists_every_known_one():
    known = r"known: \['none', 'backrest_support', 'visceral_mode', 'hysteretic_damping', 'seat_cushion', " \
            r"'frequency_dependent_damping'\]$"
    with pytest.raises(ValueError, match=r"^unknown effect 'zz'; " + known):
        get_effect("zz")
    with pytest.raises(ValueError, match=r"^unknown effect 'zz'; " + known):   # inside a combination
        combine(["visceral_mode", "zz"])
    with pytest.raises(ValueError, match=r"^unknown effect 'zz'"):
        get_effect("visceral_mode+zz")


def test_visceral_mode_on_a_base_without_an_abdomen_names_effect_and_mass():
    from seatvib.models import model_from_dict

    base = model_from_dict({"name": "b1", "masses": [{"name": "m1", "value": 50.0}],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 5e4},
                                       "c": {"name": "c1", "value": 1e3}}]})
    with pytest.raises(ValueError, match=r"^effect 'visceral_mode': base model 'b1' has no mass 'm2' "
                                         r"\(masses: \['m1'\]\); this effect needs it$"):
        EFFECTS["visceral_mode"].bind(base)


def test_extended_models_are_named_and_labelled(paper_model):
    v = EFFECTS["visceral_mode"].bind(paper_model).model
    assert v.name == f"{paper_model.name}+viscera"
    assert v.mass_names[-1] == "m_v" and v.mass_labels[-1] == "Viscera"
    assert v.description == "base model plus a visceral mass (taken from the body) hung on the abdomen"
    c = EFFECTS["seat_cushion"].bind(paper_model).model
    assert c.name == f"{paper_model.name}+cushion" and c.mass_labels[-1] == "Seat cushion"
    b = EFFECTS["backrest_support"].bind(paper_model).model
    assert b.name == f"{paper_model.name}+backrest"


def test_combined_effect_bookkeeping():
    parts = [EFFECTS[n] for n in ("seat_cushion", "visceral_mode", "backrest_support")]
    c = combine(["backrest_support", "visceral_mode", "seat_cushion"])
    assert c.name == "seat_cushion+visceral_mode+backrest_support"
    assert c.meaning == "; ".join(e.meaning for e in parts)
    assert c.acts_on == "; ".join(e.acts_on for e in parts)
    assert c.order == max(e.order for e in parts) == 2
    assert c.param_names == [p.name for e in parts for p in e.params]


def test_combined_map_gives_each_effect_its_own_slice_and_the_base_body(paper_model):
    """Three effects: each reads its own parameters; the visceral mass comes from the body's own segments
    (the base's masses), never from the cushion that an earlier effect added."""
    c = combine(["seat_cushion", "visceral_mode", "backrest_support"])
    b = c.bind(paper_model)
    mc, kc, cc = 1.7, 2.0e5, 700.0
    phi, fv, zeta, w = 0.2, 6.0, 0.3, 0.0
    kb, cb = 1234.0, 56.0
    th = b.map(paper_model.defaults, [mc, kc, cc, phi, fv, zeta, w, kb, cb]).theta[0]
    names = b.model.param_names
    got = dict(zip(names, th))
    m0 = paper_model.defaults[paper_model.mass_slice]
    mv = phi * m0[1]
    assert got["m_c"] == mc and got["k_c"] == kc and got["c_c"] == cc
    assert got["k_b"] == kb and got["c_b"] == cb
    assert got["m_v"] == pytest.approx(mv, rel=1e-14)
    assert got["k_v"] == pytest.approx(mv * (2 * np.pi * fv) ** 2, rel=1e-14)
    assert got["c_v"] == pytest.approx(2 * zeta * np.sqrt(mv * (2 * np.pi * fv) ** 2 * mv), rel=1e-14)
    body = [got[n] for n in paper_model.mass_names]
    np.testing.assert_allclose(body, m0 * (1 - mv / m0.sum()), rtol=1e-13)   # w_abd = 0: every segment in proportion


def test_loss_factors_survive_a_damping_law_applied_after_them(paper_model):
    c = combine(["frequency_dependent_damping", "hysteretic_damping"])
    assert c.param_names == ["eta_seat", "eta_body", "alpha", "f_ref"]   # loss factors first (order 3 < 4)
    b = c.bind(paper_model)
    mp = b.map(paper_model.defaults, [0.1, 0.02, 0.3, 4.0])
    seat = np.array([-1 in l for l in paper_model.links])
    assert mp.loss_factor is not None
    np.testing.assert_array_equal(mp.loss_factor[0], np.where(seat, 0.1, 0.02))
    assert mp.damping_exponent[0] == 0.3 and mp.damping_ref_hz[0] == 4.0
    # alpha = 0: the damping law is the identity, the response is body_frf with the loss factors
    got = b.response(paper_model.defaults, [0.1, 0.02, 0.0, 4.0], F)
    ref = body_frf(paper_model, paper_model.defaults, F, loss_factor=np.where(seat, 0.1, 0.02)[None]).magnitudes()
    for key in ref:
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, err_msg=key)


def test_bound_effect_name_and_map_messages(paper_model):
    b = EFFECTS["seat_cushion"].bind(paper_model)
    assert b.name == "seat_cushion"
    n = len(paper_model.params)
    with pytest.raises(ValueError, match=rf"^base_theta: model '{paper_model.name}' takes {n} parameters, got {n - 1}$"):
        b.map(paper_model.defaults[:-1], [1.0, 1e5, 500.0])
    with pytest.raises(ValueError, match=r"^effect 'seat_cushion' takes 3 parameters \(\['m_c', 'k_c', 'c_c'\]\), "
                                         r"got 2$"):
        b.map(paper_model.defaults, [1.0, 1e5])
    # one base vector, two effect vectors: broadcast to two rows
    mp = b.map(paper_model.defaults, [[1.0, 1e5, 500.0], [2.0, 1e5, 500.0]])
    assert mp.theta.shape == (2, n + 3)
    assert NONE.bind(paper_model).map(paper_model.defaults).theta.shape == (1, n)


# ----------------------------------------------------------------- log_response_jacobian
def _fd_log_jacobian(model, mapped, f, responses, h=1e-6):
    """Central differences of ln|H| with respect to each parameter, relative step h."""
    th = np.atleast_2d(mapped.theta)
    cols = []
    for p in range(th.shape[1]):
        step = h * th[:, p]
        up, dn = th.copy(), th.copy()
        up[:, p] += step
        dn[:, p] -= step
        mu = extended_magnitudes(model, Mapped(up, mapped.loss_factor, mapped.damping_exponent, mapped.damping_ref_hz), f)
        md = extended_magnitudes(model, Mapped(dn, mapped.loss_factor, mapped.damping_exponent, mapped.damping_ref_hz), f)
        d = np.concatenate([np.log(mu[r] / md[r]) for r in responses], axis=1)
        cols.append(d / (2 * step[:, None]))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("case", ["plain", "loss_factor", "damping_law", "law_default_fref", "both"])
def test_log_response_jacobian_matches_central_differences(paper_model, case):
    rng = np.random.default_rng(7)
    th = paper_model.defaults * rng.uniform(0.8, 1.25, (2, paper_model.defaults.size))
    L = len(paper_model.links)
    eta = rng.uniform(0.02, 0.2, (2, L)) if case in ("loss_factor", "both") else None
    alpha = np.array([0.3, -0.2]) if case in ("damping_law", "law_default_fref", "both") else None
    fref = np.array([3.0, 8.0]) if case in ("damping_law", "both") else None
    mapped = Mapped(th, eta, alpha, fref)
    responses = ("stht", "dpmi", "apm") if case != "both" else ("apm", "stht")
    out, jac = log_response_jacobian(paper_model, mapped, F, responses)
    mags = extended_magnitudes(paper_model, mapped, F)
    np.testing.assert_allclose(out, np.concatenate([np.log(mags[r]) for r in responses], axis=1), rtol=1e-10,
                               atol=1e-12)
    assert jac.shape == (2, len(responses) * F.size, th.shape[1])
    fd = _fd_log_jacobian(paper_model, mapped, F, responses)
    # compare d ln|H| / d ln theta (dimensionless) so that kg, N/m and N s/m columns weigh alike
    np.testing.assert_allclose(jac * th[:, None, :], fd * th[:, None, :], rtol=1e-4,
                               atol=1e-6 * np.abs(fd * th[:, None, :]).max())


def test_log_response_jacobian_rejects_an_unknown_response(paper_model):
    with pytest.raises(ValueError, match=r"^responses: unknown 'ap'$"):
        log_response_jacobian(paper_model, Mapped(paper_model.defaults[None]), F, ("stht", "ap"))


def test_effect_size_is_zero_for_a_vanishing_effect_and_the_rms_log_ratio_otherwise(paper_model):
    b = EFFECTS["backrest_support"].bind(paper_model)
    assert get_effect("backrest_support").name == b.name
    from seatvib.effects import effect_size

    tiny = effect_size(b, paper_model.defaults, [1e-9, 1e-12], F)
    assert tiny.shape == (1,) and tiny[0] < 1e-8
    e = [5000.0, 300.0]
    ext = b.response(paper_model.defaults, e, F)
    base = body_frf(paper_model, paper_model.defaults, F).magnitudes()
    d = np.concatenate([np.log(ext[r] / base[r]) for r in ("stht", "apm")], axis=1)
    assert effect_size(b, paper_model.defaults, e, F, responses=("stht", "apm"))[0] == pytest.approx(
        np.sqrt(np.mean(d**2)), rel=1e-12)


# ----------------------------------------------------------------- second pass
@pytest.mark.parametrize("f", [[0.0, 1.0], [-1.0, 2.0], [np.nan, 1.0], [1.0, np.inf]])
def test_damping_law_path_checks_the_frequencies(paper_model, f):
    mapped = Mapped(paper_model.defaults[None], damping_exponent=np.array([0.2]))
    with pytest.raises(ValueError, match=r"^freq_hz: frequencies must be positive and finite$"):
        extended_magnitudes(paper_model, mapped, f)


def test_extended_models_carry_their_description_source_label_and_parameter_provenance(paper_model):
    back = EFFECTS["backrest_support"].bind(paper_model).model
    assert back.description == "base model plus a backrest spring-damper from the back segment to the seat"
    assert back.path == f"<{paper_model.name}+backrest>"
    cush = EFFECTS["seat_cushion"].bind(paper_model).model
    assert cush.description == ("base model on a compliant seat cushion (mass, spring, damper) above the "
                                "platform")
    visc = EFFECTS["visceral_mode"].bind(paper_model).model
    units = {"m": "kg", "k": "N/m", "c": "N s/m"}
    for model in (back, cush, visc):
        new = [p for p in model.params if p.name not in paper_model.param_names]
        assert new, model.name
        for p in new:
            assert p.unit == units[p.kind] and p.source == "effect parameter", (model.name, p)


def test_extended_model_defaults_are_the_effect_start_values(paper_model):
    for name in ("backrest_support", "seat_cushion"):
        e = EFFECTS[name]
        model = e.bind(paper_model).model
        got = dict(zip(model.param_names, model.defaults))
        assert [got[p.name] for p in e.params] == list(e.start), name


def test_missing_back_segment_names_the_effect(paper_model):
    from seatvib.models import model_from_dict

    base = model_from_dict({"name": "b1", "masses": [{"name": "m1", "value": 50.0}],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 5e4},
                                       "c": {"name": "c1", "value": 1e3}}]})
    with pytest.raises(ValueError, match=r"^effect 'backrest_support': base model 'b1' has no mass 'm5'"):
        EFFECTS["backrest_support"].bind(base)


def test_prior_coordinates_are_floats_and_keep_the_leading_shape():
    p = _p(lower=-1.0, upper=3.0, start=0.0)
    assert p.encode([1, 2]).dtype == np.float64 and p.decode([1, 2]).dtype == np.float64
    for shape in [(0,), (4, 0), (2, 3, 0)]:
        assert NONE.encode(np.zeros(shape)).shape == shape
        assert NONE.decode(np.zeros(shape)).shape == shape


def test_map_hands_on_floats_for_integer_effect_vectors(paper_model):
    """BoundEffect.map converts the effect vector to float: integer values give the float parameters."""
    b = EFFECTS["frequency_dependent_damping"].bind(paper_model)
    got, ref = b.map(paper_model.defaults, [1, 5]), b.map(paper_model.defaults, [1.0, 5.0])
    assert got.damping_exponent.dtype == np.float64 and got.damping_ref_hz.dtype == np.float64
    assert list(got.damping_exponent) == [1.0] and list(got.damping_ref_hz) == [5.0]
    np.testing.assert_array_equal(got.theta, ref.theta)
    b = EFFECTS["hysteretic_damping"].bind(paper_model)
    eta = b.map(paper_model.defaults, [[0, 0], [0, 0]]).loss_factor
    assert eta.dtype == np.float64 and eta.shape == (2, paper_model.n_links) and not eta.any()


@pytest.mark.parametrize("name", list(EFFECTS))
def test_extended_model_defaults_are_the_mapped_start(paper_model, name):
    """The extended model's default vector is the base defaults mapped with the effect's start values."""
    e = EFFECTS[name]
    b = e.bind(paper_model)
    np.testing.assert_allclose(b.model.defaults, b.map(paper_model.defaults, e.start).theta[0], rtol=1e-12)
    # the visceral mass is taken from the body, not added to it (a cushion is not part of the body)
    if name == "visceral_mode":
        assert b.model.defaults[b.model.mass_slice].sum() == pytest.approx(paper_model.defaults[paper_model.mass_slice].sum())
