"""Drive the truck over a road profile: steady state in, profile, steady state out.

``simulate(profile, speed_kmh=100)`` solves the truck's steady state at that
speed on a smooth road, starts it there on a smooth approach a few metres
before the profile, drives it across both tracks of the profile with a cruise
control and a straight-line steering controller, and keeps going on a smooth
exit until the body motions have died out. It returns a :class:`TruckResult`.

Model (see :mod:`roadlib.truck.model` for the tree, :mod:`roadlib.truck.ring`
for the article's rigid-ring tyre, the default, and :mod:`roadlib.truck.tyre`
for the point tyre kept for comparison, ``simulate(..., tyre="point")``):

* Rigid-body dynamics by Pinocchio's articulated-body algorithm (mass matrix,
  Coriolis, gyroscopic and gravity terms exact for the 45-DoF tree).
* Springs and dampers of suspensions, mounts and seats act along joint
  coordinates (exact for the joints; mounts linear in small rotations).
* The points where tyres, drag and parasitic losses act are tracked with the
  kinematics linearised at the steady-state configuration,
  ``p(q) = p0 + J0 (q - q0)`` (``J0`` from Pinocchio's frame Jacobians), and
  the forces are applied through ``J0^T`` plus the symmetric first-order
  correction ``d(J(q)^T F0)/dq`` for the large steady forces ``F0`` (the
  weight on the tyres): without it the lever arms of the weight would not
  follow the body's roll and the truck would be falsely unstable in roll.
  The neglected terms are of second order: contact heights agree with
  Pinocchio's exact kinematics within 0.3 mm on a rough road (IRI ~3.5), seat
  accelerations within 2 % (tests). Being a consistent linearisation, it keeps
  the energy balance exact. The tree itself is nonlinear (the truck travels
  1 km); tyre forces act along and across the wheel plane (body yaw, steer).
* Cruise control: ``F = F_ss + Kp e + Ki int(e)`` on the frame's speed error,
  the same torque ``F R / 8`` on each of the 8 drive tyres (4 hubs carrying
  a dual pair each), limited to 274 kW at the wheels, never negative (no
  engine braking). ``F_ss`` is the smooth-road steady resistance.
* Steering: pure-pursuit preview of the straight line at
  ``steering.lookahead_distance`` (a moment-by-moment driver model, Blundell
  and Harty 2004); the front tyres' slip angle includes the steer angle.
* Aerodynamic drag ``rho Cd A v |v| / 2`` split 55 % on the cab, 45 % on the
  semitrailer; constant parasitic force per axle; rolling resistance per tyre
  as a moment ``C_r F_z R`` on its wheel (or ring) against its rotation, so
  that the tread carries the resisting force (free-rolling tyres ``-C_r F_z``).
* Ring tyre: the 22 rings' in-plane states (offset from the wheel centre and
  rotation against the wheel) are integrated beside the tree on the same
  leapfrog half steps; their forces on the wheels enter the generalised
  forces through the wheel-centre and wheel-rotation Jacobian rows. The road
  under a ring is the raw profile enveloped by the tyre's tandem cams, read
  with a quadratic B-spline (continuous slope), so that a step of the
  integrator that crosses road samples sees no slope jump.
* Integration: leapfrog (symplectic Euler: velocity, then position with the
  new velocity) at ``simulation.time_step`` (1 ms), with every force
  evaluated at the velocity of the step's own instant, ``v(t_k) = v(t_k -
  dt/2) + a(t_k - dt) dt / 2``, instead of the half-step-old leapfrog
  velocity: that makes the dampers second-order accurate (plain symplectic
  Euler at 2 ms put the seat Wk r.m.s. 1.5 % high). Output at every step
  (1000 Hz); the velocities recorded are those of the output instants.
  Halving the step changes every impact of :func:`roadlib.impacts.summarize`
  by less than 0.01 % (the eq. 5 distances by at most their sampling
  resolution, one sample of ``V dt`` per threshold crossing) and the drive
  work by 0.03 % of the vibration losses (``tests/test_truck.py``).
* Energy bookkeeping: each force's power is the force of the step times the
  mean of the leapfrog velocities before and after it, so the works add up
  to the kinetic-energy change exactly (constant mass matrix); the springs'
  work is booked as the change of their potential energy, which the
  leapfrog matches only to second order in each step (up to ~25 J a step
  on a rough road, 1 ms) but which telescopes over a run: a 300 m rough run
  closes to 0.05 % of its vibration losses (``energy_terms()["residual"]``)
  with the point tyre; with the ring tyre 0.1-2 % (the cams' envelope has
  corners over sharp road features, and the ring states' energies are
  booked the same way; measured on 300 m class-B to C roads).
* Engine: everything in a step but Pinocchio's ABA (forces, tread and ring
  updates, leapfrog, controllers, the ring's energy terms) is one call of
  the Numba-compiled :mod:`roadlib.truck.kernel`; ``engine="numpy"`` runs the
  numpy reference it reproduces at rounding level (tests), 2-4x slower.

End stops: each suspension side meets a bump/rebound stop 80 mm from its
static position (Kraz force-deflection curve, elastic) and each seat an
energy-absorbing end-stop bumper 50 mm from its ride position (elastic +
damping that never pulls); both are included in the energy bookkeeping.

Simplifications worth knowing: no leaf-spring interleaf friction, linear
dampers, no fifth-wheel roll stiffness (a spherical joint, as in the
article), occupants are rigid masses on vertical seat suspensions, the
seat/back/feet accelerations are resolved in the steady-state body axes (the
milliradian rotations enter through the gravity tilt only), the ring tyre has
in-plane ring states only (no ring camber, yaw or lateral translation: the
lateral tread force acts on the wheel as with the point tyre) and a massless
patch; :mod:`roadlib.truck.modes` linearises the truck with the point tyre.

Road input: each track is shifted to start at zero (the truck enters from a
flat approach without a step; a constant left-right offset would only tilt
it) and extended by its first and last values before and after the profile;
profiles coarser than 25 mm are linearly resampled to 25 mm. The point tyre
reads the track averaged over ``tyre.envelope_length`` (0.25 m); the ring
tyre reads the raw track through its cams.

``result.signals`` columns (SI units, index = time in s):

``frame_x``, ``frame_y``, ``frame_z``, ``frame_vx``
    Tractor frame reference point (above the front axle at wheel-centre
    height in the design state): position along the road relative to the
    profile start, lateral, elevation (m); forward speed (m/s).
``frame_pitch``, ``frame_roll``, ``frame_yaw``, ``trailer_pitch``, ``trailer_roll``
    rad (trailer angles relative to the tractor frame).
``com_x``, ``com_z``, ``com_vx``
    Centre of mass of the whole truck (Pinocchio's ``centerOfMass``): position
    along the road (same origin as ``frame_x``), elevation (m) and forward
    speed (m/s); eq. (1)-(3) use ``com_z`` and ``com_vx``.
``cab_x``, ``cab_vx``
    Cab centre of mass, m and m/s. ``front_axle_x``: front axle centre along
    the profile, m (negative before the profile).
``drive_torque_{tyre}``, ``drive_omega_{tyre}``
    Torque applied to each of the 8 drive tyres (``2LO`` ... ``3RO``), N m,
    and its angular speed, rad/s (duals share a hub).
``{occ}_seat_ax, _ay, _az``
    What a triaxial seat-pad accelerometer of ``driver`` / ``passenger``
    records in the seat axes (x forward, y left, z up), as ISO 2631-1
    measurements do: the specific force ``a - g`` of the seat surface, so x
    and y include the tilt of gravity ``g theta`` as the body pitches and
    rolls (measured on a 300 m class-C road: driver seat y Wd r.m.s. +32 %,
    x +7 % over the kinematic acceleration alone), minus its
    constant smooth-road value (1 g on z), which the weightings remove and
    which would only start their filters with a step; m/s^2.
``{occ}_seat_rx, _ry, _rz``
    Angular acceleration of the seat (roll, pitch, yaw), rad/s^2.
``{occ}_back_ax, _ay, _az``
    Backrest contact point, the same accelerometer quantity, m/s^2.
``{occ}_feet_ax, _ay, _az``
    Cab floor under the feet, the same accelerometer quantity, m/s^2.
``drive_torque_total``, ``steer_angle``
    Sum of the 8 drive torques, N m; front-wheel steer angle, rad.
``power_drive``
    Sum of torque x angular speed of the 8 drive tyres, W (eq. 1's integrand).
``power_drag``, ``power_rolling``, ``power_parasitic``
    Power taken by aerodynamic drag, rolling resistance and parasitic losses, W.
``power_suspension_damping``, ``power_mount_damping``
    Power dissipated by the six axles' dampers, and by the cab, engine,
    radiator and seat dampers, W.
``power_tyre_damping``, ``power_slip``
    Tyre damping (point tyre: radial; ring tyre: the sidewall's translational
    and torsional dampers and the patch's residual damper) and tread
    (longitudinal + lateral slip) dissipation, W. ``power_rolling`` is the
    rolling moments' dissipation.
``kinetic_energy``, ``potential_energy``
    Of the whole model, rings included, J (potential: gravity + springs +
    tyre, sidewall and tread deflections, relative to an arbitrary constant).

References
----------
.. [1] Gagnon, L., Dore, G. and Richard, M. J., sections 2.1-2.2.1.
.. [2] Pacejka, H. B. (2006). Tyre and Vehicle Dynamics, 2nd ed.
.. [3] Blundell, M. and Harty, D. (2004). The Multibody Systems Approach to
   Vehicle Dynamics, ch. 7 (driver models).
.. [4] Hairer, E., Lubich, C. and Wanner, G. (2006). Geometric Numerical
   Integration, 2nd ed. (symplectic Euler, leapfrog).
"""
from __future__ import annotations

import copy
import dataclasses
import sys
import time as _time
import types
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import pinocchio as pin

from .._checks import positive_number
from . import kernel
from ._sparse import Sparse
from ._tyre_powers import point_tyre_powers
from .articulated import Dynamics
from .kinematics import Tree, energy_and_centre_of_mass
from .model import DRIVE_AXLES, TYRE_NAMES, TruckModel, build_model, contact_jacobians
from .parameters import DEFAULT_TYRE, TYRES, TruckParameters, default_parameters
from .ring import RingTyre, ring_forces
from .tyre import RoadTable, normal_force, smooth_lookup

__all__ = ["simulate", "steady_state", "TruckResult", "TruckSimulationError"]

OCCUPANTS = ("driver", "passenger")
#: The power columns of a run (``power_<term>``, W): the drive and every loss.
ENERGY_TERMS = ("drive", "drag", "rolling", "parasitic", "suspension_damping", "mount_damping",
                "tyre_damping", "slip")
