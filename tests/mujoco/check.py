#!/usr/bin/env python3
"""Verification of parakin's dynamics against MuJoCo, an independent simulator (as the
paper does with Adams).

The model comes from `parakin export mjcf`; parakin's side from `parakin eval` (f_r, the
minimum-norm actuator forces with J_r^T f_r = tau_req = M qdd + c + G). At each state
(q, qd, qdd) — 40 along the reference swing and 20 seeded random ones — the script

1. sets MuJoCo's qpos/qvel for ALL joints: the tree joints from q, qd (the export makes
   their qpos the coordinates themselves); each limb's ball joint and slide from the
   closed-loop geometry: axis n = (to - from)/L, ball quaternion taking the link's rest
   axis onto n by the shortest arc (zero spin), slide = L; rates from the exact point
   velocities (MuJoCo's site Jacobians): Ldot = n.(v_to - v_from), angular velocity
   n x ndot (spin-free, as the model), accelerations likewise from mj_jacDot;
2. forward, MuJoCo's solver: ctrl = f_r, mj_forward, compare qacc of the tree joints
   with the qdd that produced f_r. MuJoCo's constraints are soft, so this is limited
   by the constraint softness (measured by repeating at several impedances);
3. forward, rigid: the same state, but the constrained accelerations solved exactly from
   MuJoCo's own M, bias forces, actuator forces, constraint Jacobian and Jdot qdot
   (KKT system) -- MuJoCo's dynamics without its constraint softness;
4. inverse: mj_inverse with the loop-closure equalities disabled and qacc of every joint
   consistent with qdd gives the generalised force on all of MuJoCo's joints; projected
   onto the tree coordinates through the closed-loop velocity map S (qvel_all = S qd,
   constraint forces do no work along S) it must equal parakin's tau_req, and
   S^T qfrc_actuator(f_r) must equal it too (the required actuator forces).

Run `python3 tests/mujoco/check.py --help`; see tests/mujoco/README.md.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

try:
    import mujoco
except ImportError:  # pragma: no cover - reported to the caller
    sys.stderr.write("mujoco is not installed: pip install mujoco\n")
    sys.exit(3)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# The reference swing (shared/reference-mechanism.md): y(t) = A sin(2 pi t / T), z1 fixed.
SWING_AMPLITUDE = 0.050
SWING_PERIOD = 16.0
SWING_HEIGHT = 0.300
# The export's floor of a zero principal inertia (MjcfOptions::min_inertia).
INERTIA_FLOOR = 1e-8


# ---------------------------------------------------------------------------------------
# parakin


class Parakin:
    """Runs the parakin command line: a built binary, or `cargo run -q -p parakin --`."""

    def __init__(self, binary=None, spec=None):
        self.base = [binary] if binary else ["cargo", "run", "-q", "-p", "parakin", "--"]
        self.spec = ["--spec", spec] if spec else []
        self.calls = 0

    def _run(self, args):
        self.calls += 1
        out = subprocess.run(
            self.base + args, cwd=REPO, check=False, capture_output=True, text=True
        )
        if out.returncode != 0:
            raise RuntimeError(
                f"parakin {' '.join(args)} failed ({out.returncode}):\n{out.stderr}"
            )
        return out.stdout

    def mjcf(self):
        return self._run(["export", "mjcf"] + self.spec)

    def eval(self, q, qd, qdd):
        def vec(v):
            return ",".join(repr(float(x)) for x in v)

        text = self._run(
            ["eval"] + self.spec + ["--q", vec(q), "--qd", vec(qd), "--qdd", vec(qdd)]
        )
        return json.loads(text)


# ---------------------------------------------------------------------------------------
# small geometry


def quat_to_mat(quat):
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def mat_to_quat(mat):
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(mat, dtype=float).reshape(9))
    return quat


def shortest_arc(a, b):
    """Unit quaternion (w, x, y, z) rotating unit vector a onto unit vector b."""
    c = float(np.dot(a, b))
    axis = np.cross(a, b)
    if c < -1.0 + 1e-12:  # half turn about any axis perpendicular to a
        perp = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(a, [0.0, 1.0, 0.0])
        perp /= np.linalg.norm(perp)
        return np.array([0.0, *perp])
    quat = np.array([1.0 + c, *axis])
    return quat / np.linalg.norm(quat)


# ---------------------------------------------------------------------------------------
# the exported model


def texts(model, prefix):
    """The values of the <custom> texts `prefix:0`, `prefix:1`, ... of the export."""
    out = []
    while True:
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, f"{prefix}:{len(out)}")
        if i < 0:
            return out
        adr, size = model.text_adr[i], model.text_size[i]
        out.append(bytes(model.text_data[adr : adr + size]).split(b"\0")[0].decode())


def text(model, name):
    """The value of one <custom> text, or None."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    adr, size = model.text_adr[i], model.text_size[i]
    return bytes(model.text_data[adr : adr + size]).split(b"\0")[0].decode()


