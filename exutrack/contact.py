"""Non-linear Hertz wheel/rail contact with moving contact points.

Law (paper eqs 3-4), compression positive::

    delta = w_r(x_j) + eta_j - z_wj          (y up; w_r rail deflection at the contact)
    F_j   = max(0, kh delta^1.5 + ch d(delta)/dt)   if delta > 0, else 0

The contact point of wheel j moves kinematically, x_j(t) = x0_j + V t.  The
rail deflection there comes from the element's shape functions (cubic
Timoshenko by default) and its rate includes the convective term
V dw/dx + V d(eta)/dx.  Nodal interpolation misses the local deflection of
the element under the load; with ``contact.local_compliance`` that deflection
(clamped element, unit load at the contact point) acts in series with the
Hertz spring, so delta solves ``delta + c kh delta^1.5 = delta_0``.

How it runs inside Exudyn:

* a pre-step function moves each contact point to x_j(t_end of step) and
  switches its four nodal load markers to the element now under the wheel;
  on the time grid the contact geometry and the irregularity come from a
  schedule computed once for the whole run;
* a pre-Newton-residual function evaluates all contact forces once per
  residual from the current coordinates (a compiled kernel when numba is
  installed);
* ``LoadCoordinate`` loads with user functions hand those cached values to
  the wheels (+F) and to the rail nodes (-F N, consistent nodal loads);
* a system-Jacobian function adds the contact tangent (stiffness, and the
  contact damping's ch gamma/(beta h), which would otherwise rival the rail's
  own iteration stiffness) whenever Exudyn computes its Newton matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import LoadCoordinate

from . import timoshenko as tim
from .irregularity import Profile
from .mesh import RailMesh
from .rail import RailItems, RailSection

HERTZ_ITERATIONS = 4   #: Newton steps for delta + c kh delta^1.5 = delta0 (c kh sqrt(delta) < 0.1)


def hertz_coefficient(wheel_radius: float) -> float:
    """kh [N/m^1.5] from the wheel radius R [m]: G = 4.57 R^-0.149 1e-8, kh = G^-1.5."""
    g = 4.57 * wheel_radius ** (-0.149) * 1e-8
    return g ** -1.5


@dataclass(frozen=True)
class Excitation:
    """What the wheels see: the rail profile at x and each wheel's defect at its rolled
    distance, faded in over each wheel's first ``ramp_length`` of travel [m]."""

    rail: Profile
    wheels: tuple[Profile, ...]
    ramp_length: float = 0.0

    def at(self, x: np.ndarray, rolled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(eta, d eta / dx) of each wheel; x and rolled of shape (n_wheels, ...) [m, -]."""
        x, rolled = np.asarray(x, float), np.asarray(rolled, float)
        eta = np.array(self.rail(x), float, ndmin=1).reshape(x.shape)
        slope = np.array(self.rail.slope(x), float, ndmin=1).reshape(x.shape)
        for j, w in enumerate(self.wheels):
            eta[j] += w(rolled[j])
            slope[j] += w.slope(rolled[j])
        if self.ramp_length > 0:
            ramp = np.clip(rolled / self.ramp_length, 0.0, 1.0)
            rising = (rolled > 0) & (rolled < self.ramp_length)
            slope = ramp * slope + rising / self.ramp_length * eta
            eta = ramp * eta
        return eta, slope


def hertz_law(d0, rate, kh, ckh, ch):
    """(F, delta, dF/d(delta0)) of one wheel from its approach delta0 and rate [m, m/s].

    delta solves delta + ckh delta^1.5 = delta0 (local compliance c in series, ckh = c kh);
    F = kh delta^1.5 + ch rate, zero when that is negative or delta0 <= 0."""
    if d0 <= 0.0:
        return 0.0, d0, 0.0
    d = d0
    if ckh > 0.0:
        for _ in range(HERTZ_ITERATIONS):
            r = d ** 0.5
            d = max(d - (d + ckh * d * r - d0) / (1.0 + 1.5 * ckh * r), 0.0)
    f = kh * d ** 1.5 + ch * rate
    if f <= 0.0:
        return 0.0, d, 0.0
    kt = 1.5 * kh * max(d, 1e-12) ** 0.5
    return f, d, kt / (1.0 + ckh / kh * kt)


def contact_kernel(q, v, idx, iw, shape, shape_dx, eta, slope, ckh, kh, ch, speed,
                   force, nodal, delta):
    """Contact forces of all wheels from coordinates q and velocities v (in place).

    Scalar loops, so that numba can compile it; see the module docstring for the law."""
    for j in range(idx.shape[0]):
        w = 0.0
        w_t = 0.0
        w_x = 0.0
        for k in range(4):
            qk = q[idx[j, k]]
            w += shape[j, k] * qk
            w_t += shape[j, k] * v[idx[j, k]]
            w_x += shape_dx[j, k] * qk
        rate = w_t - v[iw[j]] + speed * (w_x + slope[j])
        f, d, _ = hertz_law(w + eta[j] - q[iw[j]], rate, kh[j], ckh[j], ch)
        force[j] = f
        delta[j] = d
        for k in range(4):
            nodal[j, k] = -f * shape[j, k]


try:  # a compiled kernel makes the per-residual cost a few microseconds
    from numba import njit

    hertz_law = njit(cache=True, nogil=True)(hertz_law)
    contact_kernel = njit(cache=True, nogil=True)(contact_kernel)
except ImportError:  # pragma: no cover - numba is a dependency; plain Python still works
    pass


@dataclass(frozen=True)
class Geometry:
    """Contact geometry of every wheel, shape (n_wheels, ...) or (n_wheels, n_times, ...)."""

    x: np.ndarray
    element: np.ndarray
    shape: np.ndarray
    shape_dx: np.ndarray
    compliance: np.ndarray
    eta: np.ndarray
    slope: np.ndarray


class WheelRailContact:
    """The contact of all wheels with one rail, as Exudyn loads and user functions."""

    def __init__(self, mbs: exu.MainSystem, mesh: RailMesh, rail: RailItems, section: RailSection,
                 wheel_markers: tuple[int, ...], wheel_nodes: tuple[int, ...],
                 x0: tuple[float, ...], speed: float, kh: np.ndarray | float, ch: float,
                 excitation: Excitation, interpolation: str = "cubic",
                 local_compliance: bool = True):
        self.mbs, self.mesh, self.rail, self.section = mbs, mesh, rail, section
        self.wheel_nodes = wheel_nodes
        self.x0 = np.asarray(x0, float)
        self.speed, self.ch = speed, ch
        self.kh = np.broadcast_to(np.asarray(kh, float), (len(x0),)).copy()
        self.excitation = excitation
        self.cubic = interpolation == "cubic"
        self.with_compliance = local_compliance
        n = len(x0)
        self.n_wheels = n
        #: cached loads: [F_1..F_n, rail loads of wheel 1 (4), wheel 2 (4), ...] [N, N m]
        self.cache = np.zeros(5 * n)
        self.force = self.cache[:n]
        self.nodal = self.cache[n:].reshape(n, 4)
        self.delta = np.zeros(n)
        self.frozen_time: float | None = None
        self.element = np.full(n, -1)
        self.schedule: Geometry | None = None
        self.solver = None   #: the running Exudyn solver, to request Jacobian updates
        self.condensation = None   #: a :class:`~exutrack.condensation.Condensation` while it runs
        self.eta_scale = 1.0
        self.dt = 0.0
        self._markers = []
        for j in range(n):
            mbs.AddLoad(LoadCoordinate(markerNumber=wheel_markers[j],
                                       loadUserFunction=self._reader(j)))
            row = []
            for k in range(4):
                m = rail.marker(mbs, 0, rotation=bool(k % 2))
                mbs.AddLoad(LoadCoordinate(markerNumber=m,
                                           loadUserFunction=self._reader(n + 4 * j + k)))
                row.append(m)
            self._markers.append(row)

    # -- set-up ---------------------------------------------------------------------------
    def _reader(self, i: int):
        cache = self.cache
        return lambda mbs, t, load: float(cache[i])

    def bind(self) -> None:
        """Read the coordinate indices (after Assemble) and register the user functions."""
        mbs = self.mbs
        self.rail_w, self.rail_theta = self.rail.ode2_indices(mbs)
        self.iw = np.array([mbs.systemData.GetNodeLTGODE2(n)[0] for n in self.wheel_nodes])
        self.n_ode2 = len(mbs.systemData.GetODE2Coordinates())
        self.idx = np.zeros((self.n_wheels, 4), dtype=np.int64)
        mbs.SetPreStepUserFunction(lambda mbs, t: self.move_to(t) or True)
        mbs.SetPreNewtonResidualUserFunction(lambda mbs, t, it, dit: self.before_residual(it))
        self.move_to(0.0)
        self.evaluate()

    def plan(self, dt: float, n_steps: int) -> None:
        """Compute the contact geometry and irregularity of every grid step once."""
        self.dt = dt
        g = self.geometry(np.arange(n_steps + 1) * dt)
        self.schedule = g
        # step-major copies: the pre-step function reads one contiguous row per array
        self._rows = tuple(np.ascontiguousarray(np.moveaxis(a, 1, 0)) for a in
                           (g.x, g.element, g.shape, g.shape_dx, g.compliance, g.eta, g.slope,
                            g.compliance * self.kh[:, None]))

    # -- kinematics -----------------------------------------------------------------------
    def positions(self, t: float) -> np.ndarray:
        """Contact point x of every wheel at time t [m]."""
        return self.x0 + self.speed * t

    def geometry(self, t: np.ndarray | float) -> Geometry:
        """Contact geometry at time(s) t, arrays of shape (n_wheels, *t.shape)."""
        t = np.asarray(t, float)
        x = self.x0.reshape((-1,) + (1,) * t.ndim) + self.speed * t
        e, xi = self.mesh.locate(x)
        le = self.mesh.element_length[e]
        sec = self.section
        phi = tim.shear_parameter(sec.ei, sec.kga, le)
        if self.cubic:
            shape = tim.displacement_shapes(xi, le, phi)
            shape_dx = tim.displacement_shapes_dx(xi, le, phi)
        else:
            shape = tim.linear_shapes(xi)
            shape_dx = np.stack([-1 / le, 0 * le, 1 / le, 0 * le], axis=-1)
        compliance = (tim.local_compliance(xi, le, sec.ei, sec.kga) if self.with_compliance
                      else np.zeros_like(xi))
        eta, slope = self.excitation.at(x, x - self.x0.reshape(x.shape[:1] + (1,) * t.ndim))
        return Geometry(x, e, shape, shape_dx, compliance, eta, slope)

    def move_to(self, t: float) -> None:
        """Place the contact points at x_j(t); switch load markers where the element changed."""
        if self.frozen_time is not None:
            t = self.frozen_time
        step = int(round(t / self.dt)) if self.schedule is not None else -1
        s = self.schedule
        if s is not None and 0 <= step < s.x.shape[1] and abs(t - step * self.dt) <= 1e-6 * self.dt:
            (self.x, element, self.N, self.dNdx, self.compliance, self.eta, self.eta_slope,
             self.ckh) = (a[step] for a in self._rows)
        else:   # off the grid: a reduced step, the static solve or a set-up call
            g = self.geometry(t)
            self.x, element, self.N, self.dNdx = g.x, g.element, g.shape, g.shape_dx
            self.compliance, self.eta, self.eta_slope = g.compliance, g.eta, g.slope
            self.ckh = self.compliance * self.kh
        if self.eta_scale != 1.0:   # the static solve's continuation in the irregularity
            self.eta, self.eta_slope = self.eta_scale * self.eta, self.eta_scale * self.eta_slope
        switched = np.nonzero(element != self.element)[0]
        for j in switched:
            self._switch(j, int(element[j]))
        if len(switched) and self.solver is not None and self.ch > 0 and not self.condensation:
            # the contact damping's tangent now sits at other coordinates: refresh the matrix
            self.solver.conv.jacobianUpdateRequested = True

    def _switch(self, j: int, e: int) -> None:
        nodes = (e, e, e + 1, e + 1)
        for k, m in enumerate(self._markers[j]):
            self.mbs.SetMarkerParameter(m, "nodeNumber", self.rail.nodes[nodes[k]])
        self.idx[j] = (self.rail_w[e], self.rail_theta[e],
                       self.rail_w[e + 1], self.rail_theta[e + 1])
        self.element[j] = e
        if self.condensation is not None:
            self.condensation.place(j, self.idx[j])

    # -- forces ---------------------------------------------------------------------------
    def before_residual(self, iteration: int) -> None:
        """Exudyn's pre-Newton-residual hook: the contact loads for the coming residual.

        Condensed (see :mod:`exutrack.condensation`): the step's first residual keeps the
        forces of the last step, on the contact points of this one; after each Newton update
        the condensed contact problem moves state and forces to their consistent values."""
        if self.condensation is None:
            self.evaluate()
        elif iteration == 0:
            self.nodal[:] = -self.force[:, None] * self.N
        else:
            self.condensation.correct(self.solver, self)

    def evaluate(self) -> None:
        """All contact forces from the current coordinates, into the load cache."""
        sd = self.mbs.systemData
        speed = 0.0 if self.frozen_time is not None else self.speed   # statics: at rest
        contact_kernel(sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False),
                       self.idx, self.iw, self.N, self.dNdx, self.eta, self.eta_slope, self.ckh,
                       self.kh, self.ch, speed, self.force, self.nodal, self.delta)

    def tangent(self) -> np.ndarray:
        """dF/d(delta0) of every wheel [N/m], the series stiffness of Hertz and local compliance."""
        kt = 1.5 * self.kh * np.sqrt(np.maximum(self.delta, 1e-7))
        return kt / (1.0 + self.compliance * kt)

    def jacobian(self, mbs, t, factor_ode2, factor_ode2_t, factor_ode1):
        """Contact tangent for Exudyn's Newton matrix (RHS convention).

        Stiffness kt on delta0 = N.q_e - q_w (+ the damper's convective part ch V dN/dx.q_e)
        and damping ch on its rate, for the wheels in contact; Exudyn calls it whenever it
        computes the Jacobian (static solve, and the dynamic run's modified Newton)."""
        rows, cols, vals = [], [], []
        in_contact = self.force > 0
        for j, kt in enumerate(self.tangent()):
            if not in_contact[j] and self.frozen_time is None:
                continue
            dofs = np.concatenate([[self.iw[j]], self.idx[j]])
            g = np.concatenate([[-1.0], self.N[j]])           # d delta0 / dq
            g_x = np.concatenate([[0.0], self.dNdx[j]])       # d(convective rate)/dq / V
            fdir = np.concatenate([[1.0], -self.N[j]])        # load per unit contact force
            speed = 0.0 if self.frozen_time is not None else self.speed
            dq = kt * g + self.ch * speed * g_x
            block = factor_ode2 * np.outer(fdir, dq) + factor_ode2_t * self.ch * np.outer(fdir, g)
            r, c = np.nonzero(block)
            rows.extend(dofs[r])
            cols.extend(dofs[c])
            vals.extend(block[r, c])
        mc = exu.MatrixContainer()
        if rows:
            mc.SetWithSparseMatrix(np.column_stack([rows, cols, vals]), self.n_ode2, self.n_ode2)
        else:
            mc.Initialize(self.n_ode2, self.n_ode2, useDenseMatrix=False)
        return mc

    def rail_deflection(self, q: np.ndarray) -> np.ndarray:
        """Rail deflection under each wheel from coordinates q, nodal interpolation [m]."""
        return np.einsum("jk,jk->j", self.N, q[self.idx])