DRIVE_TYRES = tuple(n for n in TYRE_NAMES if int(n[0]) in DRIVE_AXLES)
ENGINES = ("compiled", "numpy")
_NON_VIBRATING = ("frame_x", "frame_y", "frame_yaw", "trailer_yaw")

_MODEL_CACHE: dict = {}
#: Steepest road grade (rise over run across the steering wheelbase) the model
#: takes: its kinematics are linearised about a level road, and no road a
#: loaded 43 t truck can climb is this steep. Mostly catches elevations in
#: the wrong unit (mm or um read as m).
MAX_GRADE = 0.3


class TruckSimulationError(RuntimeError):
    """A run diverged or lost the road; says when, where and why.

    Attributes
    ----------
    time : float
        Simulated time, s.
    position : float
        Front-axle position along the profile, m.
    reason : str
    """

    def __init__(self, reason, time, position, profile_name=""):
        self.reason = reason
        self.time = float(time)
        self.position = float(position)
        self.profile_name = profile_name
        name = f"profile {profile_name!r}: " if profile_name else ""
        super().__init__(f"{name}truck simulation failed at t = {self.time:.3f} s, front axle at "
                         f"x = {self.position:.2f} m on the profile: {reason}")


@dataclass
class TruckResult:
    """Outcome of :func:`simulate` (see the module docstring for columns).

    Attributes
    ----------
    time : ndarray
        s, uniform at ``fs``.
    fs : float
        Output rate, Hz.
    tyre_names : tuple of str
    tyre_normal_forces : DataFrame
        N, index = time, one column per tyre.
    static_tyre_normal_forces : Series
        Smooth-road steady-state normal force of each tyre at this speed, N.
    total_mass : float
        kg.
    profile_length, speed_kmh, profile_entry_time, profile_exit_time : float
        m, km/h, s (front axle at the profile start), s (last axle at its end).
    signals : DataFrame
    profile_name : str
    wall_time : float
        s spent in the time loop.
    """

    time: np.ndarray
    fs: float
    tyre_names: tuple
    tyre_normal_forces: pd.DataFrame
    static_tyre_normal_forces: pd.Series
    total_mass: float
    profile_length: float
    speed_kmh: float
    profile_entry_time: float
    profile_exit_time: float
    signals: pd.DataFrame
    profile_name: str = ""
    wall_time: float = 0.0
    info: dict = field(default_factory=dict)

    def cumulative_energy(self, rate_hz: float = 20.0) -> pd.DataFrame:
        """Cumulative work of each power column and the energy gains from the run's start.

        Parameters
        ----------
        rate_hz : float
            Output sample rate, Hz (cumulative energies are smooth).

        Returns
        -------
        DataFrame
            Index ``time_s``; columns ``drive``, ``drag``, ``rolling``,
            ``parasitic``, ``suspension_damping``, ``mount_damping``,
            ``tyre_damping``, ``slip`` (J), ``kinetic_gain``,
            ``potential_gain`` (J) and ``residual`` = drive - all the others.
        """
        s = self.signals
        dt = 1.0 / self.fs
        out = pd.DataFrame({t: np.cumsum(s[f"power_{t}"].to_numpy()) * dt for t in ENERGY_TERMS},
                           index=pd.Index(self.time, name="time_s"))
        out["kinetic_gain"] = s["kinetic_energy"].to_numpy() - s["kinetic_energy"].iloc[0]
        out["potential_gain"] = s["potential_energy"].to_numpy() - s["potential_energy"].iloc[0]
        out["residual"] = out["drive"] - out.drop(columns="drive").sum(axis=1)
        return out.iloc[::max(1, int(round(self.fs / rate_hz)))]

    def energy_terms(self, start: float | None = None, end: float | None = None) -> pd.Series:
        """Work of each power column and the energy changes between two times.

        Parameters
        ----------
        start, end : float, optional
            s; default the profile entry and exit times.

        Returns
        -------
        Series
            ``drive``, ``drag``, ``rolling``, ``parasitic``,
            ``suspension_damping``, ``mount_damping``, ``tyre_damping``,
            ``slip`` (J, rectangle rule of the per-step powers, exact for the
            integrator), ``delta_kinetic``, ``delta_potential`` (J) and
            ``residual`` = drive - everything else.
        """
        t0 = self.profile_entry_time if start is None else start
        t1 = self.profile_exit_time if end is None else end
        if not (np.isfinite(t0) and np.isfinite(t1) and self.time[0] <= t0 <= t1 <= self.time[-1]):
            raise ValueError(f"energy window [{t0}, {t1}] s is not inside the run [0, {self.time[-1]}] s "
                             "(did the run end before the truck left the profile?)")
        i0 = int(np.searchsorted(self.time, t0))
        i1 = min(int(np.searchsorted(self.time, t1)), self.time.size - 1)
        dt = 1.0 / self.fs
        s = self.signals
        out = {}
        for name in ENERGY_TERMS:
            out[name] = float(s[f"power_{name}"].to_numpy()[i0:i1].sum() * dt)
        out["delta_kinetic"] = float(s["kinetic_energy"].iloc[i1] - s["kinetic_energy"].iloc[i0])
        out["delta_potential"] = float(s["potential_energy"].iloc[i1] - s["potential_energy"].iloc[i0])
        out["residual"] = out["drive"] - sum(v for k, v in out.items() if k != "drive")
        return pd.Series(out)


def _params_key(params):
    """Content key of a parameter set: equal files share one built model."""
    return (str(params.path), repr([(k, params[k]) for k in sorted(params.keys())]))


def _get_model(params, tyre="point"):
    key = (_params_key(params), tyre)
    model = _MODEL_CACHE.get(key)
    if model is None:
        if len(_MODEL_CACHE) >= 4:
            _MODEL_CACHE.pop(next(iter(_MODEL_CACHE)))
        model = build_model(params, tyre)
        _MODEL_CACHE[key] = model
    return model


_LINEAR_CACHE: dict = {}


def _linearised(tm, speed_kmh):
    """Steady state and the force model linearised there (cached per model and speed)."""
    key = (id(tm), float(speed_kmh))
    hit = _LINEAR_CACHE.get(key)
    if hit is None or hit[0] is not tm:
        if len(_LINEAR_CACHE) >= 8:
            _LINEAR_CACHE.pop(next(iter(_LINEAR_CACHE)))
        ss = steady_state(tm.params, speed_kmh, tm)
        f = _Forces(tm)
        f.linearise(ss["q"])
        f.set_geometric_stiffness(ss["F"])
        hit = (tm, ss, f)
        _LINEAR_CACHE[key] = hit
    _, ss, template = hit
    f = copy.copy(template)  # fresh per-run arrays for everything a run shifts or writes
    for name in ("q_op", "p0", "axle_x0", "centre_x0", "_F", "b_eff"):
        setattr(f, name, getattr(template, name).copy())
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in ss.items()}, f