def numerics(model, prefix):
    """The values of the <custom> numerics `prefix:0`, `prefix:1`, ... of the export."""
    out = []
    while True:
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, f"{prefix}:{len(out)}")
        if i < 0:
            return out
        adr, size = model.numeric_adr[i], model.numeric_size[i]
        out.append(np.array(model.numeric_data[adr : adr + size]))


class Limb:
    """Indices of one limb's MuJoCo elements (named by the export's convention)."""

    def __init__(self, model, name):
        def ident(kind, suffix):
            i = mujoco.mj_name2id(model, kind, f"{name}.{suffix}")
            if i < 0:
                raise ValueError(f"limb {name}: no {suffix} in the model")
            return i

        self.name = name
        ball = ident(mujoco.mjtObj.mjOBJ_JOINT, "ball")
        slide = ident(mujoco.mjtObj.mjOBJ_JOINT, "slide")
        self.ball_q, self.ball_v = model.jnt_qposadr[ball], model.jnt_dofadr[ball]
        self.slide_q, self.slide_v = model.jnt_qposadr[slide], model.jnt_dofadr[slide]
        self.lower = ident(mujoco.mjtObj.mjOBJ_BODY, "lower")
        self.parent = model.body_parentid[self.lower]
        self.site_from = ident(mujoco.mjtObj.mjOBJ_SITE, "from")
        self.site_to = ident(mujoco.mjtObj.mjOBJ_SITE, "to")
        self.site_end = ident(mujoco.mjtObj.mjOBJ_SITE, "end")
        # The link's orientation relative to its parent body with the ball at identity.
        self.rest = quat_to_mat(model.body_quat[self.lower])


class Dyad:
    """Indices and geometry of one dyad's MuJoCo elements (named by the export's
    convention): the crank on a hinge at the pivot, the distal link on a ball joint."""

    def __init__(self, model, name, geometry):
        def ident(kind, suffix):
            i = mujoco.mj_name2id(model, kind, f"{name}.{suffix}")
            if i < 0:
                raise ValueError(f"dyad {name}: no {suffix} in the model")
            return i

        self.name = name
        hinge = ident(mujoco.mjtObj.mjOBJ_JOINT, "crank")
        ball = ident(mujoco.mjtObj.mjOBJ_JOINT, "ball")
        self.hinge = hinge
        self.crank_q, self.crank_v = model.jnt_qposadr[hinge], model.jnt_dofadr[hinge]
        self.ball_q, self.ball_v = model.jnt_qposadr[ball], model.jnt_dofadr[ball]
        self.crank = ident(mujoco.mjtObj.mjOBJ_BODY, "crank")
        self.distal = ident(mujoco.mjtObj.mjOBJ_BODY, "distal")
        self.site_to = ident(mujoco.mjtObj.mjOBJ_SITE, "to")
        self.site_end = ident(mujoco.mjtObj.mjOBJ_SITE, "end")
        self.a, self.b, self.sigma = float(geometry[0]), float(geometry[1]), float(geometry[2])
        self.zero = np.array(geometry[3:6])
        # The link's orientation relative to the crank with the ball at identity.
        self.rest = quat_to_mat(model.body_quat[self.distal])

    def angle(self, pivot, axis, p):
        """theta of the far point p: (cos, sin)*rho^2 = (k dz + s dw, k dw - s dz)."""
        w = np.cross(axis, self.zero)
        d = p - pivot
        dz, dw = d @ self.zero, d @ w
        k = (d @ d + self.a**2 - self.b**2) / (2.0 * self.a)
        s = self.sigma * math.sqrt(dz * dz + dw * dw - k * k)
        return math.atan2(k * dw - s * dz, k * dz + s * dw), w


