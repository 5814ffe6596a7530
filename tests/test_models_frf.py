"""The lumped engine and its FRFs, checked against independent paths."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from seatvib.frf import body_frf, natural_frequencies, state_space
from seatvib.models import ModelError, load_model, model_from_dict


def test_paper_matrices_match_eqs_1_to_6(paper_model):
    """K and C written out by hand from Eqs 1-6 equal the assembled ones."""
    th = paper_model.defaults
    M, C, K, bk, bc = (a[0] for a in paper_model.matrices(th))
    k = dict(zip([f"k{i}" for i in range(1, 8)], th[6:13]))
    c = dict(zip([f"c{i}" for i in range(1, 8)], th[13:20]))
    for X, x in ((K, k), (C, c)):
        p = "k" if X is K else "c"
        v = lambda i: x[f"{p}{i}"]  # noqa: E731
        ref = np.array([
            [v(1) + v(2) + v(7), -v(2), 0, 0, -v(7), 0],
            [-v(2), v(2) + v(3), -v(3), 0, 0, 0],
            [0, -v(3), v(3) + v(4), -v(4), 0, 0],
            [0, 0, -v(4), v(4) + v(5), -v(5), 0],
            [-v(7), 0, 0, -v(5), v(5) + v(6) + v(7), -v(6)],
            [0, 0, 0, 0, -v(6), v(6)],
        ])
        np.testing.assert_allclose(X, ref)
    np.testing.assert_allclose(np.diag(M), th[:6])
    np.testing.assert_allclose(bk, [k["k1"], 0, 0, 0, 0, 0])
    np.testing.assert_allclose(bc, [c["c1"], 0, 0, 0, 0, 0])


def test_frf_matches_python_control(paper_model, wan_model):
    control = pytest.importorskip("control")
    f = np.array([0.5, 2.0, 5.0, 11.0, 20.0])
    for model in (paper_model, wan_model):
        A, B = state_space(model, model.defaults)
        n = model.n_dof
        # input z0 with z0' = s z0: B_eff(s) = B[:,0] + s B[:,1]; write as D-free system with derivative input
        # via two systems: displacement channel and velocity channel, combined with s on the second.
        Cm = np.hstack([np.eye(n), np.zeros((n, n))])
        sys_d = control.ss(A, B[:, [0]], Cm, np.zeros((n, 1)))
        sys_v = control.ss(A, B[:, [1]], Cm, np.zeros((n, 1)))
        w = 2 * np.pi * f
        Hd = np.squeeze(sys_d(1j * w))
        Hv = np.squeeze(sys_v(1j * w))
        H = Hd + (1j * w)[None, :] * Hv  # (n, F)
        r = body_frf(model, model.defaults, f)
        np.testing.assert_allclose(r.transmissibility[0].T, H, rtol=1e-9)


def test_apparent_mass_equals_sum_of_inertial_forces(paper_model):
    """F = sum m_i z_i'' (Newton for the whole body) is an independent route to APM."""
    f = np.linspace(0.3, 30, 50)
    r = body_frf(paper_model, paper_model.defaults, f)
    m = paper_model.defaults[:6]
    apm_newton = (r.transmissibility[0] * m).sum(axis=1)  # F / z0'' = sum m_i T_i
    np.testing.assert_allclose(r.apm_complex[0], apm_newton, rtol=1e-9)
    np.testing.assert_allclose(r.dpmi[0], 2 * np.pi * f * r.apm[0], rtol=1e-12)


def test_low_frequency_limits(paper_model):
    r = body_frf(paper_model, paper_model.defaults, [1e-4])
    assert r.stht[0, 0] == pytest.approx(1.0, abs=1e-6)
    assert r.apm[0, 0] == pytest.approx(paper_model.defaults[:6].sum(), rel=1e-6)


def test_time_domain_sine_matches_frf(paper_model):
    """Simulate a seat sine with solve_ivp; steady-state amplitudes equal |T_i| and |APM|."""
    A, B = state_space(paper_model, paper_model.defaults)
    for f in (2.0, 5.0, 9.0):
        w = 2 * np.pi * f
        a0 = 1e-3

        def rhs(t, x):
            return A @ x + B @ np.array([a0 * np.sin(w * t), a0 * w * np.cos(w * t)])

        T = 12.0
        t_eval = np.linspace(T - 4 / f, T, 800)
        sol = solve_ivp(rhs, (0, T), np.zeros(12), t_eval=t_eval, rtol=1e-9, atol=1e-12, method="DOP853")
        z = sol.y[:6]
        amp = (z.max(axis=1) - z.min(axis=1)) / 2 / a0
        r = body_frf(paper_model, paper_model.defaults, [f])
        np.testing.assert_allclose(amp, np.abs(r.transmissibility[0, 0]), rtol=2e-3)


def test_population_vectorisation(paper_model):
    rng = np.random.default_rng(0)
    pop = paper_model.defaults * rng.uniform(0.5, 2.0, size=(7, 20))
    f = np.array([1.0, 4.0, 10.0])
    r = body_frf(paper_model, pop, f)
    assert r.transmissibility.shape == (7, 3, 6)
    for i in range(7):
        ri = body_frf(paper_model, pop[i], f)
        np.testing.assert_allclose(r.stht[i], ri.stht[0], rtol=1e-12)


def test_natural_frequencies_undamped_two_mass():
    d = {"name": "two", "masses": [{"name": "a", "value": 2.0}, {"name": "b", "value": 1.0}],
         "links": [{"between": ["seat", "a"], "k": {"name": "k1", "value": 200.0}, "c": {"name": "c1", "value": 1e-9}},
                   {"between": ["a", "b"], "k": {"name": "k2", "value": 100.0}, "c": {"name": "c2", "value": 1e-9}}]}
    m = model_from_dict(d)
    f, z = natural_frequencies(m, m.defaults)
    # analytic: det(K - w^2 M) = 0 with K = [[300,-100],[-100,100]], M = diag(2,1)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([2.0, 1.0]), [[300.0, -100.0], [-100.0, 100.0]])).real)
    np.testing.assert_allclose(f[0], np.sqrt(w2) / (2 * np.pi), rtol=1e-6)


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d["masses"][0].update(value=-1), "masses\\[0\\].value"),
    (lambda d: d["links"][0].update(between=["seat", "nobody"]), "unknown mass 'nobody'"),
    (lambda d: d.pop("links"), "missing key 'links'"),
    (lambda d: d["links"][1]["k"].update(name="k1"), "duplicate parameter name"),
    (lambda d: d.update(stht_output="zz"), "stht_output"),
])
def test_bad_model_files(mutate, match, tmp_path, root):
    import yaml

    d = yaml.safe_load((root / "resources/models/paper_6dof.yaml").read_text())
    mutate(d)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(ModelError, match=match) as e:
        load_model(p)
    assert str(p) in str(e.value)


def test_wan_topology_reproduces_paper_statement(wan_model):
    """The paper says the Wan model's DPMI peaks at 7 Hz: our topology must give that."""
    f = np.linspace(0.5, 20, 1951)
    r = body_frf(wan_model, wan_model.defaults, f)
    assert 6.5 <= f[np.argmax(r.dpmi[0])] <= 7.5