class _Forces:
    """Generalised forces of the truck, linearised contact kinematics at q_op."""

    def __init__(self, tm: TruckModel):
        p = tm.params
        self.tm = tm
        self.model = tm.model
        self.nv = tm.nv
        self.n = len(TYRE_NAMES)
        self.k = p["tyre.vertical_stiffness"]
        self.c = p["tyre.vertical_damping"]
        self.R = p["tyre.rolling_radius"]
        self.r_off = p["tyre.free_radius"] - self.R
        self.kx = p["tyre.slip_stiffness"] / p["tyre.longitudinal_relaxation"]
        self.ky = p["tyre.cornering_stiffness"] / p["tyre.lateral_relaxation"]
        self.sigx = p["tyre.longitudinal_relaxation"]
        self.sigy = p["tyre.lateral_relaxation"]
        self.mu = p["tyre.friction"]
        self.cr = p["tyre.rolling_resistance"]
        self.ring = tm.tyre == "ring"
        self.rt = RingTyre.from_params(p) if self.ring else None
        if self.ring:  # the ring's tread: the patch's own longitudinal stiffness, C / sigma_patch
            self.sigx = self.rt.relaxation_length
            self.kx = p["tyre.slip_stiffness"] / self.sigx
        self.drag_coef = 0.5 * p["aero.air_density"] * p["aero.drag_area"]
        self.gravity_world = np.array([0.0, 0.0, -p["vehicle.gravity"]])
        self.cab_share = p["aero.cab_share"]
        self.f_par = p["losses.parasitic_force_per_axle"]
        self.front = (tm.tyre_axle == 1).astype(float)
        self.is_trailer = (tm.tyre_axle >= 4).astype(float)
        self.iyaw = tm.dof["frame_yaw"]
        self.itrailer_yaw = tm.dof["trailer_yaw"]
        self.track_offset = None
        self.K = tm.stiffness
        self.C = tm.damping
        self.b0 = tm.preload + tm.stiffness @ tm.q_design
        hubs = [tm.dof[f"spin{a}{s}"] for a in DRIVE_AXLES for s in "LR"]
        self.drive_hubs = np.array(hubs)
        self.axle_tyres = np.array([[1.0 if a == ax else 0.0 for a in tm.tyre_axle] for ax in range(1, 7)])
        # end stops: 12 suspension sides (bump and rebound) and 2 seats, measured from the design position
        rows = []
        for a in range(1, 7):
            ys = p["suspension.spring_y"][a - 1]
            for sign in (1.0, -1.0):
                r = np.zeros(self.nv)
                r[tm.dof[f"axle{a}_z"]] = 1.0
                r[tm.dof[f"axle{a}_roll"]] = sign * ys
                rows.append(r)
        for occ in ("driver", "passenger"):
            r = np.zeros(self.nv)
            r[tm.dof[f"{occ}_z"]] = 1.0
            rows.append(r)
        self.B_stop = np.array(rows)
        self.d_stop = self.B_stop @ tm.q_design
        self.gap = np.array([p["suspension.bump_stop_clearance"]] * 12 + [p["seat.stroke_clearance"]] * 2)
        self.stop_d = np.asarray(p["suspension.bump_stop_deflection"], float)
        self.stop_f = np.asarray(p["suspension.bump_stop_force"], float)
        self.stop_slope = (self.stop_f[-1] - self.stop_f[-2]) / (self.stop_d[-1] - self.stop_d[-2])
        self.stop_e = np.concatenate([[0.0], np.cumsum(0.5 * (self.stop_f[1:] + self.stop_f[:-1])
                                                       * np.diff(self.stop_d))])
        self.seat_stop_k = p["seat.end_stop_stiffness"]
        self.stop_c = np.array([0.0] * 12 + [p["seat.end_stop_damping"]] * 2)

    def sparse(self, name):
        """A constant matrix of this force model or its truck (``B_stop``, ``damping_suspension`` ...) as
        :class:`roadlib.truck._sparse.Sparse`, made once (copies of the model share it)."""
        A = getattr(self, name) if name in self.__dict__ else getattr(self.tm, name)
        cache = self.__dict__.setdefault("_sparse", {})
        key = (name, id(A))  # (a replaced matrix gets a new entry)
        if key not in cache:
            cache[key] = Sparse(A)
        return cache[key]

    def stop_forces(self, d, d_rate):
        """End-stop force along each row's penetration (N, >= 0) and its elastic part.

        ``d`` are row deflections from the design position (m), ``d_rate``
        their rates (m/s); the damping part acts only while engaged and never pulls.
        """
        sign = np.sign(d)
        excess = np.maximum(np.abs(d) - self.gap, 0.0)
        elastic = self.stop_force(excess)
        force = np.where(excess > 0.0, np.maximum(elastic + self.stop_c * sign * d_rate, 0.0), 0.0)
        return force, elastic, sign, excess

    def stop_force(self, excess):
        """End-stop force magnitudes (N) for penetrations ``excess`` (m, >= 0), rows as ``B_stop``."""
        sus = excess[..., :12]
        f_sus = np.interp(sus, self.stop_d, self.stop_f) + np.maximum(sus - self.stop_d[-1], 0.0) * self.stop_slope
        return np.concatenate([f_sus, self.seat_stop_k * excess[..., 12:]], axis=-1)

    def stop_energy(self, excess):
        """Elastic energy (J) stored in the end stops, summed over the last axis."""
        sus = np.minimum(excess[..., :12], self.stop_d[-1])
        i = np.clip(np.searchsorted(self.stop_d, sus, side="right") - 1, 0, len(self.stop_d) - 2)
        dd = sus - self.stop_d[i]
        slope = (self.stop_f[i + 1] - self.stop_f[i]) / (self.stop_d[i + 1] - self.stop_d[i])
        e = self.stop_e[i] + self.stop_f[i] * dd + 0.5 * slope * dd * dd
        beyond = np.maximum(excess[..., :12] - self.stop_d[-1], 0.0)
        e = e + self.stop_f[-1] * beyond + 0.5 * self.stop_slope * beyond * beyond
        return e.sum(axis=-1) + 0.5 * self.seat_stop_k * (excess[..., 12:] ** 2).sum(axis=-1)

    def _rows(self, q):
        """Force rows ``G`` (blocks of n = 22 rows unless noted) and contact positions at q.

        Blocks: 0 x of the contact point (point tyre) or of the wheel centre
        (ring tyre); 1 x of the wheel's material point at the contact (tread
        force of the point tyre; unused by the ring); 2 y and 3 z of the
        contact point; 4 the wheel's absolute rotation about its axle (spin
        plus the body's pitch: rolling moment, ring torsion); then the two
        drag points and the six axle centres (x).
        """
        tm = self.tm
        fr = tm.frames
        ids = list(fr["contact"]) + [fr["drag_cab"], fr["drag_trailer"]] + list(fr["axle"]) + list(fr["centre"])
        J, pos = contact_jacobians(self.model, q, ids, angular=True)
        n = self.n
        Jc = J[:n]
        Jx = Jc[:, 0, :].copy()
        Jxm = Jx.copy()
        Jxm[np.arange(n), tm.tyre_spin] -= self.R  # material point of the wheel at the contact
        Jrot = Jc[:, 4, :].copy()  # angular velocity about y of the axle body ...
        Jrot[np.arange(n), tm.tyre_spin] += 1.0  # ... plus the spin
        block0 = J[n + 8:, 0, :] if self.ring else Jx
        G = np.vstack([block0, Jxm, Jc[:, 1, :], Jc[:, 2, :], Jrot, J[n, 0, :][None], J[n + 1, 0, :][None],
                       J[n + 2:n + 8, 0, :]])
        return G, Jx, Jc[:, 2, :], pos

    def linearise(self, q_op):
        """Jacobian rows and positions of all force points at q_op."""
        n = self.n
        G, Jx, Jz, pos = self._rows(q_op)
        self.q_op = q_op.copy()
        self.G = np.ascontiguousarray(G)
        self.Gt = np.ascontiguousarray(G.T)
        H = np.zeros((n, self.nv))  # yaw of each wheel plane (without steer)
        H[:, self.iyaw] = 1.0
        H[:, self.itrailer_yaw] = self.is_trailer
        self.Gpos = np.ascontiguousarray(np.vstack([Jx, Jz, H]))
        self.p0 = np.concatenate([pos[:n, 0], pos[:n, 2], H @ q_op])
        self._F = np.zeros(G.shape[0])
        self._zeros = np.zeros(n)
        self.axle_x0 = pos[n + 2:n + 8, 0]
        self.centre_x0 = pos[n + 8:, 0]
        self.i_drag = 5 * n  # first row after the tyre blocks
        self.geometric = np.zeros((self.nv, self.nv))
        self.K_eff = self.K
        self.b_eff = self.b0

    def set_geometric_stiffness(self, F0):
        """Add d(J(q)^T F0)/dq at q_op: the first-order change of the force directions' lever arms.

        With the point forces applied through the constant ``J0^T``, the
        large steady forces (the truck's weight on the tyres) would lose the
        first-order moment change that a rotation of the body gives them;
        this symmetric matrix (a Hessian of ``F0 . p(q)``) restores it.
        """
        h = 1e-6
        base = self.Gt @ F0
        Kg = np.zeros((self.nv, self.nv))
        for j in range(self.nv):
            if self.tm.dof_names[j] in ("frame_x", "frame_y", "frame_z") or self.tm.dof_names[j].startswith("spin"):
                continue
            qp = self.q_op.copy()
            qp[j] += h
            Kg[:, j] = (self._rows(qp)[0].T @ F0 - base) / h
        self.geometric = 0.5 * (Kg + Kg.T)
        self.K_eff = self.K - self.geometric
        self.b_eff = self.b0 - self.geometric @ self.q_op

    def heading(self, q, steer):
        """Yaw angle of each tyre's wheel plane, rad."""
        return q[self.iyaw] + self.is_trailer * q[self.itrailer_yaw] + self.front * steer

    def evaluate(self, q, v, ux, uy, t_hub, steer, road, ring=None):
        """Generalised force vector and the contact quantities at (q, v).

        Returns ``Q`` (nv), the point-force vector ``F`` (rows of ``G``), ``G v``,
        the normal forces, tyre deflections and enveloped road slopes (22 each),
        the wheel-plane yaw angles and, for the ring tyre (``ring`` = its six
        state arrays ``u_x, u_z, phi, v_x, v_z, omega``), the dict of
        :func:`roadlib.truck.ring.ring_forces` (else None).
        """
        if self.ring:
            return self._evaluate_ring(q, v, ux, uy, t_hub, steer, road, ring)
        n = self.n
        pos = self.p0 + self.Gpos @ (q - self.q_op)
        gv = self.G @ v
        vx = gv[:n]
        if road is None:
            h = self._zeros
            s = self._zeros
        else:  # inline RoadTable.lookup without its bounds check (done by the caller)
            fi = (pos[:n] - road.x0) * road.inv_dx
            i = fi.astype(np.intp)
            w = fi - i
            j = i + self.track_offset
            h = road.height[j] + w * road.dheight[j]
            s = road.slope[j]
        delta = h - pos[n:2 * n] + self.r_off
        fz = np.maximum(self.k * delta + self.c * (s * vx - gv[3 * n:4 * n]), 0.0)
        fz *= delta > 0.0
        F = self._F
        fxs = self.kx * ux
        fy_t = self.ky * uy
        fx_t = -s * fz
        # tyre forces act along / across the wheel plane (body yaw + steer), small angles
        psi = pos[2 * n:] + self.front * steer
        F[:n] = fx_t - fy_t * psi
        F[n:2 * n] = fxs
        F[2 * n:3 * n] = fy_t + (fx_t + fxs) * psi
        F[3 * n:4 * n] = fz
        # rolling resistance: a moment on the wheel against its rotation (the normal
        # pressure's forward offset); the tread then carries the resisting force
        F[4 * n:5 * n] = -self.cr * self.R * fz * np.sign(gv[4 * n:5 * n])
        return self._finish(q, v, F, gv, t_hub) + (fz, delta, s, psi, None)

    def _finish(self, q, v, F, gv, t_hub):
        """Fill the drag and parasitic rows of F; the generalised forces with springs, dampers, stops."""
        i = self.i_drag
        v0 = v[0]
        drag = self.drag_coef * v0 * abs(v0)
        F[i] = -self.cab_share * drag
        F[i + 1] = -(1.0 - self.cab_share) * drag
        F[i + 2:] = -self.f_par * np.sign(gv[i + 2:])
        Q = self.Gt @ F + self.b_eff - self.K_eff @ q - self.C @ v
        Q[self.drive_hubs] += t_hub
        d = self.B_stop @ q - self.d_stop
        if (np.abs(d) - self.gap).max() > 0.0:
            force, _, sign, _ = self.stop_forces(d, self.B_stop @ v)
            Q -= self.B_stop.T @ (sign * force)
        return Q, F, gv

    def _evaluate_ring(self, q, v, ux, uy, t_hub, steer, road, ring):
        n = self.n
        u_x, u_z, phi, r_vx, r_vz, r_om = ring
        pos = self.p0 + self.Gpos @ (q - self.q_op)
        gv = self.G @ v
        x_patch = pos[:n] + u_x
        if road is None:
            h = self._zeros
            s = self._zeros
        else:  # a road with continuous slope: steps that cross samples see no slope jumps
            h, s = smooth_lookup(road, x_patch, self.track_offset)
        rf = ring_forces(self.rt, u_x, u_z, phi, r_vx, r_vz, r_om, gv[:n], gv[3 * n:4 * n], gv[4 * n:5 * n],
                         ux, h, s, pos[n:2 * n])
        F = self._F
        fy_t = self.ky * uy
        psi = pos[2 * n:] + self.front * steer
        F[:n] = rf["wheel_fx"] - fy_t * psi
        F[n:2 * n] = 0.0
        F[2 * n:3 * n] = fy_t + (rf["tread"] - s * rf["normal"]) * psi
        F[3 * n:4 * n] = rf["wheel_fz"]
        F[4 * n:5 * n] = rf["wheel_torque"]
        delta = h - pos[n:2 * n] + self.r_off  # total tyre compression, for the checks
        return self._finish(q, v, F, gv, t_hub) + (rf["normal"], delta, s, psi, rf)