class Exported:
    """The MJCF model of a spec with parakin's coordinate map."""

    def __init__(self, xml):
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.coordinates = texts(m, "parakin:coordinate")
        self.tree_q, self.tree_v = [], []
        for name in self.coordinates:
            j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            scalar = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
            if j < 0 or int(m.jnt_type[j]) not in scalar:
                raise ValueError(f"coordinate {name}: no scalar joint in the model")
            self.tree_q.append(m.jnt_qposadr[j])
            self.tree_v.append(m.jnt_dofadr[j])
        self.mechanism = text(m, "parakin:mechanism")
        self.ranges = numerics(m, "parakin:range")
        if len(self.ranges) != self.dof:
            raise ValueError("the model lacks the coordinates' ranges")
        self.limbs = [Limb(m, name) for name in texts(m, "parakin:limb")]
        self.dyads = [Dyad(m, name, g) for name, g in
                      zip(texts(m, "parakin:dyad"), numerics(m, "parakin:dyad_geometry"))]
        limb_bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{l.name}.{k}")
                       for l in self.limbs for k in ("lower", "upper")}
        limb_bodies |= {b for y in self.dyads for b in (y.crank, y.distal)}
        # Principal inertias the export raised from zero to its floor, on tree bodies.
        self.tree_floor = [(b, k) for b in range(1, m.nbody) if b not in limb_bodies
                           for k in range(3) if m.body_inertia[b, k] == INERTIA_FLOOR]
        # Massless tree bodies (carriages), which the export gives the floor as their mass.
        self.mass_floor = [b for b in range(1, m.nbody) if b not in limb_bodies
                           and m.body_mass[b] == INERTIA_FLOOR]
        self.actuators = texts(m, "parakin:actuator")
        assert len(self.actuators) == m.nu, "one MuJoCo actuator per parakin actuator"

    @property
    def dof(self):
        return len(self.coordinates)

    def _site_jacobians(self, site):
        m, d = self.model, self.data
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, jr, site)
        return jp, jr

    def _site_jacobian_rates(self, site):
        m, d = self.model, self.data
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacDot(m, d, jp, jr, d.site_xpos[site], m.site_bodyid[site])
        return jp, jr

    def set_state(self, q, qd, qdd=None):
        """Sets qpos, qvel (and returns qacc when qdd is given) of every joint consistent
        with the tree state (q, qd, qdd) and the loop closures."""
        m, d = self.model, self.data
        d.qpos[:] = m.qpos0
        d.qvel[:] = 0.0
        for i in range(self.dof):
            d.qpos[self.tree_q[i]] = q[i]
            d.qvel[self.tree_v[i]] = qd[i]
        tree_qvel = d.qvel.copy()
        tree_qacc = np.zeros(m.nv)
        if qdd is not None:
            for i in range(self.dof):
                tree_qacc[self.tree_v[i]] = qdd[i]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)  # for mj_jacDot; limb rates are still zero here
        geometry = []
        for limb in self.limbs:
            jp_f, jr_f = self._site_jacobians(limb.site_from)
            jp_t, _ = self._site_jacobians(limb.site_to)
            p_from, p_to = d.site_xpos[limb.site_from].copy(), d.site_xpos[limb.site_to].copy()
            r = p_to - p_from
            length = np.linalg.norm(r)
            n = r / length
            rd = jp_t @ tree_qvel - jp_f @ tree_qvel
            ld = n @ rd
            nd = (rd - ld * n) / length
            omega = np.cross(n, nd)  # spin-free
            omega_parent = jr_f @ tree_qvel
            rot_parent = d.xmat[limb.parent].reshape(3, 3) @ limb.rest
            ball = shortest_arc(np.array([0.0, 0.0, 1.0]), rot_parent.T @ n)
            rot_link = rot_parent @ quat_to_mat(ball)
            acc = None
            if qdd is not None:
                jpd_f, jrd_f = self._site_jacobian_rates(limb.site_from)
                jpd_t, _ = self._site_jacobian_rates(limb.site_to)
                rdd = (jp_t - jp_f) @ tree_qacc + (jpd_t - jpd_f) @ tree_qvel
                ldd = n @ rdd + length * (nd @ nd)
                ndd = (rdd - ldd * n - 2.0 * ld * nd) / length
                alpha = np.cross(n, ndd)
                alpha_parent = jr_f @ tree_qacc + jrd_f @ tree_qvel
                acc = (rot_link.T @ (alpha - alpha_parent + np.cross(omega, omega_parent)), ldd)
            geometry.append((limb, ball, length, rot_link.T @ (omega - omega_parent), ld, acc))
        qacc = tree_qacc.copy()
        for limb, ball, length, w_local, ld, acc in geometry:
            d.qpos[limb.ball_q : limb.ball_q + 4] = ball
            d.qpos[limb.slide_q] = length
            d.qvel[limb.ball_v : limb.ball_v + 3] = w_local
            d.qvel[limb.slide_v] = ld
            if acc is not None:
                qacc[limb.ball_v : limb.ball_v + 3] = acc[0]
                qacc[limb.slide_v] = acc[1]
        # Dyads: theta from the far point by the closed form, its rates from
        # e.(P' - theta' t) = 0 and its derivative; then the distal link from the crank tip
        # to P, spin-free (the same way as a limb's link).
        cranks = []
        for y in self.dyads:
            pivot, axis = d.xanchor[y.hinge].copy(), d.xaxis[y.hinge].copy()
            jp_t, _ = self._site_jacobians(y.site_to)
            p = d.site_xpos[y.site_to].copy()
            pd = jp_t @ tree_qvel
            theta, w = y.angle(pivot, axis, p)
            r = y.a * (math.cos(theta) * y.zero + math.sin(theta) * w)
            t = np.cross(axis, r)
            e = p - pivot - r
            et = e @ t
            thd = (e @ pd) / et
            ed = pd - thd * t
            thdd, edd = 0.0, None
            if qdd is not None:
                jpd_t, _ = self._site_jacobian_rates(y.site_to)
                pdd = jp_t @ tree_qacc + jpd_t @ tree_qvel
                thdd = (e @ pdd + thd * thd * (e @ r) + ed @ ed) / et
                edd = pdd - (thdd * t - thd * thd * r)
            cranks.append((y, axis, theta, thd, thdd, e, ed, edd))
            d.qpos[y.crank_q] = theta
            d.qvel[y.crank_v] = thd
            qacc[y.crank_v] = thdd
        if self.dyads:
            mujoco.mj_kinematics(m, d)
        for y, axis, theta, thd, thdd, e, ed, edd in cranks:
            n = e / y.b
            nd = ed / y.b
            omega = np.cross(n, nd)
            omega_parent = thd * axis
            rot_parent = d.xmat[y.crank].reshape(3, 3) @ y.rest
            ball = shortest_arc(np.array([0.0, 0.0, 1.0]), rot_parent.T @ n)
            rot_link = rot_parent @ quat_to_mat(ball)
            d.qpos[y.ball_q : y.ball_q + 4] = ball
            d.qvel[y.ball_v : y.ball_v + 3] = rot_link.T @ (omega - omega_parent)
            if edd is not None:
                alpha = np.cross(n, edd / y.b)
                alpha_parent = thdd * axis
                qacc[y.ball_v : y.ball_v + 3] = rot_link.T @ (
                    alpha - alpha_parent + np.cross(omega, omega_parent))
        return qacc if qdd is not None else None

    def velocity_map(self, q):
        """S (nv x dof): qvel of every joint for a unit rate of each coordinate."""
        cols = []
        for i in range(self.dof):
            e = np.zeros(self.dof)
            e[i] = 1.0
            self.set_state(q, e)
            cols.append(self.data.qvel.copy())
        return np.array(cols).T

    def closure_residual(self):
        """Max |position| and |velocity| violation of the loop closures (after forward)."""
        d = self.data
        if d.nefc == 0:
            return 0.0, 0.0
        return float(np.max(np.abs(d.efc_pos[: d.nefc]))), float(
            np.max(np.abs(d.efc_vel[: d.nefc]))
        )

    def forward_soft(self, q, qd, ctrl, impedance=None):
        """MuJoCo's own forward dynamics (soft constraints); tree qacc."""
        m, d = self.model, self.data
        saved = m.eq_solimp.copy()
        if impedance is not None:
            m.eq_solimp[:, 0] = impedance
            m.eq_solimp[:, 1] = impedance
        try:
            self.set_state(q, qd)
            d.ctrl[:] = ctrl
            mujoco.mj_forward(m, d)
            return d.qacc[self.tree_v].copy()
        finally:
            m.eq_solimp[:] = saved

    def closure_jacobian(self):
        """The loop closures' Jacobian (3 rows per limb: end site minus `to` site) and
        Jdot qvel, at the current qpos, qvel (after mj_forward or set_state)."""
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        rows, bias = [], []
        for limb in self.limbs:
            jp_e, _ = self._site_jacobians(limb.site_end)
            jp_t, _ = self._site_jacobians(limb.site_to)
            jpd_e, _ = self._site_jacobian_rates(limb.site_end)
            jpd_t, _ = self._site_jacobian_rates(limb.site_to)
            rows.append(jp_e - jp_t)
            bias.append((jpd_e - jpd_t) @ d.qvel)
        for y in self.dyads:
            jp_e, _ = self._site_jacobians(y.site_end)
            jp_t, _ = self._site_jacobians(y.site_to)
            jpd_e, _ = self._site_jacobian_rates(y.site_end)
            jpd_t, _ = self._site_jacobian_rates(y.site_to)
            rows.append(jp_e - jp_t)
            bias.append((jpd_e - jpd_t) @ d.qvel)
        return np.vstack(rows), np.concatenate(bias)

    def forward_rigid(self, q, qd, ctrl):
        """Exact constrained accelerations from MuJoCo's M, bias, actuator forces,
        constraint Jacobian and Jdot qdot (no softness); tree qacc."""
        m, d = self.model, self.data
        self.set_state(q, qd)
        d.ctrl[:] = ctrl
        mujoco.mj_forward(m, d)
        mass = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, mass)
        rhs = d.qfrc_actuator + d.qfrc_passive - d.qfrc_bias
        jac, jdot_qvel = self.closure_jacobian()
        k = jac.shape[0]
        kkt = np.block([[mass, jac.T], [jac, np.zeros((k, k))]])
        sol = np.linalg.solve(kkt, np.concatenate([rhs, -jdot_qvel]))
        return sol[: m.nv][self.tree_v]

    def without_floor(self, fn, *args):
        """fn(*args) with the tree bodies' floored inertias and masses set back to exactly
        zero (which MuJoCo's compiler refuses, but its run-time dynamics accept)."""
        saved = self.model.body_inertia.copy()
        saved_mass = self.model.body_mass.copy()
        for b, k in self.tree_floor:
            self.model.body_inertia[b, k] = 0.0
        for b in self.mass_floor:
            self.model.body_mass[b] = 0.0
        try:
            return fn(*args)
        finally:
            self.model.body_inertia[:] = saved
            self.model.body_mass[:] = saved_mass

    def inverse_projected(self, q, qd, qdd, ctrl):
        """(S^T qfrc_inverse, S^T qfrc_actuator(ctrl)) with the loop closures disabled."""
        m, d = self.model, self.data
        s = self.velocity_map(q)
        qacc = self.set_state(q, qd, qdd)
        saved = m.opt.disableflags
        m.opt.disableflags = saved | int(mujoco.mjtDisableBit.mjDSBL_EQUALITY)
        try:
            d.qacc[:] = qacc
            d.ctrl[:] = ctrl
            mujoco.mj_inverse(m, d)
            mujoco.mj_fwdActuation(m, d)
            return s.T @ d.qfrc_inverse, s.T @ d.qfrc_actuator
        finally:
            m.opt.disableflags = saved


