"""The simulation core (wrenchplan/sim): the integrator against closed-form recursions, the
spring-damper's energy, the loop's hooks, and the contact kinds reaching the simulation only
through ``ContactModel.simulated`` (a toy kind is simulated or refused by the kind itself)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
import pinocchio as pin
import pytest
import yaml

from wrenchplan.api import load_task
from wrenchplan.contacts import KINDS, BilateralContact, FrictionContact
from wrenchplan.io.task_file import task_from_mapping
from wrenchplan.io.verify_output import support_model, verify_summary
from wrenchplan.sim.integrator import implicit_increment, implicit_velocity, integrate, semi_implicit_velocity
from wrenchplan.sim.robot import Dynamics, FrameWrench
from wrenchplan.sim.springs import ContactParams, CoulombSpring, PoseSpring, SimulationUnsupported
from wrenchplan.state import State
from wrenchplan.verification.plan import VerifyPlan
from wrenchplan.verification.run import SimulationOptions, build_contacts, verify_plan

from conftest import ROBOTS, TINY_STATE, TINY_TASK
from toy_contact import NormalBand  # no simulated model: the base class refuses

MASS = 2.0


def slider(mass: float = MASS):
    """1-DoF body sliding along world x (prismatic joint, no gravity along it), frame ``tip`` at the joint."""
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x")
    model.appendBodyToJoint(jid, pin.Inertia(mass, np.zeros(3), 1e-3 * np.eye(3)), pin.SE3.Identity())
    fid = model.addFrame(pin.Frame("tip", jid, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return Dynamics(model), fid


def test_semi_implicit_euler_on_aba_is_the_closed_form_recursion_and_keeps_its_invariant():
    """Spring-mass ``m x'' = -k x`` on ABA through :func:`integrate`: ``v+ = v - dt k/m x``,
    ``x+ = x + dt v+`` step by step, and the symplectic map's exact invariant
    ``v^2 + w^2 x^2 - dt w^2 x v`` stays constant while the energy oscillates by O(dt)."""
    dyn, _ = slider()
    k, dt, steps = 50.0, 0.01, 2000
    w2 = k / MASS
    seen = []
    integrate(np.array([0.1]), np.array([0.3]), dt, steps, lambda i, t, q, v: -k * q,
              lambda q, v, tau: semi_implicit_velocity(v, dyn.aba(q, v, tau), dt),
              sample=lambda i, t, q, v: seen.append((t, q[0], v[0])), final_sample=True)
    x, v = 0.1, 0.3
    ref = [(0.0, x, v)]
    for i in range(steps):
        v = v - dt * w2 * x
        x = x + dt * v
        ref.append(((i + 1) * dt, x, v))
    np.testing.assert_allclose(np.array(seen), np.array(ref), rtol=1e-12, atol=1e-14)
    X, V = np.array(seen)[:, 1], np.array(seen)[:, 2]
    invariant = V ** 2 + w2 * X ** 2 - dt * w2 * X * V
    energy = V ** 2 + w2 * X ** 2
    assert np.ptp(invariant) < 1e-12 * invariant[0]
    assert 1e-3 * energy[0] < np.ptp(energy) < 0.2 * energy[0]     # O(dt w): about 5 % here


def test_spring_damper_on_the_frame_dissipates_at_the_rate_b_over_m():
    """A :class:`PoseSpring` (``f = k (p - a) + b v`` on the environment) applied through ``fext``
    by :class:`FrameWrench`: the body oscillates about the anchor at ``sqrt(k/m)`` and its energy
    ``1/2 m v^2 + 1/2 k (x - a)^2`` decays as ``exp(-b t / m)`` (light damping), never growing
    over a period."""
    dyn, fid = slider()
    k, b, dt, steps = 400.0, 0.4, 1e-3, 4000
    spring = PoseSpring(ContactParams(k, b), np.array([0.05, 0.0, 0.0]))
    attach = FrameWrench(dyn.model, fid)
    fext = dyn.external_forces()
    E = []

    def load(i, t, q, v):
        dyn.kinematics(q, v)
        f = spring.wrench(dyn.frame_placement(fid), dyn.frame_velocity(fid).vector)
        fext[attach.joint].vector = attach.wrench(dyn.data, f)
        return np.zeros(1)

    def sample(i, t, q, v):
        E.append(0.5 * MASS * v[0] ** 2 + 0.5 * k * (q[0] - 0.05) ** 2)

    integrate(np.zeros(1), np.zeros(1), dt, steps, load, lambda q, v, tau: semi_implicit_velocity(
        v, dyn.aba(q, v, tau, fext), dt), sample)
    E = np.array(E)
    period = int(round(2 * np.pi * np.sqrt(MASS / k) / dt))
    t_end = (len(E) - 1) * dt
    assert E[-1] / E[0] == pytest.approx(np.exp(-b * t_end / MASS), rel=0.03)
    peaks = E[::period]
    assert np.all(np.diff(peaks) < 0.0)


def test_both_implicit_forms_are_the_linear_closed_form_and_stable_where_explicit_is_not():
    """1-DoF ``m x'' = -k x - b x'`` at ``dt sqrt(k/m) = 10``: the velocity form
    ``(m + dt b + dt^2 k) v+ = m v - dt k x`` and the increment form ``dv = dt (-k x - b v) /
    (m + dt b + dt^2 k)`` match their scalar formulas and decay; symplectic Euler blows up."""
    m, k, b, dt = 1.0, 1e4, 20.0, 0.1
    M, K, B = np.array([[m]]), np.array([[k]]), np.array([[b]])
    stiff = dt * B + dt * dt * K
    x, v = np.array([0.01]), np.array([0.0])
    xi, vi = x.copy(), v.copy()
    for _ in range(50):
        v_new = implicit_velocity(M, stiff, v, -K @ x, dt)
        assert v_new[0] == pytest.approx((m * v[0] - dt * k * x[0]) / (m + dt * b + dt * dt * k), rel=1e-13)
        v, x = v_new, x + dt * v_new
        vi_new = implicit_increment(M, B, K, vi, -K @ xi - B @ vi, dt)
        expect = vi[0] + dt * (-k * xi[0] - b * vi[0]) / (m + dt * b + dt * dt * k)
        assert vi_new[0] == pytest.approx(expect, rel=1e-13, abs=1e-15)
        vi, xi = vi_new, xi + dt * vi_new
    assert abs(x[0]) < 0.01 and abs(xi[0]) < 0.01
    xe, ve = 0.01, 0.0
    for _ in range(50):
        ve = semi_implicit_velocity(ve, -k / m * xe, dt)
        xe = xe + dt * ve
    assert abs(xe) > 1e3


def test_integrate_calls_its_hooks_in_order_and_stops_when_sampling_says_so():
    calls = []
    load = lambda k, t, q, v: calls.append(("load", k)) or k
    vel = lambda q, v, inp: calls.append(("velocity", inp)) or v + 1.0
    after = lambda k, t, q, v: calls.append(("after", k, q[0], v[0]))
    n = integrate(np.zeros(1), np.zeros(1), 0.5, 4, load, vel, lambda k, t, q, v: calls.append(("sample", k, t)),
                  record_every=2, final_sample=True, after=after)
    assert n == 4
    assert [c for c in calls if c[0] == "sample"] == [("sample", 0, 0.0), ("sample", 2, 1.0), ("sample", 4, 2.0)]
    assert [c[1] for c in calls if c[0] == "load"] == [0, 1, 2, 3, 4]          # the final state is loaded too
    # v+ = v + 1, q+ = q + dt v+: after step k, v = k + 1 and q = 0.5 (1 + ... + (k + 1))
    assert [c[2:] for c in calls if c[0] == "after"] == [(0.5, 1.0), (1.5, 2.0), (3.0, 3.0), (5.0, 4.0)]
    assert calls[:4] == [("load", 0), ("sample", 0, 0.0), ("velocity", 0), ("after", 0, 0.5, 1.0)]
    stopped = []
    n = integrate(np.zeros(1), np.zeros(1), 0.5, 10, load, lambda q, v, inp: stopped.append(inp) or v,
                  lambda k, t, q, v: k < 3)
    assert n == 3 and stopped == [0, 1, 2]


# ------------------------------------------------------------------ contact kinds -> simulation
@dataclass(frozen=True)
class GluedBand(NormalBand):
    """The same set, held in the simulation by a bilateral spring (the kind says so)."""

    type: ClassVar[str] = "glued_band"

    def simulated(self, params, p0, R0, f0):
        return PoseSpring.preloaded(params, p0, f0, R0)

    def simulated_description(self):
        return "glued band: bilateral 3D spring-damper"


SHORT = SimulationOptions(ramp=0.1, hold=0.05, drilling=False)


def toy_plan(monkeypatch, tmp_path, cls):
    monkeypatch.setitem(KINDS, cls.type, cls)
    doc = yaml.safe_load(TINY_TASK.read_text())
    doc["robot"] = str(ROBOTS / "tiny.yaml")
    doc["contact"] = {"type": cls.type, "lo": 5.0, "hi": 40.0}
    task = task_from_mapping(doc, tmp_path / "t.yaml")
    assert type(task.contact) is cls
    _, model = load_task(TINY_TASK)
    st = State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))
    return VerifyPlan.of_state(task, model, st)


def test_a_toy_kind_without_a_simulated_model_is_refused_by_the_kind_with_its_reason(monkeypatch, tmp_path):
    plan = toy_plan(monkeypatch, tmp_path, NormalBand)
    with pytest.raises(SimulationUnsupported, match="no model of a 'normal_band' support contact with 3 rows"):
        build_contacts(plan, SHORT)
    res = verify_plan(plan, simulate=True, options=SHORT)
    assert res.simulation is None and "normal_band" in res.simulation_error
    assert res.verdict.dynamic["passed"] is False and res.verdict.dynamic["ran"] is False
    assert verify_summary(res)["simulation"] == {"ran": False, "passed": False, "reason": res.simulation_error}
    assert support_model(plan.task.contact) == "not simulated"


def test_a_toy_kind_with_a_simulated_model_runs_through_the_core(monkeypatch, tmp_path):
    plan = toy_plan(monkeypatch, tmp_path, GluedBand)
    support, _, _ = build_contacts(plan, SHORT)
    assert isinstance(support, PoseSpring) and support.rows == 3
    res = verify_plan(plan, simulate=True, options=SHORT)
    assert res.simulation_error is None and res.simulation is not None
    run = res.simulation.run
    assert not run.diverged and len(run.t) > 10
    # the support spring carries the plan's f_c* at the start (pre-loaded at rest)
    np.testing.assert_allclose(run.f_c[0], plan.state.f_c, atol=1e-9)
    summary = verify_summary(res)["simulation"]
    assert summary["settings"]["support"]["model"] == "glued band: bilateral 3D spring-damper"


@pytest.mark.parametrize("rows", [3, 6])
def test_shipped_kinds_give_their_springs_preloaded_at_the_nominal_pose(rows):
    """Bilateral: a :class:`PoseSpring` of its rows; friction: a :class:`CoulombSpring` with its
    ``mu`` and normal; both produce ``f0`` at ``(p0, R0)`` at rest; descriptions as before."""
    p0, R0 = np.array([0.3, -0.1, 0.5]), pin.exp3(np.array([0.1, -0.2, 0.3]))
    f0 = np.array([-8.0, 2.0, 1.0, 0.3, -0.2, 0.1])[:rows]
    cp = ContactParams()
    box = BilateralContact(rows, np.array([-1.0, 0.0, 0.0]), alpha=30.0, alpha_moment=3.0)
    s = box.simulated(cp, p0, R0, f0)
    assert isinstance(s, PoseSpring) and s.rows == rows
    np.testing.assert_allclose(s.wrench(pin.SE3(R0, p0), np.zeros(6)), f0, atol=1e-12)
    assert box.simulated_description() == f"bilateral {'6-D pose' if rows == 6 else '3D'} spring-damper"
    if rows == 6:
        return
    cone = FrictionContact(3, np.array([-1.0, 0.0, 0.0]), mu=0.4)
    c = cone.simulated(cp, p0, R0, f0)
    assert isinstance(c, CoulombSpring) and c.mu == 0.4
    np.testing.assert_allclose(c.force(p0, np.zeros(3)), f0, atol=1e-12)
    assert support_model(cone) == "unilateral normal spring-damper + tangential stick anchor, Coulomb mu = 0.4"
    assert cone.tangential_bound_label() == "mu f_n"


def test_friction_and_bilateral_plans_get_the_same_springs_as_their_kinds(monkeypatch, tmp_path):
    task, model = load_task(TINY_TASK)
    st = State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))
    for contact, cls in ((task.contact, PoseSpring),
                         (FrictionContact(3, task.contact.normal, mu=0.8), CoulombSpring)):
        plan = VerifyPlan.of_state(replace(task, contact=contact), model, st)
        support, wall, _ = build_contacts(plan, SHORT)
        assert type(support) is cls and type(wall) is PoseSpring


def test_friction_plan_simulates_on_its_coulomb_spring_and_the_figure_draws_mu_f_n():
    """A friction support on the tiny plan: the run carries the friction ratio of its
    :class:`CoulombSpring` and the contact figure draws the kind's bound ``mu f_n``."""
    from wrenchplan.report.figures_verify import verify_figures

    task, model = load_task(TINY_TASK)
    st = State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))
    cone = FrictionContact(3, task.contact.normal, mu=0.8)
    plan = VerifyPlan.of_state(replace(task, contact=cone), model, st)
    res = verify_plan(plan, simulate=True, options=SHORT)
    run = res.simulation.run
    fn, ft = cone.normal_tangential(run.f_c)
    np.testing.assert_allclose(run.friction_ratio, ft / (0.8 * fn), rtol=1e-12)
    ax = verify_figures(res)["contact.png"].axes[0]
    bound = [ln for ln in ax.get_lines() if ln.get_label() == "mu f_n"]
    assert len(bound) == 1 and np.allclose(bound[0].get_ydata(), 0.8 * fn)
