"""Modes of the full 38-DOF model beside the 15-DOF model's.

The full model is linearised about its settled state on a straight level track at the
scenario's speed, as the discrete map of one co-simulation step, x_{k+1} = A x_k:

    x = [dq (38, MuJoCo tangent space of qpos), qvel (38), tire slip states u_lat (20),
         u_long (20), drive integrator (1)]

How the pieces enter: every force is MuJoCo's (the tire contact with its slip relaxation,
the bushings, the crosswind and the drive are engine plugins inside ``mj_step``; the loop
writes no ``xfrc_applied`` or ``qfrc_applied``), so ``mjd_transitionFD`` differentiates the
whole model's step in (qpos, qvel). Its state leaves out ``mjData.plugin_state``, which
holds the tire slip states u_lat, u_long (the first-order relaxation each tire's contact
plugin advances after the step) and the drive integrator: it holds them at their nominal
values. The slip states enter by the chain rule,

    A = [[A_mj, dx_mj'/dz], [dz'/dx_mj, dz'/dz]],

with A_mj = ``mjd_transitionFD`` at the nominal state, and the columns of the slip and
drive states (dx_mj'/dz: the tire forces they make in the step; dz'/dz) and their rows
(dz'/dx_mj: the slips the step's motion relaxes towards) by central differences of
``CoSimulation.step``. ``method="step"`` instead differences the whole step map at once;
the two agree to finite-difference accuracy (a test holds them together).

Every difference restores the whole state between evaluations: MuJoCo's integration state
(``mj_getState``) and every array and number the loop and its parts keep (slip states,
drive integrator, Newton starts of the track projections, damper and sensor states).

The MR dampers are removed for the linearisation (controller ``uncontrolled``): the
15-DOF model carries no damper (its damper forces are inputs), and a passive MR damper's
friction state behaves, for the infinitesimal motion of a linearisation, as a stiff
pre-sliding spring (LuGre sigma_a z) that finite motions never see.

Modes: continuous eigenvalues s = log(lambda) / dt of the discrete A, one of each
complex pair (Im s >= 0); natural frequency |s| / 2 pi, damping ratio -Re(s) / |s|. Each
eigenvector's displacement part is mapped to the 15 DOFs of the reduced model (car body
and bogies: vertical z, lateral y, yaw, pitch, roll relative to the straight track: the
free joints' world translations and their body-frame rotations turned into world axes);
a mode is kept when at least ``BODY_SHARE`` of its kinetic energy is in those 15 DOFs
(this drops the 20 wheel spins, the 3 longitudinal DOFs, the slip-relaxation and drive
modes and the neutral ones: the translation along the track and the spin angles).

Matching: modal assurance criterion on the mass-weighted 15-DOF shapes,
MAC = |phi_f^H W phi_r|^2 / ((phi_f^H W phi_f) (phi_r^H W phi_r)), W = diag(M) of the
reduced model (kg, kg m^2: the DOFs then weigh by their kinetic energy, whatever their
units), assigned one to one to maximise the total MAC (Hungarian method).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from monorail_sim.full.cosim import BODIES, CoSimulation
from monorail_sim.reduced import DOF_NAMES, MOTIONS, ReducedModel
from monorail_sim.scenario import override

#: Smallest body share (kinetic energy in the 15 DOFs) of a kept full-model mode.
# estimate: with the shipped vehicle the body modes have 0.44-1.0 (the slow real roll
# modes share their energy with the wheels' spin through the running tires' rolling
# radius), the wheel-spin and longitudinal modes at most 0.05
BODY_SHARE = 0.25
#: Smallest mechanical share (energy against the slip states') of a kept mode.
# estimate: body modes 0.84-1.0, slip-relaxation modes at most 0.29 (shipped vehicle)
MECHANICAL_SHARE = 0.5
#: Reduced modes this close in frequency and damping (relative) form one degenerate
#: cluster (the two bogies are alike), matched by the subspace they span.
DEGENERATE = 1e-3
# estimate: central-difference steps of the state [m, rad, m/s, rad/s; slip states m;
# drive integral m s] and of the applied forces [N, N m]: the maps are smooth there (all
# tires in contact), truncation ~ step^2 and round-off ~ 1e-16 / step stay below 1e-8
# of the largest entries
STATE_STEP = 1e-6
FORCE_STEP = 1e-2
# length of the straight the vehicle is linearised on [m] (it stands at station 0)
STRAIGHT_LENGTH = 60.0
# |s| below this is a neutral (rigid or cyclic) direction [1/s]
NEUTRAL = 1e-3
METHODS = ("transition", "step")
_SIG = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass
class Linearization:
    """Discrete linear map of one co-simulation step, x_{k+1} = A x_k.

    Attributes
    ----------
    A : numpy.ndarray
        (n, n) state transition over one physics step.
    B : numpy.ndarray
        (n, nv) response of the next state to a generalized force held over the step
        (``qfrc`` on each DOF, the loop's own forces answering) [per N, N m].
    dt : float
        Physics step [s].
    state_names : tuple of str
        Names of the n states (``dq/<joint>[k]``, ``qvel/<joint>[k]``,
        ``slip/<tire>/lateral``, ``slip/<tire>/longitudinal``, ``drive/integral``).
    to_body : numpy.ndarray
        (15, n) map of a state to the 15 DOFs (``reduced.DOF_NAMES``) [m, rad].
    to_body_rate : numpy.ndarray
        (15, n) map of a state to the 15 DOF rates [m/s, rad/s].
    mass : numpy.ndarray
        (nv, nv) joint-space mass matrix at the state.
    nv : int
        Velocity DOFs (38).
    stiffness : numpy.ndarray
        (nv, nv) symmetric part of the stiffness the step map implies,
        -M dqvel'/dq / dt [N/m, N m/rad] (for the energy shares).
    slip_stiffness : numpy.ndarray
        (40,) relaxation stiffness C / sigma of each slip state [N/m].
    spin : list of tuple
        Per wheel (hinge dof, spin inertia [kg m^2], hinge axis in the bogie's axes,
        bogie's free-joint dof address).
    longitudinal : list of tuple
        Per free body (x dof, subtree mass [kg]).
    """

    A: np.ndarray
    B: np.ndarray
    dt: float
    state_names: tuple
    to_body: np.ndarray
    to_body_rate: np.ndarray
    mass: np.ndarray
    nv: int
    stiffness: np.ndarray
    slip_stiffness: np.ndarray
    spin: list
    longitudinal: list


# ---------------------------------------------------------------------- state handling

def _holders(sim):
    """Objects whose arrays and numbers make up the loop's state besides MjData."""
    return [o for o in (sim, getattr(sim, "dampers", None), getattr(sim, "sensors", None),
                        getattr(sim, "controller", None)) if o is not None]


class _Snapshot:
    """Everything a step reads and writes, restorable in place."""

    def __init__(self, sim):
        m, d = sim.model, sim.data
        self.mj = np.empty(mujoco.mj_stateSize(m, _SIG))
        mujoco.mj_getState(m, d, self.mj, _SIG)
        self.items = []
        for obj in _holders(sim):
            for key, value in vars(obj).items():
                if isinstance(value, np.ndarray):
                    self.items.append((obj, key, value, value.copy()))
                elif isinstance(value, dict):
                    for k, v in value.items():
                        if isinstance(v, np.ndarray):
                            self.items.append((value, k, v, v.copy()))
                elif isinstance(value, (bool, int, float)):
                    self.items.append((obj, key, None, value))
                elif isinstance(value, np.random.Generator):
                    self.items.append((value, "bit_generator", None,
                                       value.bit_generator.state))

    def restore(self, sim) -> None:
        mujoco.mj_setState(sim.model, sim.data, self.mj, _SIG)
        for owner, key, array, saved in self.items:
            if array is not None:
                array[...] = saved
            elif isinstance(owner, np.random.Generator):
                owner.bit_generator.state = saved
            elif isinstance(owner, dict):
                owner[key] = saved
            else:
                setattr(owner, key, saved)


def _slip_state(sim):
    s = sim._slip
    return s["u_lat"], s["u_long"]


def _get(sim) -> np.ndarray:
    """The non-position part of the state: qvel, slip states, drive integral."""
    u_lat, u_long = _slip_state(sim)
    return np.concatenate([sim.data.qvel, u_lat, u_long, sim.drive_state[:1]])


def _perturb(sim, dx: np.ndarray) -> None:
    """Add a state perturbation (tangent-space positions) to the current state."""
    m, d = sim.model, sim.data
    nv = m.nv
    mujoco.mj_integratePos(m, d.qpos, dx[:nv].copy(), 1.0)
    d.qvel[:] += dx[nv:2 * nv]
    u_lat, u_long = _slip_state(sim)
    n = u_lat.size
    u_lat += dx[2 * nv:2 * nv + n]
    u_long += dx[2 * nv + n:2 * nv + 2 * n]
    sim.drive_state[0] += dx[2 * nv + 2 * n]


def _difference(sim, qpos_ref: np.ndarray, rest_ref: np.ndarray) -> np.ndarray:
    """State minus a reference state, positions in the tangent space."""
    m = sim.model
    dq = np.empty(m.nv)
    mujoco.mj_differentiatePos(m, dq, 1.0, qpos_ref, sim.data.qpos)
    return np.concatenate([dq, _get(sim) - rest_ref])


def _state_names(sim) -> tuple:
    m = sim.model
    dof = []
    for j in range(m.njnt):
        name = m.joint(j).name
        width = {0: 6, 1: 3, 2: 1, 3: 1}[int(m.jnt_type[j])]
        dof += [f"{name}[{k}]" for k in range(width)]
    tires = sim.tires.names
    return (tuple(f"dq/{n}" for n in dof) + tuple(f"qvel/{n}" for n in dof)
            + tuple(f"slip/{t}/lateral" for t in tires)
            + tuple(f"slip/{t}/longitudinal" for t in tires) + ("drive/integral",))


def _body_maps(sim, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(15, n) maps of the tangent positions and of qvel to the 15 DOFs.

    On the straight level track along world x the track axes are the world axes; a free
    joint's tangent is its world translation and its rotation in body axes.
    """
    m, d = sim.model, sim.data
    nv = m.nv
    T = np.zeros((15, n))
    for i, body in enumerate(BODIES):
        adr = m.jnt_dofadr[m.joint(f"{body}/free").id]
        R = d.xmat[m.body(body).id].reshape(3, 3)
        rows = {name: 5 * i + k for k, name in enumerate(MOTIONS)}
        T[rows["vertical"], adr + 2] = 1.0
        T[rows["lateral"], adr + 1] = 1.0
        # world rotation = R @ body-axes rotation: roll x, pitch y, yaw z
        for axis, motion in enumerate(("roll", "pitch", "yaw")):
            T[rows[motion], adr + 3:adr + 6] = R[axis]
    rate = np.zeros((15, n))
    rate[:, nv:2 * nv] = T[:, :nv]
    return T, rate


# ---------------------------------------------------------------------- linearisation

def linearize(sim: CoSimulation, method: str = "transition", eps: float = STATE_STEP,
              force_eps: float = FORCE_STEP) -> Linearization:
    """Linearise one co-simulation step about the current (settled) state.

    Parameters
    ----------
    sim : CoSimulation
        A settled co-simulation (after construction: at t = 0); its state is restored.
    method : {"transition", "step"}
        ``transition``: MuJoCo's ``mjd_transitionFD`` for the mechanical block, the
        step's differences for the slip and drive states' rows and columns (module
        docstring); ``step``: differences of the whole step.
    eps : float
        State step of the central differences [SI units of each state].
    force_eps : float
        Generalised-force step of the central differences of ``B`` [N, N m].

    Returns
    -------
    Linearization

    Raises
    ------
    ValueError
        On an unknown method or a non-positive step.
    """
    if method not in METHODS:
        raise ValueError(f"method: must be one of {METHODS}, got {method!r}")
    if not (eps > 0 and force_eps > 0):
        raise ValueError(f"eps, force_eps: must be > 0, got {eps}, {force_eps}")
    m, d = sim.model, sim.data
    nv = m.nv
    base = _Snapshot(sim)
    n = 2 * nv + 2 * sim.tires.n + 1
    # the nominal step's next state
    sim.step()
    qpos_ref, rest_ref = d.qpos.copy(), _get(sim)
    if d.xfrc_applied.any() or d.qfrc_applied.any():
        raise RuntimeError("the co-simulation step wrote applied forces: mjd_transitionFD "
                           "would hold them fixed (module docstring)")
    nm = 2 * nv
    A = np.empty((n, n))  # the whole step map, differenced (method "step")
    for j in range(n):
        cols = []
        for sign in (1.0, -1.0):
            base.restore(sim)
            dx = np.zeros(n)
            dx[j] = sign * eps
            _perturb(sim, dx)
            sim.step()
            cols.append(_difference(sim, qpos_ref, rest_ref))
        A[:, j] = (cols[0] - cols[1]) / (2 * eps)
    if method == "transition":
        # MuJoCo's derivative of its step for the mechanical block, the plugin state held;
        # the slip and drive states' rows and columns stay the step's differences
        base.restore(sim)
        A_mj = np.zeros((nm + m.na, nm + m.na))
        mujoco.mjd_transitionFD(m, d, eps, True, A_mj, None, None, None)
        A[:nm, :nm] = A_mj[:nm, :nm]

    def held_step(index: int, delta: float) -> np.ndarray:
        """Next mechanical state with a generalised force on one dof."""
        base.restore(sim)
        d.qfrc_applied[index] = delta
        mujoco.mj_step(m, d)
        d.qfrc_applied[index] = 0.0
        dq = np.empty(nv)
        mujoco.mj_differentiatePos(m, dq, 1.0, qpos_ref, d.qpos)
        return np.concatenate([dq, d.qvel - rest_ref[:nv]])

    B = np.zeros((n, nv))
    for k in range(nv):
        B[:nm, k] = (held_step(k, force_eps) - held_step(k, -force_eps)) / (2 * force_eps)
    base.restore(sim)
    M = np.zeros((nv, nv))
    mujoco.mj_forward(m, d)
    mujoco.mj_fullM(m, d, M)
    base.restore(sim)
    T, T_rate = _body_maps(sim, n)
    K = -M @ A[nv:2 * nv, :nv] / sim.dt
    return Linearization(A, B, sim.dt, _state_names(sim), T, T_rate, M, nv, 0.5 * (K + K.T),
                         _slip_stiffness(sim), *_energy_parts(sim, M))


def _slip_stiffness(sim) -> np.ndarray:
    """Relaxation stiffness C / sigma of the 40 slip states, state order [N/m]."""
    from monorail_sim.tires.layout import P_CORNERING_STIFFNESS, P_LONGITUDINAL_STIFFNESS

    t = sim.tires
    lat, lon = np.zeros(t.n), np.zeros(t.n)
    for group, sl in t.slices.items():
        p = t.models[group].plugin_params
        sig_lat, sig_long = t.sigma[group]
        lat[sl] = p[P_CORNERING_STIFFNESS] / sig_lat
        lon[sl] = p[P_LONGITUDINAL_STIFFNESS] / sig_long
    return np.concatenate([lat, lon])


def _energy_parts(sim, M: np.ndarray) -> tuple[list, list]:
    """Wheel spins and longitudinal DOFs for the energy shares."""
    m, d = sim.model, sim.data
    spin = []
    for name, dof in zip(sim.tires.names, sim._spin_dof, strict=True):
        j = m.joint(f"{name}/spin").id
        parent = m.body_parentid[m.jnt_bodyid[j]]
        root = m.jnt_dofadr[m.body_jntadr[parent]]
        R = d.xmat[parent].reshape(3, 3)
        spin.append((int(dof), float(M[dof, dof]), R.T @ d.xaxis[j], int(root)))
    longitudinal = []
    for body in BODIES:
        dof = m.jnt_dofadr[m.joint(f"{body}/free").id]
        longitudinal.append((int(dof), float(M[dof, dof])))
    return spin, longitudinal


def static_stiffness(lin: Linearization) -> np.ndarray:
    """Quasi-static stiffness of the full model in the 15 DOFs, (15, 15).

    The steady response of the step map to a generalized force held on the 15 DOFs,
    (I - A) x = B f, everything else free to settle (slip states, wheel spins rolling
    freely, the longitudinal DOFs on the traction links, the drive); least squares picks
    one solution along the neutral directions (translation along the track, spin angles),
    which the 15 DOFs do not see. K = (T (I - A)^+ B_15)^-1, rows the generalized forces
    (``reduced.DOF_NAMES`` order), columns the displacements [N/m, N/rad, N m/m, N m/rad].
    """
    nv = lin.nv
    dofs = [int(np.flatnonzero(lin.to_body[i, :nv])[-1]) if i % 5 < 2 else None
            for i in range(15)]
    F = np.zeros((nv, 15))
    for i in range(15):
        if dofs[i] is not None:  # vertical z, lateral y: a world force on the free joint
            F[dofs[i], i] = 1.0
        else:  # an angle: a world moment, the free joint's torque in body axes
            F[:, i] = lin.to_body[i, :nv]
    rhs = lin.B @ F
    x = np.linalg.lstsq(np.eye(lin.A.shape[0]) - lin.A, rhs, rcond=None)[0]
    return np.linalg.inv(lin.to_body @ x)


# ---------------------------------------------------------------------- modes

def _label(shape15: np.ndarray, weight: np.ndarray) -> str:
    return DOF_NAMES[int(np.argmax(np.abs(shape15) ** 2 * weight))]


def _shares(lin: Linearization, v: np.ndarray) -> tuple[float, float]:
    """(body share, mechanical share) of one eigenvector (module docstring)."""
    nv = lin.nv
    dq, qd = v[:nv], v[nv:2 * nv]
    total = float(np.real(np.conj(qd) @ lin.mass @ qd))
    if not total > 0.0:
        return 0.0, 0.0
    # energy outside the 15 DOFs: the wheels' absolute spin (their hinge rate plus the
    # bogie's rotation about the axis; the hinge rate alone is relative) and the
    # longitudinal translations
    other = 0.0
    for dof, inertia, axis, root in lin.spin:
        w = qd[dof] + axis @ qd[root + 3:root + 6]
        other += inertia * abs(w) ** 2
    for dof, mass in lin.longitudinal:
        other += mass * abs(qd[dof]) ** 2
    body = min(1.0, max(0.0, 1.0 - other / total))
    # mechanical against slip-state energy: the slip states (carcass deflections u) store
    # about 1/2 (C / sigma) u^2 in their relaxation spring
    potential = abs(float(np.real(np.conj(dq) @ lin.stiffness @ dq)))
    n = lin.slip_stiffness.size
    slip = float(np.sum(lin.slip_stiffness * np.abs(v[2 * nv:2 * nv + n]) ** 2))
    mech = (total + potential) / (total + potential + slip)
    return body, mech


def full_modes(lin: Linearization, weight: np.ndarray) -> list[dict]:
    """Body modes of a linearised full model, ascending in frequency.

    A mode is kept when both its body share (kinetic energy in the 15 DOFs, the wheels'
    absolute spin and the longitudinal translations counted outside) and its mechanical
    share (kinetic and elastic energy against the slip states' relaxation energy) reach
    ``BODY_SHARE`` and ``MECHANICAL_SHARE``.

    Parameters
    ----------
    lin : Linearization
        The full model's step map.
    weight : numpy.ndarray
        (15,) DOF masses [kg, kg m^2] for the dominant-DOF label.

    Returns
    -------
    list of dict
        ``frequency`` [Hz], ``damping`` [-], ``dominant`` (DOF name), ``body_share``,
        ``mechanical_share``, ``s`` (continuous eigenvalue, [re, im] 1/s) and ``shape``
        (complex (15,) displacement, kept out of JSON by :func:`modes`).
    """
    lam, vec = np.linalg.eig(lin.A)
    s = np.log(lam.astype(complex)) / lin.dt
    out = []
    for k in np.flatnonzero(s.imag >= 0.0):
        if abs(s[k]) < NEUTRAL:
            continue
        body, mech = _shares(lin, vec[:, k])
        if body < BODY_SHARE or mech < MECHANICAL_SHARE:
            continue
        shape = lin.to_body @ vec[:, k]
        mag = abs(s[k])
        out.append({"frequency": mag / (2 * math.pi), "damping": -s[k].real / mag,
                    "dominant": _label(shape, weight), "body_share": body,
                    "mechanical_share": mech, "s": [float(s[k].real), float(s[k].imag)],
                    "shape": shape})
    return sorted(out, key=lambda r: r["frequency"])


def reduced_modes(model: ReducedModel) -> list[dict]:
    """Modes of the 15-DOF model (with slip and damping), ascending in frequency.

    Parameters
    ----------
    model : ReducedModel
        The linear model at the scenario's speed.

    Returns
    -------
    list of dict
        As :func:`full_modes` (``body_share`` 1).
    """
    lam, vec = np.linalg.eig(model.matrices()[0])
    weight = np.diag(model.M)
    out = []
    for k in np.flatnonzero(lam.imag >= 0.0):
        shape = vec[:15, k]
        mag = abs(lam[k])
        out.append({"frequency": mag / (2 * math.pi), "damping": -lam[k].real / mag,
                    "dominant": _label(shape, weight), "body_share": 1.0,
                    "s": [float(lam[k].real), float(lam[k].imag)], "shape": shape})
    return sorted(out, key=lambda r: r["frequency"])


def mac(a: np.ndarray, b: np.ndarray, weight: np.ndarray) -> float:
    """Weighted modal assurance criterion of a shape against one or more, in [0, 1].

    Parameters
    ----------
    a : numpy.ndarray
        (15,) mode shape [m, rad].
    b : numpy.ndarray
        (15,) mode shape, or (15, k) shapes spanning a subspace (a degenerate cluster):
        then the share of ``a`` that lies in their span.
    weight : numpy.ndarray
        (15,) positive weights (DOF masses [kg, kg m^2]).

    Returns
    -------
    float
        |a^H W b|^2 / ((a^H W a)(b^H W b)) for one shape; a^H W P a / a^H W a with P the
        W-orthogonal projection on the span for several.
    """
    B = np.asarray(b).reshape(len(a), -1)
    aa = float(np.real(np.conj(a) @ (weight * a)))
    G = np.conj(B.T) @ (weight[:, None] * B)
    if not aa > 0.0 or not np.all(np.isfinite(G)):
        return 0.0
    c = np.conj(B.T) @ (weight * a)
    return float(np.real(np.conj(c) @ np.linalg.solve(G, c)) / aa)


def clusters(rows: list[dict]) -> list[list[int]]:
    """Groups of modes equal in frequency and damping within ``DEGENERATE`` (relative)."""
    out: list[list[int]] = []
    for i, r in enumerate(rows):
        for group in out:
            q = rows[group[0]]
            if (abs(r["frequency"] - q["frequency"]) <= DEGENERATE * q["frequency"]
                    and abs(r["damping"] - q["damping"]) <= DEGENERATE):
                group.append(i)
                break
        else:
            out.append([i])
    return out


def straight_variant(scenario):
    """The scenario's vehicle and speed on a smooth straight, dampers removed."""
    return override(scenario, {
        "track.segments": [{"type": "straight", "length": STRAIGHT_LENGTH}],
        "roughness": None, "controller": {"name": "uncontrolled"}, "duration": "to_end"})


def modes(scenario, method: str = "transition", params=None) -> dict:
    """Modes of the full and the reduced model, matched by shape.

    Parameters
    ----------
    scenario : Scenario or str or pathlib.Path
        Gives the vehicle, the speed, the tires, the side preload and the physics step;
        its route, roughness and controller are not used (module docstring).
    method : {"transition", "step"}
        Linearisation of the full model (:func:`linearize`).
    params : VehicleParams, optional
        Vehicle parameters of both models; the scenario's vehicle file by default.

    Returns
    -------
    dict
        ``scenario``, ``speed`` [m/s], ``method``; ``full`` and ``reduced``: lists of
        modes (``frequency`` [Hz], ``damping`` [-], ``dominant``, ``body_share``, ``s``);
        ``pairs``: per reduced mode (in frequency order) ``reduced`` and ``full`` (indices
        into the lists), ``mac`` (for a degenerate cluster of reduced modes, against the
        subspace it spans), ``frequency_error`` (full / reduced - 1). JSON-able.
    """
    from scipy.optimize import linear_sum_assignment

    from monorail_sim import scenario as scenario_mod

    if not hasattr(scenario, "track"):
        scenario = scenario_mod.load(scenario)
    sim = CoSimulation(straight_variant(scenario), params=params)
    lin = linearize(sim, method=method)
    red = ReducedModel.from_params(sim.params, speed=float(scenario.speed),
                                   side_preload=float(scenario.preload))
    weight = np.diag(red.M)
    fm, rm = full_modes(lin, weight), reduced_modes(red)
    span = {}
    for group in clusters(rm):
        basis = np.column_stack([rm[i]["shape"] for i in group])
        for i in group:
            span[i] = basis
    table = np.array([[mac(f["shape"], span[i], weight) for f in fm] for i in range(len(rm))])
    rows, cols = linear_sum_assignment(-table)
    pairs = []
    for i, j in sorted(zip(rows, cols, strict=True)):
        pairs.append({"reduced": int(i), "full": int(j), "mac": float(table[i, j]),
                      "frequency_error": fm[j]["frequency"] / rm[i]["frequency"] - 1.0})

    def clean(rows):
        return [{k: v for k, v in r.items() if k != "shape"} for r in rows]

    return {"scenario": scenario.name, "speed": float(scenario.speed), "method": method,
            "physics_step": sim.dt, "full": clean(fm), "reduced": clean(rm), "pairs": pairs}


def format_modes(result: dict) -> str:
    """The matched modes as a text table.

    Parameters
    ----------
    result : dict
        What :func:`modes` returns.

    Returns
    -------
    str
        One line per reduced mode: its frequency [Hz], damping ratio and dominant DOF,
        the matched full-model mode's, the MAC and the frequency difference; then the
        full model's body modes left unmatched.
    """
    head = (f"{'':>3} {'reduced 15-DOF':<37}{'full 38-DOF':<37}{'MAC':>5} {'df':>7}\n"
            f"{'#':>3} {'f [Hz]':>7} {'zeta':>6}  {'dominant':<21}"
            f"{'f [Hz]':>7} {'zeta':>6}  {'dominant':<21}{'':>5} {'[%]':>7}")
    lines = [f"modes of {result['scenario']} at {result['speed']:g} m/s "
             f"(full model linearised by {result['method']})", head]
    used = set()
    for k, p in enumerate(result["pairs"], 1):
        r, f = result["reduced"][p["reduced"]], result["full"][p["full"]]
        used.add(p["full"])
        lines.append(f"{k:>3} {r['frequency']:7.3f} {r['damping']:6.3f}  {r['dominant']:<21}"
                     f"{f['frequency']:7.3f} {f['damping']:6.3f}  {f['dominant']:<21}"
                     f"{p['mac']:5.2f} {100 * p['frequency_error']:+7.1f}")
    rest = [f for i, f in enumerate(result["full"]) if i not in used]
    if rest:
        lines.append("full-model body modes without a partner:")
        for f in rest:
            lines.append(f"    {'':>7} {'':>6}  {'':<21}{f['frequency']:7.3f} "
                         f"{f['damping']:6.3f}  {f['dominant']:<21}")
    return "\n".join(lines)