# ---------------------------------------------------------------------------------------
# states


def swing_state(t):
    """(q, qd, qdd) of the reference swing at time t, differentiated analytically."""
    w = 2.0 * math.pi / SWING_PERIOD
    y = SWING_AMPLITUDE * math.sin(w * t)
    yd = SWING_AMPLITUDE * w * math.cos(w * t)
    ydd = -SWING_AMPLITUDE * w * w * math.sin(w * t)
    z = SWING_HEIGHT
    r2 = y * y + z * z
    s = math.sqrt(r2)
    # phi = -atan2(y, z); psi = -phi.
    phid = -z * yd / r2
    phidd = -z * (ydd * r2 - 2.0 * y * yd * yd) / (r2 * r2)
    sd = y * yd / s
    sdd = (yd * yd + y * ydd) / s - (y * yd) ** 2 / s**3
    phi = -math.atan2(y, z)
    q = [0.0, phi, s, -phi, 0.0]
    qd = [0.0, phid, sd, -phid, 0.0]
    qdd = [0.0, phidd, sdd, -phidd, 0.0]
    return q, qd, qdd


def random_states(ranges, count, seed):
    """Seeded states: q uniform in the coordinates' ranges, qd uniform within +-half the
    range width per second, qdd within +-the range width per second squared. For the
    reference robot: beta, phi, psi +-0.2, theta +-0.3, s in [0.26, 0.34]."""
    rng = np.random.default_rng(seed)
    lo = np.array([r[0] for r in ranges])
    hi = np.array([r[1] for r in ranges])
    half = 0.5 * (hi - lo)
    out = []
    for _ in range(count):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-1.0, 1.0, len(lo)) * half
        qdd = rng.uniform(-1.0, 1.0, len(lo)) * 2.0 * half
        out.append((list(q), list(qd), list(qdd)))
    return out