def steady_state(params: TruckParameters | None = None, speed_kmh: float = 100.0, model: TruckModel | None = None):
    """Solve the truck's steady state on a smooth, flat, level road.

    Parameters
    ----------
    params : TruckParameters, optional
    speed_kmh : float
        Forward speed, km/h (0 gives the static equilibrium at rest).
    model : TruckModel, optional
        A model already built from ``params``.

    Returns
    -------
    dict
        ``q``, ``v`` (configuration and velocity), ``ux`` (tread deflections,
        m), ``tyre_loads`` (N, 22), ``drive_force`` (N, total tractive force),
        ``residual`` (max generalised force residual, N or N m), ``model``.

    Notes
    -----
    Unknowns are every joint coordinate except the ignorable ones (frame x, y,
    yaw, trailer yaw, wheel spins). Forward speed, wheel spin speeds and tread
    deflections follow in closed form from the resistance ``F = rho Cd A v^2 /
    2 + Cr m g + 6 F_par`` carried equally by the 8 drive tyres. Newton's
    method with a finite-difference Jacobian; kinematics exact at each iterate.
    """
    tm = model if model is not None else _get_model(TruckParameters() if params is None else params)
    p = tm.params
    f = _Forces(tm)
    V = speed_kmh / 3.6
    g = p["vehicle.gravity"]
    drive_force = (0.5 * p["aero.air_density"] * p["aero.drag_area"] * V * V
                   + p["tyre.rolling_resistance"] * tm.total_mass * g * (V > 0)
                   + 6 * p["losses.parasitic_force_per_axle"] * (V > 0))
    n = f.n
    drive = np.isin(tm.tyre_axle, DRIVE_AXLES)
    t_hub = drive_force * f.R / len(f.drive_hubs)
    free = [i for name, i in tm.dof.items() if name not in _NON_VIBRATING and not name.startswith("spin")]
    data = tm.model.createData()
    q = tm.q_design.copy()
    zeros = np.zeros(tm.nv)
    cr = p["tyre.rolling_resistance"] * (V > 0)
    fz = tm.static_tyre_loads.copy()
    rt = f.rt

    def states(fz):
        """Tread deflections, spin speeds and ring states carrying the loads ``fz``.

        Every tread carries its tyre's rolling resistance (a moment on the
        wheel, so the tread balances it), the drive tyres their share of the
        drive force as well.
        """
        fx_tyre = np.where(drive, drive_force / drive.sum(), 0.0) - cr * fz
        ux = fx_tyre / f.kx
        omega = (V + V * fx_tyre / p["tyre.slip_stiffness"]) / f.R  # slip: R omega - vx
        vv = np.zeros(tm.nv)
        vv[tm.dof["frame_x"]] = V
        for hub in np.unique(tm.tyre_spin):  # duals share a hub: its mean
            vv[hub] = omega[tm.tyre_spin == hub].mean()
        ring = None  # all but u_z, which depends on the configuration (with_ring_at_rest)
        if rt is not None:
            ring = (fx_tyre / rt.sidewall_x_stiffness,
                    -(f.R * fx_tyre + cr * fz * f.R) / rt.sidewall_torsion_stiffness,
                    np.full(n, V), np.zeros(n), vv[tm.tyre_spin])
        return ux, vv, ring

    def with_ring_at_rest(ring):
        """The ring states with u_z in equilibrium between sidewall and patch at f's q_op."""
        if ring is None:
            return None
        delta = f.r_off - f.p0[n:2 * n]  # tyre compression on the flat road
        u_z = rt.residual_stiffness * delta / (rt.sidewall_z_stiffness + rt.residual_stiffness)
        return (ring[0], u_z, *ring[1:])

    for _ in range(3):  # the loads decide the treads' rolling resistance: two passes settle it
        ux, v, ring = states(fz)

        def residual(qs):
            qq = q.copy()
            qq[free] = qs
            f.linearise(qq)
            Q = f.evaluate(qq, v, ux, np.zeros(n), t_hub, 0.0, None, with_ring_at_rest(ring))[0]
            return (Q - pin.rnea(tm.model, data, qq, v, zeros))[free]

        x = q[free].copy()
        r = residual(x)
        for _ in range(20):
            if np.max(np.abs(r)) < 1e-6:
                break
            Jn = np.empty((len(free), len(free)))
            h = 1e-6
            for j in range(len(free)):
                xp = x.copy()
                xp[j] += h
                Jn[:, j] = (residual(xp) - r) / h
            x = x - np.linalg.solve(Jn, r)
            r = residual(x)
        q[free] = x
        f.linearise(q)
        fz_new = f.evaluate(q, v, ux, np.zeros(n), t_hub, 0.0, None, with_ring_at_rest(ring))[3]
        if np.max(np.abs(fz_new - fz)) < 1e-6 * np.max(fz):
            fz = fz_new
            break
        fz = fz_new
    ux, v, ring = states(fz)
    f.linearise(q)
    ring = with_ring_at_rest(ring)
    Q, F, gv, fz, *_ = f.evaluate(q, v, ux, np.zeros(n), t_hub, 0.0, None, ring)
    full = Q - pin.rnea(tm.model, data, q, v, zeros)
    return dict(q=q, v=v, ux=ux, tyre_loads=fz, drive_force=drive_force, t_hub=t_hub, F=F, ring=ring,
                residual=float(np.max(np.abs(full))), model=tm)


def _road_table(profile, x_start, x_stop, envelope_length, enveloping=None, smooth=False):
    dx = float(profile.dx)
    left = np.asarray(profile.left, float)
    right = np.asarray(profile.right, float)
    if dx > 0.05:  # resample coarse profiles so that the envelope has samples to average
        n_new = int(np.floor(profile.length / 0.025)) + 1
        xs = np.arange(n_new) * 0.025
        left = np.interp(xs, np.arange(left.size) * dx, left)
        right = np.interp(xs, np.arange(right.size) * dx, right)
        dx = 0.025
    m = max(1, int(round(envelope_length / dx)))
    left = left - left[:m].mean()
    right = right - right[:m].mean()
    n_before = int(np.ceil(-x_start / dx)) + 2
    n_after = int(np.ceil((x_stop - (left.size - 1) * dx) / dx)) + 2
    L = np.concatenate([np.full(n_before, left[0]), left, np.full(max(n_after, 2), left[-1])])
    Rt = np.concatenate([np.full(n_before, right[0]), right, np.full(max(n_after, 2), right[-1])])
    return RoadTable(L, Rt, dx, -n_before * dx, envelope_length, enveloping, smooth)


