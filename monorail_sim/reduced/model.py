"""The 15-DOF linear monorail model (thesis Sec. 2.4).

Thesis eq. 2.25-2.51, derived anew from the energies.

Car body and both bogies, each with vertical z, lateral y, yaw, pitch and roll, in the
state order of eq. 2.49: ``q = [z11 y11 thz11 thy11 thx11, z21 ... thx21, z22 ... thx22]``.
Every coordinate is relative to the track frame at the body's own station (body at s, front
bogie at s + Lx1, rear bogie at s - Lx2): a canted frame with its origin on the centreline
(beam top), x along the tangent, y left, z up (ISO 8855), moving with the vehicle. Angles
follow the right-hand rule about the frame axes (roll raises the left side, pitch puts the
nose down, yaw turns left). All are displacements from the static equilibrium on a straight
level track.

Derivation
----------
Lagrange's equations (eq. 2.25) with the kinetic energy eq. 2.26 (diagonal M, each body
about its COG) and, for linear elements, U = 1/2 sum k R^2, D = 1/2 sum c Rdot^2 (eq.
2.27-2.28). Every spring-damper is written numerically as a linear relative displacement

    R = J q + G w,    Rdot = J qdot + G' w,

where w is the disturbance vector (``disturbance_names``) and G' holds the same coefficients
moved to the time derivatives (curvature -> its rate, roughness -> its rate, ...). Then
dU/dq = sum k J^T J q + ..., so

    M qddot + C qdot + K q = H f + L w,
    K = sum k J^T J,  C = sum c J^T J,  L = -sum (k J^T G + c J^T G') + (inertial, slip, wind),

symmetric by construction. Body-bogie elements join the layout's attachment sites
(``vehicle.layout.attachment_sites``, the full model's bushings); tires act at the layout's
contact points along the surface normal. The tire slip forces are velocity-dependent
(F = -Ky alpha, alpha = contact slip velocity / V - heading error), so they add
Ky/V (t J)^T (t J) to C and non-symmetric heading terms to K: the model is built for one
speed V > 0. ``K_elastic``, ``C_elastic`` are the symmetric element parts, ``K_slip``,
``C_slip`` the slip parts.

Curving enters as inputs. Body b at station s_b sees its own track frame; the frame of
bogie i (d_i = +Lx1, -Lx2 from the body) is, in the body's frame, shifted laterally by
e_i = d_i^2 (2 kappa_b + kappa_i) / 6 (exact for curvature linear between the stations),
yawed by d_i (kappa_b + kappa_i) / 2 and rolled by cant_i - cant_b; a body-end attachment at
lateral Y and height H above the beam top is therefore displaced, seen from the bogie, by
(dpsi Y, -e - dpsi x + dcant H, -dcant Y). A tire at x_c on bogie i meets its beam surface
at station s_i + x_c: the centreline there is at kappa_i x_c^2 / 2 (the Lx4^2/(2R) chord
term) and rolled by x_c cant'_i (cant'_i = cant rate / V), which moves a side face at
height Z by -Z x_c cant' laterally and the running surface at lateral Y by Y x_c cant'
vertically; roughness moves each surface along its outward normal. The frame's own motion
gives per body the d'Alembert loads -m a_y, -m a_z (a = specific force of the frame less
1 g: a_y = V^2 kappa cos(cant) + g sin(cant), a_z = -V^2 kappa sin(cant) - g (1 - cos(cant))),
+m h cant_ddot laterally (COG h above the roll axis), -Ix cant_ddot in roll and
-Iz V kappa_dot in yaw (eq. 2.38-2.47), and the tires' geometric slip: running tires at
x_c slip kappa_i x_c laterally, side tires at y_c slip y_c cant'_i vertically.

Damper forces f (eq. 2.50 order: FR, FM, FL, RR, RM, RL) act between the damper sites along
the damper axis (bottom -> top: +z for the vertical dampers at lateral arms -a (right) and
+b (left), +y for the lateral dampers in the suspension plane). f > 0 is TENSION: it pulls
the body end toward the bogie end (-f along the axis on the body, +f on the bogie), which is
what a passive damper gives while it extends (f = c * stroke rate, stroke = extension
positive, as ``monorail_sim.control.Measurements``) and the sign of eq. 2.38 / 2.43. H = -J_d^T.

Wind loads (force y, z and moments x, y, z about the body COG, track axes) enter through
the last five disturbances with unit gain; they are zero until the wind module fills them.

Thesis lengths and the layout heights (heights above the beam top, vehicle.yaml)
---------------------------------------------------------------------------------
H_cog11 (eq. 2.39) = ``body_cog_height`` = Lz6 + Lz2 + Lz1 = 1.515 m; H_cog2i (eq. 2.44)
= ``bogie_cog_height`` = Lz6 = 0.53 m; suspension plane (Lz1 below the body COG, Lz2 above
the bogie COG) = ``suspension_height`` = 0.63 m; guide contacts Lz3 below the bogie COG
(``guide_height`` = -0.3075 m), stabilizing contacts Lz3 + Lz4 below it (``stab_height``
= -1.2775 m); running contacts on the beam top (0 m), running axle Lz5 = 0.503 m;
Ly5 (eq. 2.36-2.37, undefined) -> the side-tire contact arm Ly1; air springs at +-Ly2, running
tires at +-Ly4, guide tires at x = +-Lx4, stabilizing tires at x = 0. The air springs and
dampers use the site heights of the full model (air spring ends at +-air_spring_height / 2
about the suspension plane, vertical damper ends at +-vertical_length / 2).

Departures from the printed equations
-------------------------------------
1. Eq. 2.43-2.44 write m11 on the left; the bogie mass m2i belongs there.
2. Eq. 2.44, 2.45, 2.47: "C3 Lx4^2 / (2 Rdot)" is the damping of the chord offset's rate,
   C3 d/dt(kappa Lx4^2 / 2) = C3 kappa_dot Lx4^2 / 2, not a division by Rdot. The chord
   term of the stabilizing tires (at x = 0 in the layout) vanishes.
3. Eq. 2.43 "Ky3 alpha3": the guide tire's tangential force is vehicle-vertical (vehicle.yaml
   defines Ky3 so), so it does belong in the vertical equation, but eq. 2.36-2.37 put the
   side factor (-1)^n on alpha and not on the force: as printed, left and right forces
   cancel in the vertical equation and add in roll, the reverse of a bogie moving up.
   Here alpha is the contact point's vertical slip velocity / V + pitch, the same for both
   sides, and the force -Ky alpha acts vertically at the contact (so it enters vertical,
   pitch (x_c lever) and roll (+-Ly1 lever) alike); the roll lever (Ly5 - Ly1) is Ly1.
4. Eq. 2.35: the roll lever (Lz6 - Lz5) of the running-tire slip is the wheel centre's;
   the slip is that of the contact point, Lz6 below the bogie COG, where eq. 2.45 applies
   the cornering force (-Lz6 Ky2 alpha2). Added: the geometric slip kappa_i x_c of a tire
   at x_c on a curve (the path turns under a rigid bogie), which the printed alpha lacks.
5. Eq. 2.47: "(-1)^j Ky2 alpha2" is a force in a moment equation; its lever x_c = +-Lx3 is
   restored. The aligning moment +Ktz alpha2 is kept.
6. Eq. 2.34: R6 is longitudinal and its body term is pitch, theta_y11 (printed theta_x11).
   The air spring's shear stiffness K6 also acts laterally, as in the full model's bushing
   ([K6, K6, K1] per air spring, monorail_sim/suspension.py); the thesis puts all the
   lateral stiffness in K5. The traction link (K_traction) is left out: without the
   longitudinal DOFs it would lock the body's pitch to the bogies'.
7. Eq. 2.33-2.34 compare body and bogie coordinates taken in different track frames; the
   frame offsets (chord e_i, yaw and cant differences, above) are added, so a vehicle
   standing still on a steady curve loads no suspension element by geometry alone. The
   chord offsets are horizontal: on a cant they also have a vertical part in the canted
   frames, e_i sin(cant_b) for the bogie frame seen from the body's (the car body rides
   that much higher above the beam at its own station: 5 mm on R 150 m with 6.8 %) and
   kappa_i x_c^2 / 2 sin(cant_i) for the running surface under a tire; products of
   curvature and cant, they enter as the per-bogie inputs ``frame_z``, ``chord_z``. The
   body's lift is the frame's, not the body's motion: its d'Alembert load
   (``frame_lift_loads``, from ``frame_z_accel``) keeps the body's absolute height still.
8. Eq. 2.38, 2.43: the vertical term "Ly4 thetaddot_se" is dropped: every COG lies on the
   roll axis's vertical plane (y = 0) and gets no vertical acceleration from the frame's
   roll. Eq. 2.40 "+yddot11 Lz1", eq. 2.45 "+yddot2i Lz6": dropped; moments are taken about
   each COG, where the d'Alembert lateral force acts.
9. Eq. 2.39, 2.44: signs in this convention: -m (V^2 kappa cos(cant) + g sin(cant)) (the
   thesis's R and cant are both positive for a right-hand curve), and the roll acceleration
   of the frame gives +m h cant_ddot (points above the axis accelerate toward -y).
10. Eq. 2.30-2.32 (V_2ijn, V_3ijn, V_4ijn): the track inputs are the chord, the cant twist
    between the bogie's and the tire's stations (x_c cant'), and the roughness of the
    tire's own surface; eq. 2.32's theta_vx2i is theta_x2i.
11. As in the thesis: no Coriolis/gyroscopic terms (products of the frame's rates with the
    state velocities), no wheel spin, no tire relaxation (slip forces act at once; the
    full model's relaxation lengths raise its heavily damped body-yaw mode by ~10 %).
12. Not in the thesis (``geometric=True``, the default with slip): the model is built about
    the full model's loaded equilibrium with the terms of its static preloads
    (``monorail_sim.reduced.preload``): loaded heights (the running tires' static sag,
    64 mm with the shipped parameters), the geometric stiffness of the running-tire loads
    (the weight's P-delta in roll, a third of the bogie's roll stiffness about its
    elastic centre), of the side-tire preloads in roll and yaw and of the air springs'
    weight, and the full model's bushing convention. With them the static stiffness
    equals the full model's linearisation (``monorail_sim.modes``) in every entry but
    pitch (the traction link, left out, item 6); without them the steady rolls on the
    thesis validation route's circles are 13-25 % low.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from monorail_sim.reduced.elements import (
    BODIES,
    DOF_NAMES,
    GRAVITY,
    MOTIONS,
    N_DOF,
    TRACK_INPUTS,
    TRACK_UNITS,
    WIND_INPUTS,
    Builder,
    Element,
    damper_rows,
    disturbance_names,
    disturbance_units,
    frame_lift_loads,
    inertial_loads,
    point_jacobian,
    slip_terms,
    surface_of,
    suspension_elements,
    tire_elements,
)
from monorail_sim.reduced.preload import bushing_terms, loaded_params, tire_terms
from monorail_sim.vehicle import names

__all__ = ["BODIES", "DOF_NAMES", "GRAVITY", "MOTIONS", "N_DOF", "TRACK_INPUTS", "TRACK_UNITS",
           "WIND_INPUTS", "Element", "ReducedModel", "disturbance_names", "disturbance_units",
           "point_jacobian", "surface_of"]
# index of each motion inside a body's block of 5
_Z, _Y, _TZ, _TY, _TX = range(5)


@dataclass
class ReducedModel:
    """The 15-DOF linear model at one speed.

    M qdd + C qd + K q = H f + L w.

    Build with :meth:`from_params`. Attributes are numpy arrays in SI units; q in
    ``DOF_NAMES`` order, f in eq. 2.50 order (``damper_names``), w in
    ``disturbance_names`` order.

    Attributes
    ----------
    speed : float
        Vehicle speed V [m/s] the slip terms are built for.
    M, C, K : numpy.ndarray
        (15, 15) mass [kg, kg m^2], damping and stiffness (elastic + slip).
    K_elastic, C_elastic, K_slip, C_slip : numpy.ndarray
        The symmetric element parts and the speed-dependent tire-slip parts.
    K_geometric, C_geometric : numpy.ndarray
        The static preloads' parts about the loaded equilibrium (``preload.py``);
        zero in the purely elastic model.
    geometric : bool
        Whether the model is built about the loaded equilibrium with those parts.
    H : numpy.ndarray
        (15, 6) damper-force input matrix.
    L : numpy.ndarray
        (15, n_w) disturbance input matrix.
    J_damper, G_damper, G_damper_rate : numpy.ndarray
        Stroke = J_damper q + G_damper w, stroke rate = J_damper qd + G_damper_rate w.
    elements : list of Element
        Every spring-damper (suspension and tires).
    """

    params: object
    speed: float
    M: np.ndarray
    K_elastic: np.ndarray
    C_elastic: np.ndarray
    K_slip: np.ndarray
    C_slip: np.ndarray
    K_geometric: np.ndarray
    C_geometric: np.ndarray
    H: np.ndarray
    L: np.ndarray
    J_damper: np.ndarray
    G_damper: np.ndarray
    G_damper_rate: np.ndarray
    elements: list = field(repr=False)
    geometric: bool = True
    damper_names: tuple = names.MR_DAMPERS
    dof_names: tuple = DOF_NAMES

    @property
    def K(self) -> np.ndarray:
        """Stiffness matrix: elastic, slip heading and preload terms (15, 15)."""
        return self.K_elastic + self.K_slip + self.K_geometric

    @property
    def C(self) -> np.ndarray:
        """Damping matrix: elastic, slip and midpoint terms (15, 15)."""
        return self.C_elastic + self.C_slip + self.C_geometric

    @property
    def disturbance_names(self) -> tuple[str, ...]:
        """Column names of L."""
        return disturbance_names()

    @classmethod
    def from_params(cls, params=None, speed: float = 10.0, slip: bool = True,
                    geometric: bool | None = None,
                    side_preload: float | None = None) -> "ReducedModel":
        """Build the model from a vehicle parameter set.

        Parameters
        ----------
        params : VehicleParams or str or pathlib.Path, optional
            Loaded parameters or a parameter file; the shipped vehicle.yaml by default.
        speed : float
            Vehicle speed V [m/s], > 0.
        slip : bool
            Include the tire slip forces (C, K and L terms); False gives the purely
            elastic model (for checks).
        geometric : bool, optional
            Build about the full model's loaded equilibrium with the terms of the
            static preloads (``monorail_sim.reduced.preload``: loaded heights,
            geometric stiffness of the tire loads and side-tire preloads, the air
            springs' weight and the full model's bushing convention). Default: as
            ``slip`` (the purely elastic model has neither).
        side_preload : float, optional
            Preload of every guide and stabilizing tire [N] for those terms; the
            parameter file's ``tires.preload`` by default (a scenario's ``preload``
            overrides it in :func:`monorail_sim.reduced.run`).

        Returns
        -------
        ReducedModel

        Raises
        ------
        ValueError
            If the speed is not a finite number > 0.
        """
        from monorail_sim.vehicle.params import VehicleParams, load_params

        if not isinstance(params, VehicleParams):
            params = load_params(params)
        if isinstance(speed, bool) or not np.isfinite(speed) or speed <= 0.0:
            raise ValueError(f"speed: must be a finite number > 0 m/s, got {speed!r}")
        geometric = bool(slip) if geometric is None else bool(geometric)
        preload = params.tires.preload if side_preload is None else side_preload
        if isinstance(preload, bool) or not np.isfinite(preload) or preload < 0.0:
            raise ValueError(f"side_preload: must be a finite number >= 0 N, got {preload!r}")
        return _assemble(params, float(speed), slip, geometric, float(preload))

    # ---- linear-systems views -------------------------------------------------------
    def matrices(self):
        """State-space matrices (A, B, C, D) of :meth:`state_space`."""
        n = N_DOF
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C]])
        BH = np.vstack([np.zeros((n, 6)), Minv @ self.H])
        BL = np.vstack([np.zeros((n, self.L.shape[1])), Minv @ self.L])
        B = np.hstack([BH, BL])
        nd = self.J_damper.shape[0]
        Cq = np.hstack([np.eye(n), np.zeros((n, n))])
        Cs = np.hstack([self.J_damper, np.zeros((nd, n))])
        Cr = np.hstack([np.zeros((nd, n)), self.J_damper])
        Cm = np.vstack([Cq, Cs, Cr])
        D = np.zeros((Cm.shape[0], B.shape[1]))
        D[n:n + nd, 6:] = self.G_damper
        D[n + nd:, 6:] = self.G_damper_rate
        return A, B, Cm, D

    @property
    def state_names(self) -> tuple[str, ...]:
        """[q, qdot] names."""
        return DOF_NAMES + tuple(f"{d}_rate" for d in DOF_NAMES)

    @property
    def input_names(self) -> tuple[str, ...]:
        """[damper forces (6), disturbances] names."""
        return tuple(f"damper/{d}/force" for d in self.damper_names) + disturbance_names()

    @property
    def output_names(self) -> tuple[str, ...]:
        """[15 DOFs, 6 strokes, 6 stroke rates] names."""
        return (DOF_NAMES + tuple(f"damper/{d}/stroke" for d in self.damper_names)
                + tuple(f"damper/{d}/stroke_rate" for d in self.damper_names))

    def state_space(self):
        """The model as a continuous ``control.StateSpace``.

        Returns
        -------
        control.StateSpace
            States [q, qdot] (30), inputs [damper forces (6) N, disturbances], outputs
            [q (15), damper strokes (6) m, stroke rates (6) m/s], all named.
        """
        import control

        A, B, Cm, D = self.matrices()
        return control.ss(A, B, Cm, D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names),
                          name="monorail_reduced")

    def static_response(self, w, f=None) -> np.ndarray:
        """Steady displacement q under constant inputs, K q = H f + L w.

        Parameters
        ----------
        w : array_like
            Disturbances (n_w,) in ``disturbance_names`` order.
        f : array_like, optional
            Damper forces (6,) [N]; zero by default.
        """
        rhs = self.L @ np.asarray(w, float)
        if f is not None:
            rhs = rhs + self.H @ np.asarray(f, float)
        return np.linalg.solve(self.K, rhs)

    def natural_frequencies(self):
        """Undamped modes of the elastic model (slip terms removed).

        Returns
        -------
        freq : numpy.ndarray
            (15,) natural frequencies [Hz], ascending.
        shapes : numpy.ndarray
            (15, 15) mass-normalised mode shapes, one per column.
        labels : list of str
            The DOF holding most of each mode's kinetic energy.
        """
        from scipy.linalg import eigh

        lam, shapes = eigh(self.K_elastic, self.M)
        if np.any(lam <= 0.0):
            raise ValueError(f"elastic stiffness is not positive definite: {lam.min():g}")
        energy = shapes**2 * np.diag(self.M)[:, None]
        labels = [DOF_NAMES[i] for i in np.argmax(energy, axis=0)]
        return np.sqrt(lam) / (2 * np.pi), shapes, labels

    def damped_modes(self):
        """Modes of the full model (with slip and damping) at its speed.

        Returns
        -------
        freq : numpy.ndarray
            Damped natural frequency |lambda| / 2 pi [Hz] of each oscillatory or real mode.
        zeta : numpy.ndarray
            Damping ratio -Re(lambda) / |lambda| [-].
        labels : list of str
            Dominant DOF of each mode (largest |q| component, mass weighted).
        """
        A = self.matrices()[0]
        lam, vec = np.linalg.eig(A)
        keep = lam.imag >= 0.0
        lam, vec = lam[keep], vec[:N_DOF, keep]
        order = np.argsort(np.abs(lam))
        lam, vec = lam[order], vec[:, order]
        energy = np.abs(vec) ** 2 * np.diag(self.M)[:, None]
        labels = [DOF_NAMES[i] for i in np.argmax(energy, axis=0)]
        mag = np.abs(lam)
        return mag / (2 * np.pi), -lam.real / mag, labels


def _assemble(p, V: float, slip: bool, geometric: bool, side_preload: float) -> ReducedModel:
    nominal = p
    if geometric:
        p = loaded_params(p)
    b = Builder(p, V)
    nw = b.nw
    M = np.zeros((N_DOF, N_DOF))
    for i, (m, Ix, Iy, Iz) in enumerate([(p.body.mass, p.body.Ixx, p.body.Iyy, p.body.Izz)]
                                        + [(p.bogie.mass, p.bogie.Ixx, p.bogie.Iyy,
                                            p.bogie.Izz)] * 2):
        M[5 * i:5 * i + 5, 5 * i:5 * i + 5] = np.diag([m, m, Iz, Iy, Ix])
    elements = suspension_elements(b) + tire_elements(b)
    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))
    L = np.zeros((N_DOF, nw))
    for el in elements:
        K += el.stiffness * np.outer(el.J, el.J)
        C += el.damping * np.outer(el.J, el.J)
        L -= el.stiffness * np.outer(el.J, el.G) + el.damping * np.outer(el.J, el.G_rate)
    L += inertial_loads(b, M) + frame_lift_loads(b, M)
    K_slip, C_slip, L_slip = slip_terms(b) if slip else (np.zeros_like(K), np.zeros_like(C), 0.0)
    L = L + L_slip
    K_geo, C_geo = np.zeros_like(K), np.zeros_like(C)
    if geometric:
        K_tire, L_tire = tire_terms(b, nominal, side_preload)
        K_bush, C_bush, L_bush = bushing_terms(b)
        K_geo, C_geo, L = K_tire + K_bush, C_bush, L + L_tire + L_bush
    # wind on the car body: unit gains into its y, z, roll, pitch, yaw rows
    for key, dof in zip(WIND_INPUTS, (_Y, _Z, _TX, _TY, _TZ), strict=True):
        L[dof, b.w(f"wind/{key}")] = 1.0
    J_d, G_d, G_dr = damper_rows(b)
    return ReducedModel(params=nominal, speed=V, M=M, K_elastic=K, C_elastic=C, K_slip=K_slip,
                        C_slip=C_slip, K_geometric=K_geo, C_geometric=C_geo, H=-J_d.T, L=L,
                        J_damper=J_d, G_damper=G_d, G_damper_rate=G_dr, elements=elements,
                        geometric=geometric)


def accelerometer_rows(model: ReducedModel):
    """The car floor's accelerometers as rows of the model's accelerations.

    The site acceleration of each accelerometer (``names.ACCELEROMETERS``: x = Lx1, 0,
    -Lx2 on the centreline, floor_height - body_cog_height below the COG) along the track
    frame's y and z, from q'' = A[n:] x + B[n:] [u, w] of the small-angle rigid body:
    y'' + psi'' x - phi'' z (lateral) and z'' - theta'' x (vertical). Neither the moving
    frame's own specific force (inputs ``car_body/accel_y``, ``accel_z``) nor gravity is in
    them: a reading adds those (``reduced.vehicle``; the H-infinity plant,
    ``controllers.hinf_design``).

    Parameters
    ----------
    model : ReducedModel
        The 15-DOF model.

    Returns
    -------
    (Cx, Du, Dw) : numpy.ndarray
        (6, 2 n) state, (6, 6) damper-tension and (6, n_w) disturbance rows; rows front y,
        front z, centre y, centre z, rear y, rear z [m/s^2].
    """
    A, B = model.matrices()[:2]
    n = N_DOF
    z, y, yaw, pitch, roll = range(5)  # car-body DOFs (eq. 2.49 order)
    g = model.params.geometry
    z_site = g.floor_height - g.body_cog_height  # accelerometers, below the body COG
    rows = []
    for x_site in (g.Lx1, 0.0, -g.Lx2):
        for parts in (((y, 1.0), (yaw, x_site), (roll, -z_site)), ((z, 1.0), (pitch, -x_site))):
            rows.append((sum(f * A[n + d] for d, f in parts), sum(f * B[n + d] for d, f in parts)))
    Cx = np.array([r[0] for r in rows])
    Bu = np.array([r[1] for r in rows])
    return Cx, Bu[:, :6], Bu[:, 6:]
