"""Direct-collocation tracking on the project's own elbow dynamics (emgsim.biomech.tracking)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import SimulationOptions, _build, implicit_ode, simulate
from emgsim.biomech.tracking import (
    ReplayError,
    TrackingError,
    TrackingOptions,
    TrackingWeights,
    check_replay,
    replay,
    rest_equilibrium,
    solve_tracking,
)

H_S = 0.005
REST = {"BIClong": 0.01, "BRA": 0.01, "BRD": 0.01, "TRIlong": 0.045}
#: The tracker's excitation floor: the model's min_excitation (config/model.yaml), below which the engine that
#: replays the solution would raise the excitation anyway.
FLOOR = 0.01


@pytest.fixture(scope="module")
def model(repo):
    return load_model(repo / "config" / "model.yaml")


@pytest.fixture(scope="module")
def rest(model):
    return rest_equilibrium(model, REST)


@pytest.fixture(scope="module")
def known(model, rest):
    """A forward simulation of known smooth excitations (a flexor burst) from the rest equilibrium."""
    t = np.arange(0, 0.6 + 1e-9, H_S)
    bump = np.sin(np.pi * t / 0.6) ** 2
    exc = {m: REST[m] + (0.08 * bump if m != "TRIlong" else 0.0 * t) for m in model.muscles}
    df = simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=rest.angle_deg,
        options=SimulationOptions.from_model(model),
    )
    return t, exc, df


@pytest.fixture(scope="module")
def tracked(model, rest, known):
    t, _, df = known
    options = TrackingOptions(weights=TrackingWeights(1.0, 1.0, 0.01), end_at_rest=False, label="known")
    return solve_tracking(
        model,
        time_s=t,
        target_angle_deg=df["angle_deg"].to_numpy(),
        rest=rest,
        excitation_floor=dict.fromkeys(model.muscles, FLOOR),
        options=options,
    )


@pytest.mark.parametrize("tendon", ["compliant", "rigid"])
def test_implicit_ode_equals_the_simulator_rhs_at_the_fibre_velocity_root(model, tendon) -> None:
    explicit = _build(model, SimulationOptions.from_model(model, tendon=tendon)).ode
    implicit = implicit_ode(model, tendon=tendon)
    rng = np.random.default_rng(3)
    v = ca.SX.sym("v", len(model.muscles))
    for _ in range(5):
        parts = [[rng.uniform(0.1, 2.0), rng.uniform(-3, 3)], rng.uniform(0.05, 0.9, 4)]
        if tendon == "compliant":
            parts.append(rng.uniform(0.02, 0.6, 4))
        x = np.concatenate(parts)
        u = rng.uniform(0, 1, 4)
        xdot, residual = implicit(x, u, v)
        root = ca.rootfinder("root", "newton", {"x": v, "g": residual}, {"abstol": 1e-13})(np.zeros(4), [])
        np.testing.assert_allclose(
            np.asarray(implicit(x, u, root)[0]).ravel(),
            np.asarray(explicit(x, u)).ravel(),
            rtol=1e-9,
            atol=1e-9,
        )


def test_rest_equilibrium_is_static(model, rest) -> None:
    xdot, _ = implicit_ode(model)(rest.state, rest.excitation, np.zeros(4))
    assert np.max(np.abs(np.asarray(xdot))) < 1e-8
    t = np.arange(0, 1.0 + 1e-9, H_S)
    df = simulate(
        model,
        time_s=t,
        excitation={m: np.full(t.size, REST[m]) for m in model.muscles},
        initial_angle_deg=rest.angle_deg,
        options=SimulationOptions.from_model(model),
    )
    assert np.max(np.abs(df["angle_deg"] - rest.angle_deg)) < 1e-6
    assert 3.0 < rest.angle_deg < 15.0  # a few degrees, as the twin config intends


def test_tracking_recovers_a_known_forward_simulation(model, known, tracked) -> None:
    _, exc, df = known
    target = df["angle_deg"].to_numpy()
    assert target.max() - target[0] > 10.0  # the known excitations move the arm
    assert tracked.return_status == "Solve_Succeeded"
    assert tracked.tracking_rms_deg < 0.05
    np.testing.assert_allclose(tracked.angle_deg, target, atol=0.2)
    replayed = replay(model, tracked, sim_options=SimulationOptions.from_model(model))
    assert (
        check_replay(tracked.angle_deg, replayed["angle_deg"].to_numpy(), tolerance_deg=0.01, label="k")
        < 0.01
    )
    # the excitations stay within their bounds and start at rest (static equilibrium)
    assert tracked.excitation.min() >= FLOOR - 1e-7 and tracked.excitation.max() <= 1.0
    np.testing.assert_allclose(tracked.excitation[:, 0], [REST[m] for m in model.muscles])


def test_replay_check_fires_on_a_corrupted_solution(model, tracked) -> None:
    corrupted = tracked.excitation_dict()
    corrupted["BIClong"] = np.clip(corrupted["BIClong"] + 0.02 * (tracked.time_s > 0.3), 0.0, 1.0)
    df = simulate(
        model,
        time_s=tracked.time_s,
        excitation=corrupted,
        initial_angle_deg=tracked.start_angle_deg,
        options=SimulationOptions.from_model(model),
    )
    with pytest.raises(ReplayError, match="corrupted.*deg RMS"):
        check_replay(tracked.angle_deg, df["angle_deg"].to_numpy(), tolerance_deg=0.01, label="corrupted")
    with pytest.raises(ReplayError):
        check_replay(
            tracked.angle_deg, np.full_like(tracked.angle_deg, np.nan), tolerance_deg=0.01, label="x"
        )


def test_non_convergence_is_a_clear_error(model, rest, known) -> None:
    t, _, df = known
    options = TrackingOptions(
        weights=TrackingWeights(1.0, 1.0, 0.01), end_at_rest=False, ipopt_max_iter=2, label="P99 cycle 7"
    )
    with pytest.raises(TrackingError, match="P99 cycle 7: IPOPT did not converge .*Maximum_Iterations"):
        solve_tracking(
            model,
            time_s=t[:41],
            target_angle_deg=df["angle_deg"].to_numpy()[:41],
            rest=rest,
            excitation_floor={},
            options=options,
        )


def test_invalid_inputs_are_named(model, rest) -> None:
    options = TrackingOptions(weights=TrackingWeights(1.0, 1.0, 0.01), label="bad grid")
    with pytest.raises(TrackingError, match="bad grid: time_s must be uniform"):
        solve_tracking(
            model,
            time_s=np.array([0.0, 0.005, 0.02, 0.025]),
            target_angle_deg=np.zeros(4),
            rest=rest,
            excitation_floor={},
            options=options,
        )
    with pytest.raises(ValueError, match="angle_per_deg2_s"):
        TrackingWeights(0.0, 1.0, 1.0)
    with pytest.raises(TrackingError, match="no stable rest angle"):
        rest_equilibrium(model, dict.fromkeys(model.muscles, 0.0), search_deg=(40.0, 60.0))


def test_legendre_collocation_also_replays(model, rest, known) -> None:
    t, _, df = known
    n = 61  # 0.3 s
    options = TrackingOptions(
        weights=TrackingWeights(1.0, 1.0, 0.01), scheme="legendre", end_at_rest=False, label="legendre"
    )
    sol = solve_tracking(
        model,
        time_s=t[:n],
        target_angle_deg=df["angle_deg"].to_numpy()[:n],
        rest=rest,
        excitation_floor=dict.fromkeys(model.muscles, FLOOR),
        options=options,
    )
    replayed = replay(model, sol, sim_options=SimulationOptions.from_model(model))
    assert sol.tracking_rms_deg < 0.05
    assert check_replay(sol.angle_deg, replayed["angle_deg"].to_numpy(), tolerance_deg=0.01, label="L") < 0.01