def simulate(profile, speed_kmh: float = 100.0, params: TruckParameters | None = None, *,
             drive: bool = True, approach_m: float | None = None, settle_s: float | None = None,
             max_settle_s: float | None = None, time_step: float | None = None,
             stop_speed_kmh: float | None = None, max_time_s: float | None = None,
             keep_states: bool = False, record_every: int = 1, tyre: str | None = None,
             engine: str = "compiled", on_block=None, block_s: float = 10.0) -> TruckResult:
    """Run the truck over a two-track profile at constant cruise speed.

    Parameters
    ----------
    profile : roadlib.Profile
        Both tracks are used (left track under the left tyres).
    speed_kmh : float
        Cruise (and initial) speed, km/h.
    params : TruckParameters, optional
        Default ``roadlib/data/truck.toml``.
    drive : bool
        False switches the cruise control off (coastdown): no drive torque,
        the truck starts in its steady state at ``speed_kmh`` and rolls out.
    approach_m, settle_s, max_settle_s, time_step : float, optional
        Override ``simulation.*`` parameters (m, s, s, s).
    stop_speed_kmh : float, optional
        End the run when the frame speed falls below this (coastdowns).
    max_time_s : float, optional
        End the run at this time at the latest (otherwise: after the exit
        settling).
    record_every : int
        Keep every n-th step only (long coastdowns); the default keeps all
        (1000 Hz). Keep ``fs >= 400`` Hz for ISO 2631-1 work.
    keep_states : bool
        Keep the joint positions, velocities and accelerations (``q``, ``v``,
        ``a``, arrays of shape (n, 45)) and the linearisation point in
        ``result.info["states"]`` (for checks; ~20 MB for a 1 km run).
    tyre : {"ring", "point"}, optional
        The article's rigid-ring tyre on the raw profile (its road input
        enveloped by the tyre's tandem cams, :mod:`roadlib.truck.ring`), or
        the single contact point on the 0.25 m moving average
        (:mod:`roadlib.truck.tyre`). Default :data:`DEFAULT_TYRE`.
    engine : {"compiled", "numpy"}
        The time loop compiled between the run's checks, the tree's
        dynamics included (:mod:`roadlib.truck.kernel`,
        :mod:`roadlib.truck.articulated`), or the numpy reference it is tested
        against (the same arithmetic outside the dynamics, Pinocchio's
        ``pin.aba`` a step; several times slower, ``benchmarks/bench_truck.py``).
    on_block : callable, optional
        Stream the run instead of keeping it: every ``block_s`` of simulated
        time, ``on_block(block)`` receives a :class:`TruckResult` of that
        span alone (its ``time`` from the run's start; ``profile_entry_time``
        and ``profile_exit_time`` as known at the block's end, nan until the
        axle has crossed; ``info["rear_axle_x"]``, m), and its arrays are then
        dropped, so memory no longer grows with the profile's length
        (:class:`roadlib.impacts.OnlineSummary` reduces the blocks to the
        impacts). The returned result then has no samples (empty ``time``,
        ``signals`` and forces) but the run's entry and exit times.
    block_s : float
        Simulated seconds per block with ``on_block`` (default 10: about
        50 MB of arrays while a block is assembled at 1 kHz).

    Returns
    -------
    TruckResult

    Raises
    ------
    TruckSimulationError
        A road steeper than :data:`MAX_GRADE` over the steering wheelbase
        (before the run); non-finite or runaway states, an axle off the
        ground for longer than ``simulation.airborne_limit``, a suspension
        side travelling past the end of its bump-stop curve, or (with
        ``drive``) the speed falling below half the cruise speed.
    ValueError
        ``speed_kmh`` not a positive finite number.
    roadlib.ProfileError
        Profile too short (< 1 m).

    Examples
    --------
    >>> import numpy as np, roadlib
    >>> from roadlib.truck import simulate
    >>> prof = roadlib.Profile(np.zeros(4001), dx=0.025, name="flat")
    >>> res = simulate(prof)                                  # doctest: +SKIP
    >>> res.tyre_normal_forces.shape[1]                       # doctest: +SKIP
    22
    """
    profile.require_length(1.0, "a truck run")
    p = default_parameters() if params is None else params
    tyre = DEFAULT_TYRE if tyre is None else tyre
    if tyre not in TYRES:
        raise ValueError(f"tyre must be one of {TYRES}, not {tyre!r}")
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, not {engine!r}")
    tm = _get_model(p, tyre)
    dt = float(time_step if time_step is not None else p["simulation.time_step"])
    approach = float(approach_m if approach_m is not None else p["simulation.approach_length"])
    settle = float(settle_s if settle_s is not None else p["simulation.settle_time"])
    max_settle = float(max_settle_s if max_settle_s is not None else p["simulation.max_settle_time"])
    max_settle = max(max_settle, settle)
    V = positive_number(speed_kmh, "speed_kmh", "km/h") / 3.6
    name = getattr(profile, "name", "") or ""
    _check_grade(profile, p["steering.wheelbase"], name)
    ss, f = _linearised(tm, speed_kmh)
    length = float(profile.length)

    # the front axle starts `approach` before the profile; the frame reference is above it
    axle_x0 = f.axle_x0  # axle x in the steady state, frame reference at x = 0
    rear_offset = axle_x0[0] - axle_x0[-1]
    q = ss["q"].copy()
    ix = tm.dof["frame_x"]
    q[ix] += -approach - axle_x0[0]
    f.q_op[ix] = q[ix]
    f.p0[:f.n] += q[ix]
    f.axle_x0 = axle_x0 + q[ix]
    f.centre_x0 = f.centre_x0 + q[ix]
    v = ss["v"].copy()
    t_exit_nominal = (approach + length + rear_offset) / V
    if max_time_s is not None:
        t_end_max = float(max_time_s)
    else:
        t_end_max = t_exit_nominal + max_settle
    n_max = int(np.ceil(t_end_max / dt)) + 1
    every = int(record_every)
    if every < 1:
        raise ValueError("record_every must be a positive integer")
    n_rec = (n_max - 1) // every + 1
    stream = on_block is not None
    if stream and keep_states:
        raise ValueError("keep_states needs the whole run: it cannot be combined with on_block")
    # rows kept in memory: all of them, or (streaming) one block after the
    # `hist` rows of the block before that the end-of-run check looks back on
    hist = 125 // every + 1 if stream else 0
    block_rows = max(1, int(round(positive_number(block_s, "block_s", "s") / (dt * every)))) if stream else n_rec
    block_rows = min(block_rows, n_rec)
    rows = hist + block_rows
    reach = V * t_end_max * (1.3 if drive else 1.0) + 5.0
    ring_on = f.ring
    road = _road_table(profile, f.p0[:f.n].min() - 5.0, f.p0[:f.n].max() + reach,
                       0.0 if ring_on else p["tyre.envelope_length"], f.rt.road if ring_on else None, ring_on)
    f.track_offset = (tm.tyre_side * road.stride).astype(np.intp)

    n = f.n
    nv = tm.nv
    ux = ss["ux"].copy()
    uy = np.zeros(n)
    kx, ky, mu = f.kx, f.ky, f.mu
    rx_rate = 1.0 / f.sigx
    ry_rate = 1.0 / f.sigy
    front = f.front
    Cs, Cm = tm.damping_suspension, tm.damping_mounts
    k_t = f.k
    R = f.R
    drive_hubs = f.drive_hubs
    n_hubs = len(drive_hubs)
    hub0 = int(drive_hubs[0])
    F_ss = ss["drive_force"]
    integ = F_ss if drive else 0.0
    Kp = p["cruise.proportional_gain"]
    Ki = p["cruise.integral_gain"]
    P_max = p["cruise.max_power"]
    L_look = p["steering.lookahead_distance"]
    wb = p["steering.wheelbase"]
    max_steer = p["steering.max_steer"]
    iy, iyaw = tm.dof["frame_y"], tm.dof["frame_yaw"]
    airborne_limit = p["simulation.airborne_limit"]
    A_axle = f.axle_tyres
    vib = np.array([i for nm, i in tm.dof.items() if nm not in _NON_VIBRATING and not nm.startswith("spin")])
    # frame elevation follows the road's grade: judge it through the tyre deflections instead
    vib_pos = np.array([i for i in vib if i != tm.dof["frame_z"]])
    max_compression = 0.25
    stop_speed = None if stop_speed_kmh is None else stop_speed_kmh / 3.6

    q_h_b = np.empty((rows, nv))
    v_h_b = np.empty((rows, nv))
    a_h_b = np.empty((rows, nv))
    ap_h_b = np.empty((rows, nv))  # acceleration of the step before (gives the leapfrog state)
    fz_h_b = np.empty((rows, n))
    ux_h_b = np.empty((rows, n))
    uy_h_b = np.empty((rows, n))
    ctrl_h_b = np.empty((rows, 2))  # total drive torque, steer angle
    clip_h_b = np.zeros(rows)  # tread energy lost at the friction limit, J per step
    if ring_on:
        rt = f.rt
        # ring states, rows u_x, u_z, phi (of t_k), v_x, v_z, omega (leapfrog, of t_k - dt/2)
        ring = np.array(ss["ring"], float)
        ar_prev = np.zeros((3, n))
        G_wheel = np.ascontiguousarray(np.vstack([f.G[:n], f.G[3 * n:4 * n], f.G[4 * n:5 * n]]))
    # per sample, the rings' six states and their accelerations before: the numpy engine books the ring's
    # energy terms from them afterwards, the compiled one as it goes (it keeps them for keep_states only)
    keep_ring_rows = ring_on and (engine != "compiled" or keep_states)
    ring_h_b = np.empty((rows, 9, n) if keep_ring_rows else (rows, 1, 1))

    def views():  # the rows the loop writes into, the block's row 0 first
        return (q_h_b[hist:], v_h_b[hist:], a_h_b[hist:], ap_h_b[hist:], fz_h_b[hist:], ux_h_b[hist:],
                uy_h_b[hist:], ctrl_h_b[hist:], clip_h_b[hist:], ring_h_b[hist:])

    q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h, ring_h = views()
    k0 = 0  # first step of the block in the buffers
    have_hist = 0  # rows of the block before kept in front of it
    crossings = _Crossings(float(profile.length))
    model, data = tm.model, tm.model.createData()
    aba = pin.aba
    air_t = np.zeros(6)
    t_hub = integ * R / n_hubs
    steer = 0.0
    end_step = n_max
    settle_steps = int(round(settle / dt))
    exit_step = int(np.ceil(t_exit_nominal / dt))
    x_lo = road.x0 + 2.0 - (f.p0[:n].min() - f.q_op[ix])  # frame x range keeping every tyre on the table
    x_hi = road.x_end - 2.0 - (f.p0[:n].max() - f.q_op[ix])
    q_ref = ss["q"][vib_pos]
    rate_x = rx_rate * dt
    rate_y = ry_rate * dt
    wall0 = _time.perf_counter()
    hdt = 0.5 * dt
    a_prev = np.zeros(nv)
    k = 0
    compiled = engine == "compiled"
    status = 0
    kernel_rows = None
    if compiled:
        kin = _KernelInputs(f, road, p, dt, V, drive, n_hubs, hub0, iy, iyaw, A_axle, keep_states)
        dyn = _dynamics(tm)
        dyn_arrays = dyn.arrays(dyn.new_scratch())
        a_c = np.zeros(nv)
        ve = v.copy()
        a_prev_c = np.zeros(nv)
        Qc = np.zeros(nv)
        ctl = np.zeros(kernel.N_CTL)
        ctl[kernel.CTL_INTEG] = integ
        ctl[kernel.CTL_HUB] = t_hub
        tw = np.zeros((kernel.N_TW, n))
        scr = np.zeros((kernel.N_SCR, max(nv, 3 * n, len(f.d_stop))))
        ring_c = np.zeros((9, n))
        ring_terms_b = np.empty((rows if ring_on else hist + 1, 7))
        ring_terms_h = ring_terms_b[hist:]
        if ring_on:
            ring_c[:6] = ring
        if not (ring_on and keep_states):  # the ring's energy terms are booked by the kernel
            ring_h = np.empty((1, 9, n))
        F_c = np.zeros_like(f._F)
        gv_c = np.zeros_like(f._F)
        # what the result reads of each recorded step, as the kernel had it (the block's rows only:
        # the end-of-run check looks back on velocities alone)
        gv_h = np.empty((rows - hist, len(gv_c)))
        tyre_h = np.empty((rows - hist, len(kernel.TYRE_ROWS), n))
        args_state = (ve, a_prev_c, Qc, ux, uy, ring_c, ctl, air_t, F_c, gv_c, tw, scr,
                      q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h, ring_h, ring_terms_h, gv_h, tyre_h)
        kernel_rows = (gv_h, tyre_h)
        # the checks below, screened in the compiled loop (kernel.flagged): the same limits
        lim = np.array([max_compression, airborne_limit, x_lo, x_hi, ix, 0.5 * V if drive else -np.inf,
                        -np.inf if stop_speed is None else stop_speed])
        screen = (np.asarray(vib_pos, np.intp), np.ascontiguousarray(q_ref, dtype=float),
                  np.asarray(vib, np.intp), lim)
        hand_back = exit_step + settle_steps if max_time_s is None else n_max + 1  # the end-of-run look
        status = kernel.forces(q, ve, Qc, ux, uy, ring_c, ctl, F_c, gv_c, tw, scr, *kin.forces_args)
    try:
        if status:
            raise IndexError("tyre position outside the road table")
        k = 0
        while k < n_max:
            if k - k0 == block_rows * every:  # streaming: hand the full block on, start the next
                samples = (k - k0) // every
                _stream_block(on_block, crossings, tm, f, road, ss, profile, speed_kmh, dt, every, k0, samples,
                              (q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h),
                              (ring_terms_h if compiled else ring_h) if ring_on else None, ix, name, kernel_rows)
                for buf in (q_h_b, v_h_b, a_h_b, ap_h_b, fz_h_b, ux_h_b, uy_h_b, ctrl_h_b, clip_h_b, ring_h_b):
                    buf[:hist] = buf[samples:samples + hist]
                clip_h_b[hist:] = 0.0
                if compiled and ring_on:
                    ring_terms_b[:hist] = ring_terms_b[samples:samples + hist]
                have_hist = hist
                k0 = k  # (the loop and the kernel write through views of the same buffers)
            kl = k - k0
            if compiled:  # up to the block's end or the run's in one call, unless a check has to act
                stop = min(k0 + block_rows * every - 1, n_max - 1)
                k, status = kernel.run_steps(k, stop, k0, n_max, hand_back, *screen, *dyn_arrays, every, a_c, q, v,
                                             *args_state, *kin.advance_args)
                kr = (k - k0) // every
                vf = v[0]
                delta_max = ctl[kernel.CTL_DMAX]
            else:
                # forces at the velocity of t_k (the leapfrog state v is that of t_k - dt/2)
                ve = v + hdt * a_prev
                if ring_on:
                    r_ve = ring[3:] + hdt * ar_prev
                    Q, F, gv, fz, delta, slope, psi, rf = f.evaluate(q, ve, ux, uy, t_hub, steer, road,
                                                                     (ring[0], ring[1], ring[2], *r_ve))
                else:
                    Q, F, gv, fz, delta, slope, psi, _ = f.evaluate(q, ve, ux, uy, t_hub, steer, road)
                a = aba(model, data, q, ve, Q)
                kr, rem = divmod(kl, every)
                if rem == 0:
                    q_h[kr] = q
                    v_h[kr] = ve
                    a_h[kr] = a
                    ap_h[kr] = a_prev
                    fz_h[kr] = fz
                    ux_h[kr] = ux
                    uy_h[kr] = uy
                    ctrl_h[kr, 0] = t_hub * n_hubs
                    ctrl_h[kr, 1] = steer
                # tread deflections: slip velocities in the wheel plane, relaxation, friction limit
                vx = gv[:n]
                vxabs = np.abs(vx)
                if ring_on:  # the longitudinal tread sits on the ring
                    ux = ux + (dt * -rf["slip_velocity"] - rate_x * np.abs(r_ve[0]) * ux)
                else:
                    ux = ux + (dt * -gv[n:2 * n] - rate_x * vxabs * ux)
                uy = uy + (dt * (psi * vx - gv[2 * n:3 * n]) - rate_y * vxabs * uy)
                fxs = kx * ux
                fys = ky * uy
                fmag2 = fxs * fxs + fys * fys
                lim = mu * fz
                over = fmag2 > lim * lim
                if over.any():
                    scale = np.where(over, lim / np.sqrt(np.where(over, fmag2, 1.0)), 1.0)
                    e_old = 0.5 * (kx * ux * ux + ky * uy * uy)
                    ux = ux * scale
                    uy = uy * scale
                    clip_h[kr] += (e_old - 0.5 * (kx * ux * ux + ky * uy * uy)).sum()
                # advance the multibody state (leapfrog)
                a_prev = a
                v = v + dt * a
                q = q + dt * v
                if ring_on:  # and the rings, on the same half steps
                    if rem == 0:
                        ring_h[kr, :6] = ring
                        ring_h[kr, 6:] = ar_prev
                    ar_prev = rf["acceleration"]
                    ring[3:] += dt * ar_prev
                    gw = G_wheel @ v
                    ring[0] += dt * (ring[3] - gw[:n])
                    ring[1] += dt * (ring[4] - gw[n:2 * n])
                    ring[2] += dt * (ring[5] - gw[2 * n:])
                # controllers
                vf = v[0]
                if drive:
                    err = V - vf
                    integ += Ki * err * dt
                    f_cmd = integ + Kp * err
                    omega = v[hub0]
                    f_lim = P_max / max(omega * R, 1e-3)
                    if f_cmd > f_lim:
                        f_cmd = f_lim
                        integ = min(integ, f_lim)
                    elif f_cmd < 0.0:
                        f_cmd = 0.0
                        integ = max(integ, 0.0)
                    t_hub = f_cmd * R / n_hubs
                steer = 2.0 * wb * (-q[iy] / L_look - q[iyaw]) / L_look
                steer = min(max(steer, -max_steer), max_steer)
                air = (A_axle @ fz) <= 0.0
                air_t = (air_t + dt) * air
                delta_max = delta.max()
            if k % 25 == 0:
                if not (np.isfinite(v).all() and np.isfinite(q).all()):
                    raise _Fail("non-finite state (numerical divergence)")
                dev = np.abs(q[vib_pos] - q_ref)
                if dev.max() > 0.5 or np.abs(v[vib]).max() > 20.0:
                    worst = tm.dof_names[int(vib_pos[np.argmax(dev)])]
                    raise _Fail(f"runaway motion of {worst} (|dq| > 0.5 or |v| > 20)")
                if delta_max > max_compression:
                    worst = int(ctl[kernel.CTL_DARG]) if compiled else int(np.argmax(delta))
                    raise _Fail(f"tyre {TYRE_NAMES[worst]} compressed by more than "
                                f"{max_compression:g} m (bottomed out)")
                if air_t.max() > airborne_limit:
                    raise _Fail(f"axle {int(np.argmax(air_t)) + 1} off the ground for more than "
                                f"{airborne_limit:g} s")
                if not x_lo < q[ix] < x_hi:
                    raise _Fail("a tyre ran off the end of the road table (vehicle moving backwards "
                                "or running longer than planned)")
                if drive and vf < 0.5 * V:
                    raise _Fail(f"speed collapsed to {vf * 3.6:.1f} km/h (cruise {speed_kmh:g} km/h)")
                if stop_speed is not None and vf < stop_speed:
                    end_step = kr + 1
                    break
                if max_time_s is None and k >= exit_step + settle_steps and k % 125 == 0:
                    lo = max(hist + kr - 125 // every, hist - have_hist)
                    if np.abs(v_h_b[lo:hist + kr + 1][:, vib]).max() < 5e-3:
                        end_step = kr + 1
                        break
            if status:  # the kernel's forces of the next step read outside the road table
                raise IndexError("tyre position outside the road table")
            k += 1
        else:
            end_step = n_rec - k0 // every
    except (_Fail, IndexError) as exc:
        # IndexError: a tyre left the road table between two checks (the
        # state ran away faster than the checks every 25 steps could see)
        reason = exc.args[0] if isinstance(exc, _Fail) else (
            "a tyre left the road table (runaway motion between two checks)")
        t = k * dt
        x_front = f.axle_x0[0] + (q[ix] - f.q_op[ix])
        raise TruckSimulationError(reason, t, x_front, name) from None
    wall = _time.perf_counter() - wall0
    ring_in = None
    if ring_on:  # the compiled step booked the ring's energy terms itself
        ring_in = ring_terms_h[:end_step] if compiled else ring_h[:end_step]
    if stream:
        last = _stream_block(on_block, crossings, tm, f, road, ss, profile, speed_kmh, dt, every, k0, end_step,
                             (q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h), ring_in, ix, name, kernel_rows)
        info = dict(last.info, steps=k0 + end_step * every, rear_axle_x=np.empty(0))
        return dataclasses.replace(last, time=last.time[:0], signals=last.signals.iloc[:0],
                                   tyre_normal_forces=last.tyre_normal_forces.iloc[:0], wall_time=wall, info=info)
    _check_suspension_travel(f, q_h[:end_step], dt * every, ix, name)
    result = _assemble_result(tm, f, road, ss, profile, speed_kmh, dt, end_step, q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h,
                              ctrl_h, clip_h, wall, name, every, ring_in, crossings=crossings, kernel_rows=kernel_rows)
    if keep_states:
        result.info["states"] = dict(q=q_h[:end_step], v=v_h[:end_step], a=a_h[:end_step], q_op=f.q_op.copy(),
                                     ux=ux_h[:end_step], uy=uy_h[:end_step], model=tm, forces=f, road=road)
        if ring_on:  # per sample: u_x, u_z, phi, v_x, v_z, omega (leapfrog), accelerations of the step before
            result.info["states"]["ring"] = ring_h[:end_step]
    return result


class _KernelInputs:
    """The constant arguments of :func:`roadlib.truck.kernel.forces` and ``advance`` for one run."""

    def __init__(self, f, road, p, dt, V, drive, n_hubs, hub0, iy, iyaw, A_axle, keep_ring):
        n = f.n
        par = np.zeros(kernel.N_PAR)
        par[kernel.DT], par[kernel.HDT] = dt, 0.5 * dt
        par[kernel.K_T], par[kernel.C_T], par[kernel.R_OFF] = f.k, f.c, f.r_off
        par[kernel.KX], par[kernel.KY], par[kernel.MU], par[kernel.CR], par[kernel.R] = f.kx, f.ky, f.mu, f.cr, f.R
        par[kernel.DRAG], par[kernel.CAB_SHARE], par[kernel.F_PAR] = f.drag_coef, f.cab_share, f.f_par
        par[kernel.RATE_X], par[kernel.RATE_Y] = dt / f.sigx, dt / f.sigy
        par[kernel.V], par[kernel.KI], par[kernel.KP] = V, p["cruise.integral_gain"], p["cruise.proportional_gain"]
        par[kernel.P_MAX] = p["cruise.max_power"]
        par[kernel.WB], par[kernel.L_LOOK] = p["steering.wheelbase"], p["steering.lookahead_distance"]
        par[kernel.MAX_STEER] = p["steering.max_steer"]
        par[kernel.X0], par[kernel.INV_DX] = road.x0, road.inv_dx
        par[kernel.SEAT_STOP_K], par[kernel.STOP_SLOPE] = f.seat_stop_k, f.stop_slope
        par[kernel.INV_SIGX] = 1.0 / f.sigx
        if f.ring:
            rt = f.rt
            if (rt.free_radius - rt.rolling_radius, rt.rolling_radius, rt.rolling_resistance) != (f.r_off, f.R, f.cr):
                raise AssertionError("ring tyre and truck disagree on radii or rolling resistance")
            par[kernel.KSX], par[kernel.CSX] = rt.sidewall_x_stiffness, rt.sidewall_x_damping
            par[kernel.KSZ], par[kernel.CSZ] = rt.sidewall_z_stiffness, rt.sidewall_z_damping
            par[kernel.KST], par[kernel.CST] = rt.sidewall_torsion_stiffness, rt.sidewall_torsion_damping
            par[kernel.KRES], par[kernel.CRES] = rt.residual_stiffness, rt.residual_damping
            par[kernel.KXS] = rt.slip_stiffness / rt.relaxation_length
            par[kernel.M_RING], par[kernel.J_RING], par[kernel.GRAVITY] = rt.ring_mass, rt.ring_spin_inertia, rt.gravity
            if not road.smooth:
                raise AssertionError("the ring tyre reads the smooth (spline) road table")
        road3 = road.table  # height, step and slope rows, or the spline's (the time step knows which)
        ipar = np.zeros(kernel.N_IPAR, dtype=np.intp)
        ipar[kernel.I_N], ipar[kernel.I_DRAG], ipar[kernel.I_HUB0] = n, f.i_drag, hub0
        ipar[kernel.I_IY], ipar[kernel.I_IYAW], ipar[kernel.I_RING] = iy, iyaw, int(f.ring)
        ipar[kernel.I_DRIVE], ipar[kernel.I_NTAB], ipar[kernel.I_NHUBS] = int(drive), road.n, n_hubs
        ipar[kernel.I_KEEP_RING] = int(keep_ring)
        c = np.ascontiguousarray
        G_wheel = np.vstack([f.G[:n], f.G[3 * n:4 * n], f.G[4 * n:5 * n]])
        sp_data, sp_idx, sp_ptr, first = kernel.sparse_bundle([f.G, f.Gt, f.Gpos, f.K_eff, f.C, f.B_stop, G_wheel,
                                                               f.B_stop.T])
        ipar[kernel.I_COL0:] = first
        head = (par, ipar, c(f.drive_hubs, dtype=np.intp), c(f.track_offset, dtype=np.intp), c(f.front, dtype=float),
                sp_data, sp_idx, sp_ptr)
        tail = (c(f.p0), c(f.q_op), c(f.b_eff), c(f.d_stop), c(f.gap, dtype=float), c(f.stop_d), c(f.stop_f),
                c(f.stop_c, dtype=float), c(road3))
        self.forces_args = head + tail
        self.advance_args = head + (c(A_axle, dtype=float),) + tail


class _Fail(Exception):
    pass


def _check_grade(profile, wheelbase, name):
    """Refuse a road steeper than :data:`MAX_GRADE` over the wheelbase."""
    dx = float(profile.dx)
    lag = max(1, int(round(wheelbase / dx)))
    if profile.n <= lag:
        return
    worst, steepest = (0, 0), -1.0
    for side, track in enumerate((profile.left, profile.right)):  # a track at a time: long profiles
        track = np.asarray(track, float)
        grade = np.abs(track[lag:] - track[:-lag]) / (lag * dx)
        i = int(np.argmax(grade))
        if grade[i] > steepest:
            worst, steepest = (side, i), float(grade[i])
        del grade
    if steepest > MAX_GRADE:
        x = worst[1] * dx  # along the profile from its start, as the run's positions
        raise TruckSimulationError(
            f"the road rises or falls by {steepest * 100:.3g} % over the "
            f"{wheelbase:g} m wheelbase ({'left' if worst[0] == 0 else 'right'} "
            f"track, from x = {x:.2f} m); the model takes grades up to "
            f"{MAX_GRADE * 100:g} % (elevations in the wrong unit?)", 0.0, x, name)


class _Crossings:
    """Profile entry and exit times of a run, found block by block.

    Entry: the front axle passing x = 0; exit: the last axle passing the
    profile's end; each linearly interpolated between the samples either
    side (nan until it happens). Fed the whole run at once it is
    ``np.interp`` over the run, as before streaming existed.
    """

    def __init__(self, length):
        self.length = length
        self.entry = float("nan")
        self.exit = float("nan")
        self._last = None  # the previous block's last sample: time, front x, rear x

    def update(self, t, front, rear):
        if not len(t):
            return
        if self._last is not None:
            t, front, rear = (np.concatenate([[a], b]) for a, b in zip(self._last, (t, front, rear)))
        if np.isnan(self.entry) and front[-1] > 0:
            self.entry = float(np.interp(0.0, front, t))
        if np.isnan(self.exit) and rear[-1] > self.length:
            self.exit = float(np.interp(self.length, rear, t))
        self._last = (t[-1], front[-1], rear[-1])


def _stream_block(on_block, crossings, tm, f, road, ss, profile, speed_kmh, dt, every, k0, samples, recorded,
                  ring, ix, name, kernel_rows=None):
    """Assemble rows ``[0, samples)`` of the buffers (the steps from ``k0``) and hand them on."""
    q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h = recorded
    _check_suspension_travel(f, q_h[:samples], dt * every, ix, name, t0=k0 * dt)
    block = _assemble_result(tm, f, road, ss, profile, speed_kmh, dt, samples, *recorded, 0.0, name, every,
                             None if ring is None else ring[:samples], crossings=crossings, row0=k0 // every,
                             kernel_rows=kernel_rows)
    on_block(block)
    return block


def _check_suspension_travel(f, q, dt, ix, name, t0=0.0):
    """Fail a run whose suspension went past the end of its bump-stop curve.

    Each side may travel ``bump_stop_clearance`` to its stop plus the last
    tabulated ``bump_stop_deflection`` of the stop (0.08 + 0.05 m for the
    Kraz data); beyond it the model only extrapolates the stop's stiffness,
    where a real axle would be hitting the frame (or hanging on its
    rebound straps).
    """
    limit = float(f.gap[0] + f.stop_d[-1])
    travel = np.abs(q @ f.B_stop[:12].T - f.d_stop[:12])
    over = np.flatnonzero(travel.max(axis=1) > limit)
    if over.size:
        k = int(over[0])
        row = int(np.argmax(travel[k]))
        side = "left" if row % 2 == 0 else "right"
        x_front = f.axle_x0[0] + (q[k, ix] - f.q_op[ix])
        raise TruckSimulationError(
            f"axle {row // 2 + 1} {side} suspension travelled {travel[k].max() * 1000:.0f} mm "
            f"from its static position, beyond the end of its bump-stop curve "
            f"({limit * 1000:.0f} mm): outside what the model represents",
            t0 + k * dt, x_front, name)


def _point_jacobians(tm, q_op, names):
    """Body-axis (linear, angular) Jacobians of named frames at q_op."""
    model = tm.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q_op)
    pin.updateFramePlacements(model, data)
    out = {}
    for nm in names:
        fid = tm.frames[nm]
        J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = data.oMf[fid].rotation.copy()
        out[nm] = (R.T @ J[:3], R.T @ J[3:], data.oMf[fid].translation.copy(), R)
    return out