# ---------------------------------------------------------------------------------------
# the check


def compare(exported, parakin, states, impedances):
    rows = []
    for q, qd, qdd in states:
        ev = parakin.eval(q, qd, qdd)
        f_r = np.array(ev["f_r"])
        tau_req = np.array(ev["tau_req"])
        qdd = np.array(qdd)
        soft = {imp: exported.forward_soft(q, qd, f_r, imp) for imp in impedances}
        exported.set_state(q, qd)
        mujoco.mj_forward(exported.model, exported.data)
        residual = exported.closure_residual()
        rigid = exported.forward_rigid(q, qd, f_r)
        tau_mj, tau_act = exported.inverse_projected(q, qd, qdd, f_r)
        rigid_nf = exported.without_floor(exported.forward_rigid, q, qd, f_r)
        tau_nf, _ = exported.without_floor(exported.inverse_projected, q, qd, qdd, f_r)
        # MuJoCo's soft solution is a(eps) = a_rigid + c eps + O(eps^2) in the softness
        # eps = (1 - d)/d: Richardson-extrapolate the two stiffest to eps = 0.
        e1, e2 = [(1.0 - d) / d for d in impedances[-2:]]
        a1, a2 = soft[impedances[-2]], soft[impedances[-1]]
        extrapolated = (e1 * a2 - e2 * a1) / (e1 - e2)
        rows.append(
            {
                "q": list(q),
                "qdd": list(qdd),
                "closure_residual": residual,
                "soft": {imp: acc - qdd for imp, acc in soft.items()},
                "extrapolated": extrapolated - qdd,
                "rigid": rigid - qdd,
                "rigid_no_floor": rigid_nf - qdd,
                "tau_no_floor": tau_nf,
                "tau_req": tau_req,
                "tau_mujoco": tau_mj,
                "tau_actuators": tau_act,
                "qdd_scale": float(np.max(np.abs(qdd))),
            }
        )
    return rows


