"""vehicle: contracts the physics tests of test_vehicle*.py leave open -- the parameter checks and their
messages, the vehicle file's sources, the free functions passing every argument on (seat suspension,
output rate, simulation options, default coherence), the right-sided road rate and the bookkeeping
of results without a seat suspension.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from seatvib import vehicle as V

ROOT = Path(__file__).resolve().parents[1]
SANDERO = ROOT / "resources" / "vehicles" / "sandero.yaml"
SUSP = V.SeatSuspension(stiffness_n_m=7000.0, damping_n_s_m=450.0, frame_mass_kg=8.0, stroke_m=0.1)


@pytest.fixture(scope="module")
def vp() -> V.VehicleParams:
    return V.load_vehicle(SANDERO)


# ----------------------------------------------------------------- parameter checks
def test_sources_are_read_from_the_file(vp):
    doc = yaml.safe_load(SANDERO.read_text(encoding="utf-8"))["parameters"]
    assert dict(vp.sources) == {k: str(v["source"]).strip() for k, v in doc.items()}


def test_kerb_mass_must_exceed_unsprung_and_seat_masses(vp):
    carried = 2 * vp.unsprung_mass_front_kg + 2 * vp.unsprung_mass_rear_kg + vp.seat_mass_kg
    with pytest.raises(ValueError) as e:
        dataclasses.replace(vp, kerb_mass_kg=carried)            # sprung mass exactly 0
    assert str(e.value) == (f"VehicleParams({vp.name}): 'kerb_mass_kg' ({carried} kg) must exceed the unsprung "
                            f"and seat masses ({carried} kg)")
    with pytest.raises(ValueError, match=r"must exceed the unsprung and seat masses \(" + f"{carried}" + r" kg\)"):
        dataclasses.replace(vp, kerb_mass_kg=carried - 1.0)


def test_seat_side_message(vp):
    with pytest.raises(ValueError, match=r"^VehicleParams\(.*\): 'seat_side' must be 'left' or 'right', got 'middle'$"):
        dataclasses.replace(vp, seat_side="middle")


@pytest.mark.parametrize("stiff", [(0.0, 2e5), (-1.0, 2e5), (3e5, 2e5)])
def test_stop_stiffnesses_must_be_positive_and_non_decreasing(vp, stiff):
    with pytest.raises(ValueError, match=r"'bumpstop_stiffness_n_m' must be positive and non-decreasing "
                                         r"\(progressive tangent stiffnesses, N/m\)"):
        dataclasses.replace(vp, bumpstop_stiffness_n_m=stiff, bumpstop_breakpoints_m=(0.0, 0.01))


def test_curve_of_non_numbers_message(vp):
    with pytest.raises(ValueError, match=r"^VehicleParams\(.*\): 'bumpstop_stiffness_n_m' must be a list of numbers, "
                                         r"got \['a', 'b'\]$"):
        dataclasses.replace(vp, bumpstop_stiffness_n_m=["a", "b"], bumpstop_breakpoints_m=(0.0, 0.01))


def test_linear_occupant_shape_message():
    with pytest.raises(ValueError, match=r"^LinearOccupant: 'M' must be a square \(n, n\) matrix matching M; "
                                         r"got shape \(2, 3\)$"):
        V.LinearOccupant(np.ones((2, 3)), np.eye(2), np.eye(2), np.ones(2), np.ones(2))


def test_seat_suspension_mapping_message():
    with pytest.raises(ValueError, match=r"^vehicle\.seat_suspension: expected a mapping with stiffness_n_m, "
                                         r"damping_n_s_m, frame_mass_kg, stroke_m; got \[1, 2\]$"):
        V.SeatSuspension.from_mapping([1, 2], where="vehicle.seat_suspension")


def test_frequencies_must_be_non_negative(vp):
    with pytest.raises(ValueError, match=r"^freq_hz: expected a 1-D array of finite frequencies >= 0 Hz$"):
        V.linear_frf(vp, [-1.0, 2.0])
    assert V.linear_frf(vp, [0.0, 2.0]).shape == (2, 4)


def test_unknown_control_output_lists_the_known_ones(vp):
    pytest.importorskip("control")
    lin = V.linearize(vp)
    with pytest.raises(ValueError) as e:
        lin.to_control(["nope"])
    assert str(e.value) == f"outputs: unknown output(s) ['nope']; expected some of {list(lin.output_names)}"


# ----------------------------------------------------------------- free functions pass everything on
def test_free_functions_use_the_seat_suspension(vp):
    system = V.VehicleSystem(vp, None, SUSP)
    f = np.array([0.5, 2.0, 8.0])
    np.testing.assert_array_equal(V.linear_frf(vp, f, seat_suspension=SUSP), system.frequency_response(f))
    st = V.static_equilibrium(vp, seat_suspension=SUSP)
    np.testing.assert_array_equal(st.q_m, system.static.q_m)
    assert st.seat_suspension_sag_m == system.static.seat_suspension_sag_m > 0   # NaN without a suspension
    assert np.isnan(V.static_equilibrium(vp).seat_suspension_sag_m)


def test_seat_psd_default_coherence_is_identical_tracks(vp):
    f = np.array([1.0, 3.0])
    g = lambda f: 1e-4 / (1.0 + f**2)  # noqa: E731
    s = V.seat_psd_linear(vp, f, 15.0, g)
    assert s.dtype == np.float64 and s.shape == (2,)
    np.testing.assert_array_equal(s, V.seat_psd_linear(vp, f, 15.0, g, coherence="identical"))


def test_coherence_outside_minus_one_one_is_refused(vp):
    with pytest.raises(ValueError, match=r"^coherence: the normalised cross-spectrum must lie in \[-1, 1\]$"):
        V.seat_psd_linear(vp, [1.0, 2.0], 15.0, lambda f: np.ones_like(f) * 1e-4, coherence=lambda f: 1.5 + 0 * f)


def _road(length=40.0, dx=0.05, seed=2):
    rng = np.random.default_rng(seed)
    x = np.arange(0.0, length + dx / 2, dx)
    k = 2 * np.pi * np.arange(1, 30) / length
    zl = sum(2e-3 / j * np.sin(kj * x + rng.uniform(0, 6.3)) for j, kj in enumerate(k, 1))
    zr = sum(2e-3 / j * np.sin(kj * x + rng.uniform(0, 6.3)) for j, kj in enumerate(k, 1))
    return x, zl, zr


def test_simulate_passes_the_seat_suspension_and_simulate_many_its_rate_and_options(vp):
    x, zl, zr = _road()
    a = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, seat_suspension=SUSP, outputs=["seat_acc_m_s2"])
    b = V.VehicleSystem(vp, None, SUSP).simulate((x, zl, zr), 10.0, 1.0, 100.0, outputs=["seat_acc_m_s2"])
    np.testing.assert_array_equal(a["seat_acc_m_s2"], b["seat_acc_m_s2"])
    many = V.simulate_many(vp, [(x, zl, zr)], 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"])
    assert many[0].fs_out_hz == 100.0 and list(many[0].signals) == ["seat_acc_m_s2"]
    assert many[0].t_s.size == 101


def test_travel_without_a_seat_suspension_is_nan_and_within_stroke(vp):
    x, zl, zr = _road()
    r = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"])
    t = r.seat_suspension_travel()
    assert set(t) == {"suspension_travel_rms_m", "suspension_travel_peak_m", "within_stroke"}
    assert np.isnan(t["suspension_travel_rms_m"]) and np.isnan(t["suspension_travel_peak_m"])
    assert t["within_stroke"] is True


def test_repr_names_the_occupant_and_the_suspension(vp):
    assert repr(V.VehicleSystem(vp)) == f"<VehicleSystem {vp.name!r}: {V.VehicleSystem(vp).nd} DoF, empty seat>"
    s = V.VehicleSystem(vp, V.RigidOccupant(70.0), SUSP)
    assert repr(s) == f"<VehicleSystem {vp.name!r}: {s.nd} DoF, RigidOccupant, seat suspension>"


# ----------------------------------------------------------------- road input
def test_road_rates_are_the_right_sided_slopes():
    """Piecewise-linear tracks: at a sample point the rate is v times the slope of the segment ahead."""
    x = np.arange(6.0)
    zl = np.array([0.0, 1.0, 3.0, 6.0, 10.0, 15.0]) * 1e-3      # slopes 1, 2, 3, 4, 5 mm/m
    zr = -zl
    road = V._Road(x, zl, zr, 2.0, 1.0, 1.0)                     # v = 2 m/s, wheelbase 1 m
    r = road.rates([0.0, 0.25])
    # t = 0: rear at x = 0 (segment 0), front at x = 1 (a sample point: segment 1)
    np.testing.assert_allclose(r[0], 2.0 * np.array([2e-3, -2e-3, 1e-3, -1e-3]))
    # t = 0.25 s: rear at 0.5 (segment 0), front at 1.5 (segment 1)
    np.testing.assert_allclose(r[1], 2.0 * np.array([2e-3, -2e-3, 1e-3, -1e-3]))
    r = road.rates([0.5])                                        # rear at x = 1, front at x = 2
    np.testing.assert_allclose(r[0], 2.0 * np.array([3e-3, -3e-3, 2e-3, -2e-3]))


# ----------------------------------------------------------------- second pass
def test_speed_duration_and_step_messages(vp):
    x, zl, zr = _road()
    with pytest.raises(ValueError, match=r"^speed_m_s: expected a positive speed in m/s, got -1$"):
        V.track_frf(vp, [1.0], -1)
    with pytest.raises(ValueError, match=r"^duration_s: expected a positive duration in s, got -1$"):
        V._Road(x, zl, zr, 10.0, -1, 2.5)
    with pytest.raises(ValueError, match=r"^z_right_m: has non-finite values$"):
        V._Road(x, zl, np.where(x > 3, np.nan, zr), 10.0, 1.0, 2.5)
    with pytest.raises(ValueError, match=r"^dt_s: the output interval 1/fs_out_hz = 0.01 s must be an integer "
                                         r"multiple of dt_s = 0.003 s$"):
        V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, dt_s=0.003, outputs=["seat_acc_m_s2"])
    with pytest.raises(ValueError, match=r"^roads: expected at least one road$"):
        V.simulate_many(vp, [], 10.0, 1.0)
    with pytest.raises(ValueError, match=r"^road: expected a mapping with 'x_m', 'z_left_m', 'z_right_m' "
                                         r"\(e.g. a road .npz\) or a tuple \(x_m, z_left_m, z_right_m\)$"):
        V.VehicleSystem(vp).simulate({"x": x}, 10.0, 1.0)


def test_a_road_exactly_long_enough_is_accepted():
    """The road must span wheelbase + v T: a road of exactly that span is enough."""
    need = 2.5 + 10.0 * 1.0
    x = np.linspace(0.0, need, 11)
    road = V._Road(x, np.zeros(11), np.zeros(11), 10.0, 1.0, 2.5)
    assert road.x[-1] - road.x[0] == need
    with pytest.raises(ValueError, match="road too short"):
        V._Road(x[:-1], np.zeros(10), np.zeros(10), 10.0, 1.0, 2.5)


def test_internal_step_respects_the_explicit_stability_rule(vp):
    """Default dt: at most DT_MAX_S and OMEGA_DT_MAX / omega_explicit (a stiffer tyre needs a shorter step)."""
    stiff = dataclasses.replace(vp, tyre_stiffness_n_m=10 * vp.tyre_stiffness_n_m)
    system = V.VehicleSystem(stiff)
    assert V.OMEGA_DT_MAX / system.omega_explicit < V.DT_MAX_S
    x, zl, zr = _road()
    r = system.simulate((x, zl, zr), 10.0, 0.5, 200.0, outputs=["seat_acc_m_s2"])
    assert r.dt_s <= V.OMEGA_DT_MAX / system.omega_explicit
    assert r.dt_s > 0.5 * V.OMEGA_DT_MAX / system.omega_explicit     # the longest step that fits, not shorter


def test_floor_velocity_output_is_the_derivative_of_the_floor_displacement(vp):
    f = np.array([0.7, 3.0, 11.0])
    system = V.VehicleSystem(vp)
    v = system.frequency_response(f, "floor_vel_m_s")
    d = system.frequency_response(f, "floor_disp_m")
    np.testing.assert_allclose(v, 2j * np.pi * f[:, None] * d, rtol=1e-9, atol=1e-14)


def test_compiled_kernels_are_built_on_first_use(vp, monkeypatch):
    """With no kernel compiled yet in the process, the numba engine builds both and matches numpy."""
    pytest.importorskip("numba")
    monkeypatch.setattr(V, "_KERNEL", None)
    monkeypatch.setattr(V, "_FIR", None)
    x, zl, zr = _road()
    a = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"], engine="numba")
    assert V._KERNEL is not None and V._FIR is not None
    b = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"], engine="numpy")
    np.testing.assert_allclose(a["seat_acc_m_s2"], b["seat_acc_m_s2"], rtol=1e-7, atol=1e-9)


# ----------------------------------------------------------------- third pass (seeded sample, seed 2)
def test_breakpoints_must_be_strictly_increasing(vp):
    with pytest.raises(ValueError, match=r"'bumpstop_breakpoints_m' must start at 0 and be strictly increasing"):
        dataclasses.replace(vp, bumpstop_breakpoints_m=(0.0, 0.01, 0.01), bumpstop_stiffness_n_m=(1e5, 2e5, 3e5))


def test_cg_at_the_front_axle_and_seat_on_the_track_line_are_refused(vp):
    L = vp.wheelbase_m
    with pytest.raises(ValueError) as e:
        dataclasses.replace(vp, cg_to_front_axle_m=L)               # exactly the wheelbase: refused
    assert str(e.value) == (f"VehicleParams({vp.name}): 'cg_to_front_axle_m' ({L} m) must be smaller than "
                            f"'wheelbase_m' ({L} m)")
    half = 0.5 * min(vp.track_front_m, vp.track_rear_m)
    with pytest.raises(ValueError) as e:
        dataclasses.replace(vp, seat_lateral_offset_m=half)
    assert str(e.value) == (f"VehicleParams({vp.name}): 'seat_lateral_offset_m' ({half} m) must lie inside "
                            "the half track")


def test_occupant_messages():
    with pytest.raises(ValueError) as e:
        V.LinearOccupant(np.eye(2), np.eye(2), np.eye(2), np.zeros(2), np.ones(2))
    assert str(e.value) == "LinearOccupant: 'b_k' must connect at least one DoF to the seat"
    with pytest.raises(ValueError) as e:
        V.RigidOccupant(-70.0)
    assert str(e.value) == "RigidOccupant: 'mass_kg': expected a positive finite number in kg, got -70.0"


def test_seat_suspension_value_message_names_the_unit():
    cfg = {"stiffness_n_m": 7000.0, "damping_n_s_m": 450.0, "frame_mass_kg": 8.0, "stroke_m": -0.1}
    with pytest.raises(ValueError) as e:
        V.SeatSuspension.from_mapping(cfg, where="vehicle.seat_suspension")
    assert str(e.value) == "vehicle.seat_suspension.stroke_m: expected a positive finite number in m, got -0.1"


def test_load_vehicle_name_and_missing_parameters(tmp_path):
    doc = yaml.safe_load(SANDERO.read_text(encoding="utf-8"))
    assert V.load_vehicle(SANDERO).name == doc["name"]
    del doc["name"]
    p = tmp_path / "nameless_car.yaml"
    p.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert V.load_vehicle(p).name == "nameless_car"                 # no name: the file's stem
    q = tmp_path / "no_params.yaml"
    q.write_text("name: car\n", encoding="utf-8")                    # a mapping without 'parameters'
    with pytest.raises(ValueError, match=r"expected a mapping with a 'parameters' mapping$"):
        V.load_vehicle(q)


def test_free_functions_pass_the_seat_suspension_on(vp):
    system = V.VehicleSystem(vp, None, SUSP)
    assert V.state_names(vp, seat_suspension=SUSP) == system.state_names
    assert "seat_frame_m" in V.state_names(vp, seat_suspension=SUSP)
    assert V.output_names(vp, seat_suspension=SUSP) == system.output_names
    lin = V.linearize(vp, seat_suspension=SUSP)
    np.testing.assert_array_equal(lin.A, system.linearize().A)
    f = np.array([0.5, 2.0, 8.0])
    np.testing.assert_array_equal(V.track_frf(vp, f, 15.0, seat_suspension=SUSP),
                                  system.frequency_response(f, speed_m_s=15.0))
    g = lambda f: 1e-4 / (1.0 + f**2)  # noqa: E731
    np.testing.assert_array_equal(V.seat_psd_linear(vp, f, 15.0, g, output="floor_acc_m_s2"),
                                  V.VehicleSystem(vp).seat_psd(f, 15.0, g, output="floor_acc_m_s2"))


def test_single_precision_frequencies_are_used_in_double(vp):
    f32 = np.array([0.7, 1.3, 9.1], dtype=np.float32)
    np.testing.assert_allclose(V.linear_frf(vp, f32), V.linear_frf(vp, f32.astype(float)), rtol=1e-13, atol=0)
    g_t = V.temporal_road_psd(lambda n: 1e-5 * n ** -2.0, 13.7)
    np.testing.assert_allclose(g_t(f32), g_t(f32.astype(float)), rtol=1e-13, atol=0)


def test_control_system_carries_the_state_names(vp):
    pytest.importorskip("control")
    lin = V.linearize(vp)
    assert list(lin.to_control().state_labels) == list(lin.state_names)


def test_seat_frame_velocity_is_the_derivative_of_its_displacement(vp):
    f = np.array([0.7, 3.0, 11.0])
    system = V.VehicleSystem(vp, None, SUSP)
    v = system.frequency_response(f, "seat_frame_vel_m_s")
    d = system.frequency_response(f, "seat_frame_disp_m")
    np.testing.assert_allclose(v, 2j * np.pi * f[:, None] * d, rtol=1e-9, atol=1e-14)


def test_static_wheel_load_checks(vp):
    """A wheel with no load is refused, one with a small positive load accepted; a heavy occupant closes
    the jounce clearance."""
    far = dataclasses.replace(vp, seat_behind_cg_m=6.0, jounce_clearance_front_m=1.0, jounce_clearance_rear_m=1.0)
    with pytest.raises(ValueError, match=r"^static equilibrium: a wheel carries no load"):
        V.VehicleSystem(far, V.RigidOccupant(1000.0))
    # wheel loads are linear in the occupant mass: the mass leaving the lightest wheel 0.5 N
    l0 = V.VehicleSystem(far, V.RigidOccupant(100.0)).static.tyre_preload_n
    l1 = V.VehicleSystem(far, V.RigidOccupant(200.0)).static.tyre_preload_n
    i = int(np.argmin(l1 - l0))
    m = 100.0 + (0.5 - l0[i]) / ((l1[i] - l0[i]) / 100.0)
    loads = V.VehicleSystem(far, V.RigidOccupant(m)).static.tyre_preload_n
    assert 0.0 < loads.min() < 1.0
    with pytest.raises(ValueError, match=r"^occupant: the occupant's weight closes the jounce clearance"):
        V.VehicleSystem(vp, V.RigidOccupant(3000.0))


def test_step_and_duration_messages_name_the_unit(vp):
    x, zl, zr = _road()
    with pytest.raises(ValueError, match=r"^dt_s: expected a positive time step in s, got -1$"):
        V.simulate(vp, x, zl, zr, 10.0, 1.0, dt_s=-1, outputs=["seat_acc_m_s2"])
    with pytest.raises(ValueError, match=r"^duration_s: expected a positive duration in s, got -1$"):
        V.simulate(vp, x, zl, zr, 10.0, -1, outputs=["seat_acc_m_s2"])


def test_road_array_messages_name_the_array():
    ok = np.zeros(50)
    x = np.linspace(0.0, 30.0, 50)
    with pytest.raises(ValueError, match=r"^road_x_m: expected a 1-D array with at least 2 samples, got shape \(1,\)$"):
        V._Road([0.0], ok, ok, 10.0, 1.0, 2.5)
    with pytest.raises(ValueError, match=r"^z_left_m: expected a 1-D array with at least 2 samples, got shape \(1,\)$"):
        V._Road(x, [0.0], ok, 10.0, 1.0, 2.5)


def test_missing_signal_message(vp):
    x, zl, zr = _road()
    r = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"])
    with pytest.raises(KeyError) as e:
        r["floor_acc_m_s2"]
    assert e.value.args[0] == ("'floor_acc_m_s2' was not simulated; available: ['seat_acc_m_s2'] "
                               "(ask for it with simulate(..., outputs=[...]))")


def test_solve_ivp_uses_the_given_tolerances(vp):
    """rtol / atol reach solve_ivp: a tight run is much closer to a fine ETD2 run than a loose one."""
    x, zl, zr = _road()
    kw = dict(fs_out_hz=100.0, outputs=["seat_acc_m_s2"], nonlinear=False)
    ref = V.simulate(vp, x, zl, zr, 10.0, 0.5, dt_s=1e-4, **kw)["seat_acc_m_s2"]
    loose = V.simulate(vp, x, zl, zr, 10.0, 0.5, integrator="RK45", rtol=1e-2, atol=1e-3, **kw)["seat_acc_m_s2"]
    tight = V.simulate(vp, x, zl, zr, 10.0, 0.5, integrator="RK45", rtol=1e-8, atol=1e-11, **kw)["seat_acc_m_s2"]
    err = lambda y: np.sqrt(np.mean((y - ref) ** 2)) / np.sqrt(np.mean(ref ** 2))  # noqa: E731
    assert err(tight) < 0.1 * err(loose)