def _accelerometers(jacobians, dq, a, gravity_world):
    """Dynamic part of accelerometers' readings in body axes, m/s^2 (rows: samples; 3 columns a point).

    The reading is the specific force ``R^T (a_world - g)``. With the body
    axes rotated from their steady-state orientation ``R0`` by the small
    angles ``dtheta = Ja dq`` (body axes), ``R^T g = R0^T g - dtheta x R0^T g``
    to first order, so the reading less its steady value ``-R0^T g`` is
    ``Jl a + dtheta x (R0^T g)``: the linearised acceleration plus the tilt of
    gravity (``-g pitch`` on x, ``+g roll`` on y for a level body).
    ``jacobians``: one entry of :func:`_point_jacobians` a point (their
    products are taken together, one matrix product for all points).
    """
    # dtheta x g_body is linear in dtheta: as a row, dtheta^T [g_body]x, so the tilt term is dq times
    # one (nv, 3 points) matrix
    tilt = np.hstack([Ja.T @ _skew(R0.T @ gravity_world) for _, Ja, _, R0 in jacobians])
    return a @ np.vstack([j[0] for j in jacobians]).T + dq @ tilt


def _skew(g):
    """[g]x: the matrix of the cross product g x (.)."""
    return np.array([[0.0, -g[2], g[1]], [g[2], 0.0, -g[0]], [-g[1], g[0], 0.0]])