def summarise(rows, impedances):
    def worst(values):
        return float(max(values)) if values else 0.0

    qdd_scale = max(max(r["qdd_scale"] for r in rows), 1e-300)
    tau_scale = max(float(np.max(np.abs(r["tau_req"]))) for r in rows)
    out = {
        "states": len(rows),
        "max_abs_qdd": qdd_scale,
        "max_abs_tau_req": tau_scale,
        "closure_position_residual": worst(r["closure_residual"][0] for r in rows),
        "closure_velocity_residual": worst(r["closure_residual"][1] for r in rows),
    }
    for imp in impedances:
        errs = [np.max(np.abs(r["soft"][imp])) for r in rows]
        rel = [np.max(np.abs(r["soft"][imp])) / max(r["qdd_scale"], 1e-300) for r in rows]
        out[f"forward_mujoco_d{imp}"] = {
            "max_abs": worst(errs),
            "max_rel": worst(rel),
            "max_abs_over_max_qdd": worst(errs) / qdd_scale,
        }
    for key, label in (("extrapolated", "forward_mujoco_extrapolated"),
                       ("rigid", "forward_rigid"),
                       ("rigid_no_floor", "forward_rigid_no_floor")):
        errs = [np.max(np.abs(r[key])) for r in rows]
        out[label] = {
            "max_abs": worst(errs),
            "max_rel": worst(e / max(r["qdd_scale"], 1e-300) for e, r in zip(errs, rows)),
            "max_abs_over_max_qdd": worst(errs) / qdd_scale,
        }
    for key, label in (("tau_mujoco", "inverse_tau"), ("tau_no_floor", "inverse_tau_no_floor")):
        errs = [np.max(np.abs(r[key] - r["tau_req"])) for r in rows]
        rel = [e / np.max(np.abs(r["tau_req"])) for e, r in zip(errs, rows)]
        out[label] = {"max_abs": worst(errs), "max_rel": worst(rel)}
    errs = [np.max(np.abs(r["tau_actuators"] - r["tau_mujoco"])) for r in rows]
    rel = [e / np.max(np.abs(r["tau_mujoco"])) for e, r in zip(errs, rows)]
    out["inverse_actuators"] = {"max_abs": worst(errs), "max_rel": worst(rel)}
    return out