# ----------------------------------------------------------------- analytic derivatives, modes (issue 9)
@pytest.mark.parametrize("which", ["paper", "wan"])
def test_frf_jacobian_matches_central_differences(which, paper_model, wan_model):
    from seatvib.frf import body_frf_jacobian

    model = paper_model if which == "paper" else wan_model
    rng = np.random.default_rng(0)
    th = model.defaults * rng.uniform(0.5, 2, size=(3, len(model.params)))
    f = np.array([0.5, 2.0, 5.0, 11.0, 20.0, 35.0])
    J = body_frf_jacobian(model, th, f, outputs=tuple(range(model.n_dof)))
    r = body_frf(model, th, f)
    np.testing.assert_allclose(J.transmissibility, r.transmissibility, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(J.force_per_disp, r.force_per_disp, rtol=1e-10)
    for p in range(len(model.params)):
        h = 1e-5 * th[:, p]
        tp, tm = th.copy(), th.copy()
        tp[:, p] += h
        tm[:, p] -= h
        rp, rm = body_frf(model, tp, f), body_frf(model, tm, f)
        dT = (rp.transmissibility - rm.transmissibility) / (2 * h[:, None, None])
        dF = (rp.force_per_disp - rm.force_per_disp) / (2 * h[:, None])
        np.testing.assert_allclose(J.d_transmissibility[..., p], dT, rtol=1e-5, atol=1e-7 * np.abs(dT).max())
        np.testing.assert_allclose(J.d_force_per_disp[..., p], dF, rtol=1e-5, atol=1e-7 * np.abs(dF).max())


def test_eigenvalue_derivatives_match_central_differences(paper_model):
    from seatvib.frf import eigen

    rng = np.random.default_rng(1)
    th = paper_model.defaults * rng.uniform(0.5, 2, size=(3, 20))
    dl = eigen(paper_model, th).d_lambda(paper_model)
    for p in range(20):
        h = 1e-6 * th[:, p]
        tp, tm = th.copy(), th.copy()
        tp[:, p] += h
        tm[:, p] -= h
        fd = (eigen(paper_model, tp).lam - eigen(paper_model, tm).lam) / (2 * h[:, None])
        np.testing.assert_allclose(dl[..., p], fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())


def test_modes_table_of_published_body(paper_model, wan_model):
    from seatvib.frf import modes, modes_table

    df = modes(paper_model, paper_model.defaults)
    shares = df[[c for c in df.columns if c.startswith("ke_share_")]].sum(axis=1)
    np.testing.assert_allclose(shares, 1.0, rtol=1e-12)
    osc = df[df.kind == "oscillatory"]
    # every oscillatory mode is one complex pair of the 12 roots; real roots are the rest
    assert 2 * len(osc) + (df.kind == "overdamped").sum() == 12
    assert (df.natural_frequency_hz.diff().dropna() >= 0).all()
    assert ((df.damping_ratio > 0) & (df.damping_ratio <= 1 + 1e-12)).all()
    # published Table 2: a 35 Hz chest mode with damping ratio 0.30 (above the 20 Hz data)
    hi = osc[osc.natural_frequency_hz > 20]
    assert len(hi) == 1 and hi.dominant_segment.iloc[0] == "Chest" and 0.25 < hi.damping_ratio.iloc[0] < 0.35
    both = modes_table({"published": (paper_model, paper_model.defaults), "wan": (wan_model, wan_model.defaults)})
    assert set(both.body) == {"published", "wan"}


def test_root_vectors_are_null_vectors_and_give_the_eigen_derivatives(paper_model):
    """root_vectors (inverse iteration at a computed root) against the first-order eigenvectors:
    the same direction up to a phase, (lambda^2 M + lambda C + K) phi ~ 0, and the same
    d lambda / d theta for every root."""
    from seatvib.frf import Eigen, eigen, root_vectors

    rng = np.random.default_rng(4)
    th = paper_model.defaults * rng.uniform(0.5, 2, size=(4, 20))
    e = eigen(paper_model, th)
    N, R, n = e.shape.shape
    lam = e.lam.ravel()
    rep = np.repeat(np.arange(N), R)
    M, C, K = e.M[rep], e.C[rep], e.K[rep]
    phi = root_vectors(M, C, K, lam)
    np.testing.assert_allclose(np.linalg.norm(phi, axis=1), 1.0, rtol=1e-12)
    Q = lam[:, None, None] ** 2 * M + lam[:, None, None] * C + K
    resid = np.linalg.norm((Q @ phi[..., None])[..., 0], axis=1) / np.linalg.norm(Q, axis=(1, 2))
    assert resid.max() < 1e-10
    # the same direction as the first-order eigenvectors: |<phi_eig, phi>| = 1 (unit vectors)
    overlap = np.abs(np.einsum("ki,ki->k", np.conj(e.shape.reshape(-1, n)), phi))
    np.testing.assert_allclose(overlap, 1.0, atol=1e-9)
    d_eig = e.d_lambda(paper_model)
    d_inv = Eigen(e.lam, phi.reshape(N, R, n), e.M, e.C, e.K).d_lambda(paper_model)
    np.testing.assert_allclose(d_inv, d_eig, rtol=1e-8, atol=1e-10 * np.abs(d_eig).max())