def _ring_terms(f, road, dt, pos, gv, gm, ux, ring_h):
    """Ring energies and powers per sample, from the recorded ring states (N x 7).

    Columns: ring kinetic energy (at the leapfrog velocities, as the tree's),
    elastic energy of sidewall and residual springs, power of the sidewall
    and residual dampers, of the rolling moments and of the treads' slip
    (forces at t_k times mid-step velocities), sum of u_z, sum of m v_x.
    The ring forces are recomputed with :func:`roadlib.truck.ring.ring_forces`
    exactly as the time loop had them. ``gv``, ``gm``: the force rows times the
    output-instant and the mid-step velocities.
    """
    n, rt = f.n, f.rt
    u_x, u_z, phi, vx, vz, om = (ring_h[:, i] for i in range(6))
    a_prev = ring_h[:, 6:]
    rve = ring_h[:, 3:6] + 0.5 * dt * a_prev
    h, s = smooth_lookup(road, pos[:, :n] + u_x, f.track_offset[None, :])
    rf = ring_forces(rt, u_x, u_z, phi, rve[:, 0], rve[:, 1], rve[:, 2], gv[:, :n], gv[:, 3 * n:4 * n],
                     gv[:, 4 * n:5 * n], ux, h, s, pos[:, n:2 * n])
    mid = ring_h[:, 3:6] + 0.5 * dt * np.moveaxis(rf["acceleration"], 0, 1)
    res = np.maximum(rf["residual"], 0.0)
    out = np.empty((len(ring_h), 7))
    out[:, 0] = 0.5 * (rt.ring_mass * (vx ** 2 + vz ** 2) + rt.ring_spin_inertia * om ** 2).sum(axis=1)
    out[:, 1] = 0.5 * (rt.sidewall_x_stiffness * u_x ** 2 + rt.sidewall_z_stiffness * u_z ** 2
                       + rt.sidewall_torsion_stiffness * phi ** 2 + rt.residual_stiffness * res ** 2).sum(axis=1)
    out[:, 2] = (rt.sidewall_x_damping * (rve[:, 0] - gv[:, :n]) * (mid[:, 0] - gm[:, :n])
                 + rt.sidewall_z_damping * (rve[:, 1] - gv[:, 3 * n:4 * n]) * (mid[:, 1] - gm[:, 3 * n:4 * n])
                 + rt.sidewall_torsion_damping * (rve[:, 2] - gv[:, 4 * n:5 * n]) * (mid[:, 2] - gm[:, 4 * n:5 * n])
                 + (rf["normal"] - rt.residual_stiffness * rf["residual"]) * (rf["residual"] > 0.0)
                 * (s * mid[:, 0] - mid[:, 1])).sum(axis=1)
    out[:, 3] = (rf["rolling_moment"] * mid[:, 2]).sum(axis=1)
    out[:, 4] = (np.abs(rve[:, 0]) * f.kx / f.sigx * ux ** 2).sum(axis=1)
    out[:, 5] = u_z.sum(axis=1)
    out[:, 6] = rt.ring_mass * rve[:, 0].sum(axis=1)
    return out


def _powers(tm, f, dt, v, vm, gv, gm, fz, ux, uy, torque, clip, delta, slope, stop_loss, ring=None):
    """Per-step powers, W: forces at the step's (q, v) times the mid-step velocity ``vm``.

    ``vm`` is the mean of the leapfrog velocities before and after the step,
    so that the work of every generalised force adds up to the kinetic
    energy change of the state velocities (exact for a constant mass matrix).
    ``gv``, ``gm``: the force rows times ``v`` and ``vm``; ``delta`` and
    ``slope`` (point tyre) or ``ring`` (:func:`_ring_terms`); ``stop_loss``:
    the end stops' damping power (:func:`_stop_terms`).
    """
    n = f.n
    drag = f.drag_coef * v[:, 0] * np.abs(v[:, 0])
    out = {}
    i = f.i_drag
    out["drive"] = torque / len(f.drive_hubs) * vm[:, f.drive_hubs].sum(axis=1)
    out["drag"] = drag * (f.cab_share * gm[:, i] + (1.0 - f.cab_share) * gm[:, i + 1])
    if ring is None:  # rolling moments, tyre dampers, tread slip, parasitic rows
        tyres = point_tyre_powers(f, fz, delta, slope, gv, gm, ux, uy)
        out["rolling"] = tyres["rolling"]
        out["parasitic"] = tyres["parasitic"]
    else:
        out["rolling"] = ring[:, 3]
        out["parasitic"] = f.f_par * (np.sign(gv[:, i + 2:]) * gm[:, i + 2:]).sum(axis=1)
    out["suspension_damping"] = f.sparse("damping_suspension").bilinear(v, vm)
    out["mount_damping"] = f.sparse("damping_mounts").bilinear(v, vm) + stop_loss
    if ring is None:
        out["tyre_damping"] = tyres["tyre_damping"]
        out["slip"] = tyres["slip"] + clip / dt
    else:  # sidewall and residual dampers; tread slip on the ring, lateral slip on the wheel
        out["tyre_damping"] = ring[:, 2]
        out["slip"] = ring[:, 4] + (np.abs(gv[:, :n]) * (f.ky / f.sigy * uy ** 2)).sum(axis=1) + clip / dt
    return out