def self_check(exported):
    """The script's own pieces: the analytic swing derivatives against central
    differences; the limb rates of set_state against finite differences of the limb
    geometry along q(tau) = q + tau qd + tau^2/2 qdd (all dofs but the ball joints' spin,
    which the shortest-arc parametrisation does not keep at zero along a path); and the
    limb accelerations by the closure at acceleration level, |J qacc + Jdot qvel|."""
    h = 1e-4
    worst = 0.0
    for t in (0.7, 3.1, 9.4):
        q, qd, qdd = swing_state(t)
        qm, qdm, _ = swing_state(t - h)
        qp, qdp, _ = swing_state(t + h)
        worst = max(worst, max(abs((b - a) / (2 * h) - c) for a, b, c in zip(qm, qp, qd)))
        worst = max(worst, max(abs((b - a) / (2 * h) - c) for a, b, c in zip(qdm, qdp, qdd)))
    m, d = exported.model, exported.data
    spin = [limb.ball_v + 2 for limb in exported.limbs]
    spin += [y.ball_v + 2 for y in exported.dyads]
    # The limbs' slides and the dyads' cranks: their accelerations against differences.
    slides = [limb.slide_v for limb in exported.limbs] + [y.crank_v for y in exported.dyads]
    rate_err = acc_err = closure_acc = 0.0
    for q, qd, qdd in random_states(exported.ranges, 3, 7):
        qacc = exported.set_state(q, qd, qdd)
        qvel = d.qvel.copy()
        jac, jdot_qvel = exported.closure_jacobian()
        closure_acc = max(closure_acc, float(np.max(np.abs(jac @ qacc + jdot_qvel))))

        def qpos_at(tau):
            qq = [a + tau * b + 0.5 * tau * tau * c for a, b, c in zip(q, qd, qdd)]
            exported.set_state(qq, np.zeros(len(q)))
            return d.qpos.copy()

        p_m, p_0, p_p = qpos_at(-h), qpos_at(0.0), qpos_at(h)
        v_m, v_p = np.zeros(m.nv), np.zeros(m.nv)
        mujoco.mj_differentiatePos(m, v_m, h, p_m, p_0)
        mujoco.mj_differentiatePos(m, v_p, h, p_0, p_p)
        v_fd = 0.5 * (v_m + v_p)
        a_fd = (v_p - v_m) / h
        keep = [i for i in range(m.nv) if i not in spin]
        rate_err = max(rate_err, float(np.max(np.abs(v_fd - qvel)[keep])))
        acc_err = max(acc_err, float(np.max(np.abs(a_fd - qacc)[slides])))
    return {
        "swing_derivatives": worst,
        "limb_rates_vs_fd": rate_err,
        "slide_acc_vs_fd": acc_err,
        "closure_acceleration_residual": closure_acc,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parakin", help="parakin binary (default: cargo run -q -p parakin --)")
    ap.add_argument("--spec", help="spec file (default: the embedded reference robot)")
    ap.add_argument("--swing", type=int, default=40, help="states along the swing cycle")
    ap.add_argument("--random", type=int, default=20, help="seeded random states")
    ap.add_argument("--seed", type=int, default=20260601)
    ap.add_argument("--json", action="store_true", help="print the summary as JSON only")
    ap.add_argument("--write-mjcf", help="also write the exported model to this file")
    ap.add_argument("--limb-axial-inertia", type=float,
                    help="override the limb links' axial inertia (the ball joints' spin) in "
                    "the loaded model, to measure its influence (export: 1e-8)")
    # Pass/fail thresholds; the defaults hold with a margin (measured values: README.md).
    ap.add_argument("--tol-exact", type=float, default=1e-6,
                    help="max relative error of the rigid forward (over max |qdd|) and of "
                    "the inverse checks, with the export's 1e-8 inertia floor")
    ap.add_argument("--tol-machine", type=float, default=1e-10,
                    help="the same with the floor removed (machine precision)")
    ap.add_argument("--tol-soft", type=float, default=5e-3,
                    help="max |qacc error| of MuJoCo's own forward at d = 0.9999 (its "
                    "constraint softness), rad/s^2 or m/s^2")
    ap.add_argument("--tol-extrapolated", type=float, default=1e-5,
                    help="max |qacc error| of MuJoCo's forward extrapolated to d = 1")
    args = ap.parse_args()

    start = time.time()
    parakin = Parakin(args.parakin, args.spec)
    xml = parakin.mjcf()
    if args.write_mjcf:
        with open(args.write_mjcf, "w") as f:
            f.write(xml)
    exported = Exported(xml)
    if args.limb_axial_inertia is not None:
        m = exported.model
        for limb in exported.limbs:
            for part in ("lower", "upper"):
                b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{limb.name}.{part}")
                m.body_inertia[b, 2] = args.limb_axial_inertia
    impedances = [0.99, 0.999, 0.9999]
    reference = exported.mechanism == "three_platform" and exported.dof == 5
    swing = [swing_state(SWING_PERIOD * k / args.swing) for k in range(args.swing)]
    rand = random_states(exported.ranges, args.random, args.seed)
    results = {
        "mujoco": mujoco.__version__,
        "model": {
            "nq": exported.model.nq, "nv": exported.model.nv, "nu": exported.model.nu,
            "neq": exported.model.neq, "nbody": exported.model.nbody,
        },
        "self_check": self_check(exported),
        "mechanism": exported.mechanism,
    }
    sets = (["swing"] if reference and args.swing > 0 else []) + ["random"]
    if reference and args.swing > 0:
        results["swing"] = summarise(compare(exported, parakin, swing, impedances), impedances)
    results["random"] = summarise(compare(exported, parakin, rand, impedances), impedances)
    results["seconds"] = time.time() - start
    results["parakin_calls"] = parakin.calls

    failures = []
    for name in sets:
        r = results[name]

        def over(key, field, tol):
            if r[key][field] > tol:
                failures.append(f"{name}: {key} {field} {r[key][field]:.3g} > {tol}")

        over("forward_rigid", "max_abs_over_max_qdd", args.tol_exact)
        over("inverse_tau", "max_rel", args.tol_exact)
        over("inverse_actuators", "max_rel", args.tol_exact)
        over("forward_rigid_no_floor", "max_abs_over_max_qdd", args.tol_machine)
        over("inverse_tau_no_floor", "max_rel", args.tol_machine)
        over("forward_mujoco_d0.9999", "max_abs", args.tol_soft)
        over("forward_mujoco_extrapolated", "max_abs", args.tol_extrapolated)
        if r["closure_position_residual"] > 1e-12 or r["closure_velocity_residual"] > 1e-10:
            failures.append(f"{name}: limb states do not satisfy the loop closures")
    sc = results["self_check"]
    if (sc["swing_derivatives"] > 1e-7 or sc["limb_rates_vs_fd"] > 1e-6
            or sc["slide_acc_vs_fd"] > 1e-5 or sc["closure_acceleration_residual"] > 1e-10):
        failures.append(f"self check failed: {sc}")
    results["failures"] = failures

    if args.json:
        print(json.dumps(results, indent=2, default=float))
    else:
        report(results)
    return 1 if failures else 0


def report(r):
    print(f"MuJoCo {r['mujoco']}; model nq={r['model']['nq']} nv={r['model']['nv']} "
          f"nu={r['model']['nu']} neq={r['model']['neq']} nbody={r['model']['nbody']}")
    sc = r["self_check"]
    print(f"self check: swing derivatives vs central differences {sc['swing_derivatives']:.1e}; "
          f"limb qvel vs finite differences {sc['limb_rates_vs_fd']:.1e}, slide qacc "
          f"{sc['slide_acc_vs_fd']:.1e}; closure |J qacc + Jdot qvel| "
          f"{sc['closure_acceleration_residual']:.1e}")
    for name in ("swing", "random"):
        if name not in r:
            continue
        s = r[name]
        print(f"\n{name}: {s['states']} states, max|qdd| = {s['max_abs_qdd']:.4g}, "
              f"max|tau_req| = {s['max_abs_tau_req']:.4g}; closure residual at the set "
              f"states: position {s['closure_position_residual']:.1e} m, velocity "
              f"{s['closure_velocity_residual']:.1e} m/s")
        print(f"  {'check':<34} {'max abs err':>12} {'max rel err':>12} {'abs / max|qdd|':>15}")
        for key, value in s.items():
            if isinstance(value, dict):
                extra = value.get("max_abs_over_max_qdd")
                extra = f"{extra:15.2e}" if extra is not None else ""
                print(f"  {key:<34} {value['max_abs']:12.2e} {value['max_rel']:12.2e} {extra}")
    print(f"\n{r['parakin_calls']} parakin calls, {r['seconds']:.1f} s")
    if r["failures"]:
        print("FAILED:\n  " + "\n  ".join(r["failures"]))
    else:
        print("all checks passed")


if __name__ == "__main__":
    sys.exit(main())