def _stop_terms(f, q, v, vm):
    """End stops per sample: the power of their damping at the mid-step velocity ``vm`` (W) and their
    elastic energy (J).

    Evaluated on the samples with a stop engaged only: elsewhere both are zero
    (the bump-stop curve starts at (0, 0), ``TruckParameters`` checks it).
    """
    stops = f.sparse("B_stop")
    d = stops.times_transpose(q) - f.d_stop
    engaged = (np.abs(d) > f.gap).any(axis=1)
    energy = np.zeros(len(q))
    loss = np.zeros(len(q))
    if engaged.any():
        force, elastic, sign, excess = f.stop_forces(d[engaged], stops.times_transpose(v[engaged]))
        energy[engaged] = f.stop_energy(excess)
        loss[engaged] = ((force - elastic) * sign * stops.times_transpose(vm[engaged])).sum(axis=1)
    return loss, energy


def _tree(tm):
    """The model's tree as :mod:`roadlib.truck.kinematics` reads it, made once a model."""
    tree = tm.__dict__.get("_kinematic_tree")
    if tree is None:
        tree = tm.__dict__["_kinematic_tree"] = Tree(tm.model)
    return tree


def _dynamics(tm):
    """The tree's compiled articulated-body algorithm (:mod:`roadlib.truck.articulated`), made once a model.

    Each run takes its own scratch arrays (``Dynamics.new_scratch``).
    """
    dyn = tm.__dict__.get("_dynamics")
    if dyn is None:
        dyn = tm.__dict__["_dynamics"] = Dynamics(_tree(tm), tm.model.gravity.linear[2])
    return dyn


def _assemble_result(tm, f, road, ss, profile, speed_kmh, dt, N, q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h,
                     clip_h, wall, name, every=1, ring=None, crossings=None, row0=0, kernel_rows=None):
    """The run's result from its recorded rows ``[0, N)``.

    ``kernel_rows``: ``(gv_h, tyre_h)`` as the compiled time step recorded
    them (``G v`` and the tyres' compression, road slope and contact height,
    :data:`roadlib.truck.kernel.TYRE_ROWS`); without them (the numpy engine)
    they are computed here from the states.
    """
    q, v, a = q_h[:N], v_h[:N], a_h[:N]
    v_state = v - 0.5 * dt * ap_h[:N]  # leapfrog velocities, of t - dt/2
    v_mid = v_state + 0.5 * dt * a
    t = (row0 + np.arange(N)) * dt * every  # as the whole run's rows
    dof = tm.dof
    n = f.n
    ix = dof["frame_x"]
    dq = q - f.q_op
    sig = {
        "frame_x": q[:, ix], "frame_y": q[:, dof["frame_y"]], "frame_z": q[:, dof["frame_z"]],
        "frame_vx": v[:, ix], "frame_pitch": q[:, dof["frame_pitch"]], "frame_roll": q[:, dof["frame_roll"]],
        "frame_yaw": q[:, dof["frame_yaw"]], "trailer_pitch": q[:, dof["trailer_pitch"]],
        "trailer_roll": q[:, dof["trailer_roll"]],
    }
    pts = ["cab_com"] + [f"{o}_{w}" for o in OCCUPANTS for w in ("seat", "back", "feet")]
    jac = _point_jacobians(tm, f.q_op, pts)
    Jl, _, p_cab, _ = jac["cab_com"]
    sig["cab_x"] = p_cab[0] + dq @ Jl[0]
    sig["cab_vx"] = v @ Jl[0]
    g_axle = f.G[f.i_drag + 2:]
    axle_x = f.axle_x0[None, :] + dq @ g_axle.T
    sig["front_axle_x"] = axle_x[:, 0]
    total_torque = ctrl_h[:N, 0]
    for tyre in DRIVE_TYRES:
        i = TYRE_NAMES.index(tyre)
        sig[f"drive_torque_{tyre}"] = total_torque / len(DRIVE_TYRES)
        sig[f"drive_omega_{tyre}"] = v[:, tm.tyre_spin[i]]
    ang = a @ np.vstack([jac[f"{occ}_seat"][1] for occ in OCCUPANTS]).T
    points = [(occ, part) for occ in OCCUPANTS for part in ("seat", "back", "feet")]
    lin = _accelerometers([jac[f"{occ}_{part}"] for occ, part in points], dq, a, f.gravity_world)
    for o, occ in enumerate(OCCUPANTS):
        for k, c in enumerate("xyz"):
            sig[f"{occ}_seat_r{c}"] = ang[:, 3 * o + k]
        for part in ("seat", "back", "feet"):
            m = points.index((occ, part))
            for k, c in enumerate("xyz"):
                sig[f"{occ}_{part}_a{c}"] = lin[:, 3 * m + k]
    sig["drive_torque_total"] = total_torque
    sig["steer_angle"] = ctrl_h[:N, 1]
    gm = v_mid @ f.G.T
    delta = slope = None
    if kernel_rows is not None:
        gv = kernel_rows[0][:N]
        delta, slope, z_contact = (kernel_rows[1][:N, r] for r in range(3))
    else:
        pos = f.p0[None, :] + dq @ f.Gpos.T
        gv = v @ f.G.T
        z_contact = pos[:, n:2 * n]
        if ring is None:  # the point tyre's compression on its enveloped road
            h, slope = road.lookup(pos[:, :n], f.track_offset[None, :])
            delta = h - z_contact + f.r_off
        elif ring.ndim == 3:  # recorded ring states (numpy engine): book their terms
            ring = _ring_terms(f, road, dt, pos, gv, gm, ux_h[:N], ring)
    if ring is not None:
        delta = slope = None  # (the ring's terms replace the point tyre's)
    stop_loss, pe_stop = _stop_terms(f, q, v, v_mid)
    for nm, value in _powers(tm, f, dt, v, v_mid, gv, gm, fz_h[:N], ux_h[:N], uy_h[:N], total_torque,
                             clip_h[:N] / every, delta, slope, stop_loss, ring).items():
        sig[f"power_{nm}"] = value
    # energies
    model = tm.model
    # one kinematics pass per sample, at the leapfrog (energy) velocity, compiled
    # (Pinocchio's centerOfMass and computeKineticEnergy, one sample a call, cost 8 us a sample)
    ke, com3, vcom3 = energy_and_centre_of_mass(_tree(tm), q, v_state)
    com = com3[:, [0, 2]]
    com_v = vcom3[:, 0].copy()
    # the centre of mass's speed at the output instants: linear in v, so add J_com (v - v_state)
    J_com_x = pin.jacobianCenterOfMass(model, model.createData(), f.q_op)[0]
    com_v += (v - v_state) @ J_com_x
    g = tm.params["vehicle.gravity"]
    if ring is None:
        pe_g = tm.total_mass * g * com[:, 1]  # gravity's potential: m g z_com
    else:  # the tree lacks the rings: add them at their wheel centres (+ u_z for the centre of mass)
        m_tree = tm.total_mass - n * f.rt.ring_mass
        z_wheels = (z_contact + f.R).sum(axis=1)
        pe_g = g * (m_tree * com[:, 1] + f.rt.ring_mass * z_wheels)
        com[:, 1] = (m_tree * com[:, 1] + f.rt.ring_mass * (z_wheels + ring[:, 5])) / tm.total_mass
        com_v = (m_tree * com_v + ring[:, 6]) / tm.total_mass
        x_centres = (f.centre_x0 + dq @ f.G[:n].T).sum(axis=1)
        com[:, 0] = (m_tree * com[:, 0] + f.rt.ring_mass * x_centres) / tm.total_mass
    sig["com_x"] = com[:, 0]
    sig["com_z"] = com[:, 1]
    sig["com_vx"] = com_v
    dqd = q - tm.q_design
    pe_s = 0.5 * f.sparse("stiffness").bilinear(dqd, dqd) - dqd @ tm.preload
    pe_s -= 0.5 * np.einsum("ij,ij->i", dq @ f.geometric, dq)
    if ring is None:
        pe_t = 0.5 * f.k * (np.maximum(delta, 0.0) ** 2).sum(axis=1)
    else:
        pe_t = ring[:, 1]
        ke = ke + ring[:, 0]
    pe_tread = 0.5 * (f.kx * ux_h[:N] ** 2 + f.ky * uy_h[:N] ** 2).sum(axis=1)
    sig["kinetic_energy"] = ke
    sig["potential_energy"] = pe_g + pe_s + pe_t + pe_tread + pe_stop
    index = pd.Index(t, name="time")
    signals = pd.DataFrame(sig, index=index)
    forces = pd.DataFrame(fz_h[:N], index=index, columns=list(TYRE_NAMES))
    length = float(profile.length)
    crossings = _Crossings(length) if crossings is None else crossings
    crossings.update(t, axle_x[:, 0], axle_x[:, -1])
    entry, exit_ = crossings.entry, crossings.exit
    static = pd.Series(ss["tyre_loads"], index=list(TYRE_NAMES), name="static_normal_force")
    info = dict(time_step=dt, steps=N * every, steps_per_sample=every, steady_state_residual=ss["residual"], nv=tm.nv,
                frame_com_x=tm.frame_com_x, trailer_com_x=tm.trailer_com_x, rear_axle_x=axle_x[:, -1])
    return TruckResult(time=t, fs=1.0 / (dt * every), tyre_names=TYRE_NAMES, tyre_normal_forces=forces,
                       static_tyre_normal_forces=static, total_mass=tm.total_mass, profile_length=length,
                       speed_kmh=float(speed_kmh), profile_entry_time=entry, profile_exit_time=exit_,
                       signals=signals, profile_name=name, wall_time=wall, info=info)


class _CallableModule(types.ModuleType):
    """Importing the submodule rebinds ``roadlib.truck.simulate`` to this module;
    make the module callable so that the shared contract
    ``roadlib.truck.simulate(profile, ...)`` holds in every import order."""

    def __call__(self, *args, **kwargs):
        return simulate(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule


from roadlib.truck import _callable  # noqa: E402  (calling the module calls simulate)

_callable(__name__)
