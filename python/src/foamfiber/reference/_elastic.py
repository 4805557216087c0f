"""Elastic joints: material frames, joint rotations, bending and twisting moments.

Implements ``docs/model.md`` section 9 (the block system that couples these
moments to the joint forces lives in :mod:`._model`). Everything here is a plain
per-joint formula on 3-vectors and 3x3 matrices, vectorised over leading axes,
so that it translates one to one to C++/Eigen.

Frames (thesis 2.1)
    Segment ``i`` carries the right-handed orthonormal frame
    ``R_i = [x_i, y_i, z_i]`` (columns, global components), ``x_i = y_i x z_i``.

Joint rotation
    Joint ``j`` (between ``i = j-1`` and ``i+1 = j``) has the relative rotation
    ``Q_j = R_i^T R_{i+1}`` and its rotation vector ``theta_j = log(Q_j)``, in the
    material coordinates of segment ``i`` (identical in those of ``i+1``, since
    ``Q theta = theta``). Its ``x, y`` components are the bending angles, its
    ``z`` component the twisting angle (Schmid et al. 2000; Lindstrom & Uesaka 2007).

Elastic energy and moment
    ``U_j = 1/2 dtheta^T K_j dtheta``, ``dtheta = theta_j - theta0_j``,
    ``K_j = diag(k_b, k_b, k_t)``. The moment conjugate to it (virtual work) acts
    as ``+Y_j`` on segment ``i`` and ``-Y_j`` on segment ``i+1``:
    ``Y_j = R_i J^{-T}(theta_j) K_j dtheta``, with the inverse left Jacobian of
    SO(3) ``J^{-1}(t) = I - [t]/2 + beta(|t|) [t]^2``,
    ``beta(a) = (1 - (a/2) cot(a/2))/a^2``. Its tangent (Gauss-Newton part, SPD)
    is ``R_i J^{-T} K_j J^{-1} R_i^T``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, cast, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Elasticity",
    "JointState",
    "elastic_joint_state",
    "frame_matrices",
    "inverse_jacobian_transposed",
    "joint_stiffness",
    "orthonormalised",
    "parallel_transport_frames",
    "rotation_log",
    "second_moments",
]

FloatArray = NDArray[np.float64]
JointMoments = Literal["implicit", "explicit"]

#: Poisson ratio used for the default shear modulus ``G = E/(2(1 + nu))``.
DEFAULT_POISSON_RATIO: float = 0.3


def _frozen(x: ArrayLike | None, name: str) -> FloatArray | None:
    if x is None:
        return None
    arr = np.array(x, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, kw_only=True, eq=False)
class Elasticity:
    """Elastic (bending and twisting) joints, ``docs/model.md`` section 9.

    Parameters
    ----------
    young_modulus : float or array_like
        Young's modulus ``E`` [Pa]; a scalar, or (reference only, e.g. for a
        vectorised stiffness sweep) an array broadcastable to ``(F, N-1)`` (per joint).
    shear_modulus : float or array_like, optional
        Shear modulus ``G`` [Pa], same shapes as ``E``; default ``E/(2(1 + 0.3))``.
    damping_time : float
        Kelvin-Voigt retardation time ``tau_d`` [s] (``>= 0``): a damping moment
        ``tau_d`` times the elastic tangent applied to the relative angular
        velocity (an internal viscosity ``tau_d E`` in bending, ``tau_d G`` in
        twisting). Default 0.
    equilibrium : array_like, optional
        Equilibrium relative rotation vectors ``theta0`` [rad] per joint, in the
        material frame of the first segment of the joint, broadcastable to
        ``(F, N-1, 3)``. ``None`` (default): straight and untwisted. A uniform
        intrinsic curvature ``(kappa_x, kappa_y)`` [1/m] and twist ``tau`` [rad/m]
        give ``theta0_j = l_joint,j (kappa_x, kappa_y, tau)``.
    moments : {"implicit", "explicit"}
        ``implicit`` (default): the moments are linearised in the new angular
        velocities and solved with the joint forces (stable at any step);
        ``explicit``: evaluated at the start of the step (for comparison only,
        unstable above the bending time scale).

    """

    young_modulus: float | FloatArray
    shear_modulus: float | FloatArray | None = None
    damping_time: float = 0.0
    equilibrium: FloatArray | None = None
    moments: JointMoments = "implicit"

    def __post_init__(self) -> None:
        e_mod = np.array(self.young_modulus, dtype=np.float64)
        if not np.all(e_mod >= 0.0) or not np.all(np.isfinite(e_mod)):
            raise ValueError(f"young_modulus must be finite and >= 0, got {self.young_modulus!r}")
        if self.shear_modulus is None:
            g_mod = e_mod / (2.0 * (1.0 + DEFAULT_POISSON_RATIO))
        else:
            g_mod = np.array(self.shear_modulus, dtype=np.float64)
        if not np.all(g_mod >= 0.0) or not np.all(np.isfinite(g_mod)):
            raise ValueError(f"shear_modulus must be finite and >= 0, got {self.shear_modulus!r}")
        e_mod.setflags(write=False)
        g_mod.setflags(write=False)
        object.__setattr__(self, "young_modulus", e_mod)
        object.__setattr__(self, "shear_modulus", g_mod)
        if not (self.damping_time >= 0.0 and math.isfinite(self.damping_time)):
            raise ValueError(f"damping_time must be finite and >= 0, got {self.damping_time!r}")
        if self.moments not in get_args(JointMoments):
            allowed = get_args(JointMoments)
            raise ValueError(f"moments = {self.moments!r}; expected one of {allowed}")
        eq = _frozen(self.equilibrium, "equilibrium")
        if eq is not None and (eq.ndim == 0 or eq.shape[-1] != 3):
            raise ValueError(f"equilibrium must have a last axis of length 3, got {eq.shape}")
        object.__setattr__(self, "equilibrium", eq)


# --------------------------------------------------------------------------- #
# geometry of the cross-section and of the joints
# --------------------------------------------------------------------------- #
def second_moments(d: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Second moment of area and polar moment of a circular cross-section.

    Parameters
    ----------
    d : array_like
        Diameter [m], any shape.

    Returns
    -------
    i_a, j_p : ndarray
        ``I_a = pi d^4/64`` and ``J = pi d^4/32`` [m^4], shape of ``d``.

    """
    d4 = np.asarray(d, dtype=np.float64) ** 4
    return math.pi * d4 / 64.0, math.pi * d4 / 32.0


def joint_stiffness(
    d: FloatArray,
    l: FloatArray,  # noqa: E741
    young_modulus: ArrayLike,
    shear_modulus: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Bending and twisting stiffness of the joints of each fibre.

    The two half-segments adjacent to joint ``j`` act as springs in series:
    ``k_b = E / (l_i/(2 I_i) + l_{i+1}/(2 I_{i+1}))``, likewise ``k_t`` with
    ``G`` and ``J``. For equal segments this is ``E I_a / l_joint`` and
    ``G J / l_joint`` with ``l_joint = (l_i + l_{i+1})/2``.

    Parameters
    ----------
    d, l : ndarray, shape (F, N)
        Segment diameters and lengths [m].
    young_modulus, shear_modulus : array_like
        ``E``, ``G`` [Pa], broadcastable to (F, N-1).

    Returns
    -------
    k_b, k_t : ndarray, shape (F, N-1)
        Bending and twisting stiffness [N m/rad].

    """
    i_a, j_p = second_moments(d)
    flex_b = 0.5 * l / i_a  # [1/m^3]
    flex_t = 0.5 * l / j_p
    shape = (d.shape[0], d.shape[1] - 1)
    e_mod = np.broadcast_to(np.asarray(young_modulus, dtype=np.float64), shape)
    g_mod = np.broadcast_to(np.asarray(shear_modulus, dtype=np.float64), shape)
    k_b = e_mod / (flex_b[:, :-1] + flex_b[:, 1:])
    k_t = g_mod / (flex_t[:, :-1] + flex_t[:, 1:])
    return k_b, k_t


# --------------------------------------------------------------------------- #
# frames
# --------------------------------------------------------------------------- #
def frame_matrices(y: FloatArray, z: FloatArray) -> FloatArray:
    """Frames ``R = [x, y, z]`` (columns) with ``x = y x z``.

    Parameters
    ----------
    y, z : ndarray, shape (..., 3)
        Orthonormal unit vectors [-].

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Rotation matrices from material to global components.

    """
    x = np.cross(y, z)
    return np.stack((x, y, z), axis=-1)


def orthonormalised(y: FloatArray, z: FloatArray) -> FloatArray:
    """One Gram-Schmidt step: ``y - (y.z) z``, normalised (``z`` assumed unit).

    Parameters
    ----------
    y : ndarray, shape (..., 3)
        Vector to orthonormalise [-].
    z : ndarray, shape (..., 3)
        Unit axis [-].

    Returns
    -------
    ndarray, shape (..., 3)
        Unit vector perpendicular to ``z`` (to round-off).

    """
    yp = y - np.einsum("...a,...a->...", y, z)[..., None] * z
    return cast(FloatArray, yp / np.sqrt(np.einsum("...a,...a->...", yp, yp))[..., None])


def parallel_transport_frames(z: ArrayLike) -> FloatArray:
    """Untwisted ``y`` axes along each chain (parallel transport).

    ``y_0`` is the global axis least aligned with ``z_0``, made perpendicular to
    it; ``y_{i+1}`` is ``y_i`` carried by the smallest rotation that takes
    ``z_i`` to ``z_{i+1}`` (``v = z_i x z_{i+1}``, ``c = z_i . z_{i+1}``:
    ``y + v x y + v x (v x y)/(1 + c)``; ``y`` unchanged if ``1 + c < 1e-12``),
    then orthonormalised. The joint rotations of these frames have no twist
    component.

    Parameters
    ----------
    z : array_like, shape (F, N, 3)
        Unit axes [-].

    Returns
    -------
    ndarray, shape (F, N, 3)
        Unit ``y`` axes perpendicular to ``z`` [-].

    """
    za = np.asarray(z, dtype=np.float64)
    n_s = za.shape[1]
    y = np.empty_like(za)
    z0 = za[:, 0]
    k = np.argmin(np.abs(z0), axis=-1)
    ref = np.eye(3)[k]
    y[:, 0] = orthonormalised(ref, z0)
    for i in range(n_s - 1):
        a, b, yi = za[:, i], za[:, i + 1], y[:, i]
        v = np.cross(a, b)
        c = np.einsum("fa,fa->f", a, b)
        ok = (1.0 + c) > 1e-12
        denom = np.where(ok, 1.0 + c, 1.0)
        vy = np.cross(v, yi)
        moved = yi + vy + np.cross(v, vy) / denom[:, None]
        y[:, i + 1] = orthonormalised(np.where(ok[:, None], moved, yi), b)
    return y


# --------------------------------------------------------------------------- #
# SO(3) logarithm and Jacobian
# --------------------------------------------------------------------------- #
def rotation_log(q_mat: FloatArray) -> FloatArray:
    """Rotation vector of rotation matrices (logarithm map), via the quaternion.

    The unit quaternion ``(w, v)`` is taken with Shepperd's method (the largest of
    ``tr Q, Q_00, Q_11, Q_22`` selects the formula, which gives ``4 q_k (w, v)`` with
    ``|4 q_k| >= 2``, then normalised), its sign chosen with ``w >= 0``, and
    ``theta = 2 atan2(|v|, w) v/|v|`` (``2 v/w`` when ``|v| = 0``): angle in
    ``[0, pi]``, accurate to round-off near 0 and near ``pi``.

    Parameters
    ----------
    q_mat : ndarray, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 3)
        Rotation vectors ``theta`` [rad] with ``exp([theta]) = Q``.

    """
    m = q_mat
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    tr = m00 + m11 + m22
    s21, s12 = m[..., 2, 1], m[..., 1, 2]
    s02, s20 = m[..., 0, 2], m[..., 2, 0]
    s10, s01 = m[..., 1, 0], m[..., 0, 1]
    # the four branches of Shepperd's method: (w, x, y, z) * 4 * pivot
    piv = np.stack((tr, m00, m11, m22), axis=-1)
    branch = np.argmax(piv, axis=-1)
    cand = np.stack(
        (
            np.stack((1.0 + tr, s21 - s12, s02 - s20, s10 - s01), axis=-1),
            np.stack((s21 - s12, 1.0 + m00 - m11 - m22, s01 + s10, s02 + s20), axis=-1),
            np.stack((s02 - s20, s01 + s10, 1.0 - m00 + m11 - m22, s12 + s21), axis=-1),
            np.stack((s10 - s01, s02 + s20, s12 + s21, 1.0 - m00 - m11 + m22), axis=-1),
        ),
        axis=-2,
    )  # (..., 4 branches, 4 components)
    q = np.take_along_axis(cand, branch[..., None, None], axis=-2)[..., 0, :]
    # branch k gives 4 q_k (w, x, y, z) with 4 q_k^2 >= 1 (the largest q_k^2): normalise
    q = q / np.sqrt(np.einsum("...a,...a->...", q, q))[..., None]
    q = np.where(q[..., :1] < 0.0, -q, q)
    qw, qv = q[..., 0], q[..., 1:]
    s = np.sqrt(np.einsum("...a,...a->...", qv, qv))
    pos = s > 0.0
    factor = np.where(pos, 2.0 * np.arctan2(s, qw) / np.where(pos, s, 1.0), 2.0 / qw)
    return cast(FloatArray, factor[..., None] * qv)


def _beta(angle: FloatArray) -> FloatArray:
    """``beta(a) = (1 - (a/2) cot(a/2))/a^2`` (series below 1e-2; ``1/12`` at 0)."""
    small = angle < 1e-2
    a = np.where(small, 1.0, angle)
    half = 0.5 * a
    exact = (1.0 - half * np.cos(half) / np.sin(half)) / (a * a)
    a2 = angle * angle
    series = 1.0 / 12.0 + a2 * (1.0 / 720.0 + a2 / 30240.0)
    return np.where(small, series, exact)


def _cross_mat(t: FloatArray) -> FloatArray:
    """Cross-product matrices ``[t]`` with ``[t] a = t x a``, shape (..., 3, 3)."""
    out = np.zeros((*t.shape, 3))
    out[..., 0, 1] = -t[..., 2]
    out[..., 0, 2] = t[..., 1]
    out[..., 1, 0] = t[..., 2]
    out[..., 1, 2] = -t[..., 0]
    out[..., 2, 0] = -t[..., 1]
    out[..., 2, 1] = t[..., 0]
    return out


def inverse_jacobian_transposed(theta: FloatArray) -> FloatArray:
    """``J^{-T}(theta) = I + [theta]/2 + beta [theta]^2`` (inverse left Jacobian, transposed).

    ``exp([d]) exp([theta]) = exp([theta + J^{-1}(theta) d + O(d^2)])``, with
    ``J^{-1} = I - [theta]/2 + beta(|theta|) [theta]^2``.

    Parameters
    ----------
    theta : ndarray, shape (..., 3)
        Rotation vectors [rad], ``|theta| <= pi``.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    """
    angle = np.sqrt(np.einsum("...a,...a->...", theta, theta))
    t = _cross_mat(theta)
    return np.eye(3) + 0.5 * t + _beta(angle)[..., None, None] * (t @ t)


# --------------------------------------------------------------------------- #
# the joints of a set of fibres
# --------------------------------------------------------------------------- #
@dataclass(frozen=True, eq=False)
class JointState:
    """Elastic state of the joints, evaluated at one instant.

    Attributes
    ----------
    theta : ndarray, shape (F, N-1, 3)
        Relative rotation vectors ``theta_j`` in the frame of segment ``j-1`` [rad].
    moment : ndarray, shape (F, N-1, 3)
        Elastic moments ``Y_j`` (global components) [N m], on segment ``j-1`` as
        ``+Y_j``, on segment ``j`` as ``-Y_j``.
    tangent : ndarray, shape (F, N-1, 3, 3)
        ``R_{j-1} J^{-T} K_j J^{-1} R_{j-1}^T`` [N m/rad], symmetric positive
        semi-definite.
    energy : ndarray, shape (F, N-1)
        ``1/2 dtheta^T K_j dtheta`` [J].

    """

    theta: FloatArray
    moment: FloatArray
    tangent: FloatArray
    energy: FloatArray


def elastic_joint_state(
    y: FloatArray,
    z: FloatArray,
    d: FloatArray,
    l: FloatArray,  # noqa: E741
    elasticity: Elasticity,
) -> JointState:
    """Relative rotations, moments, tangents and energies of all joints.

    Parameters
    ----------
    y, z : ndarray, shape (F, N, 3)
        Orthonormal frame axes of the segments [-].
    d, l : ndarray, shape (F, N)
        Diameters and lengths [m].
    elasticity : Elasticity
        Moduli and equilibrium rotations.

    Returns
    -------
    JointState
        Arrays over the ``N-1`` joints of each fibre.

    Raises
    ------
    ValueError
        If ``elasticity.equilibrium`` does not broadcast to (F, N-1, 3).

    """
    n_f, n_s = z.shape[:2]
    frames = frame_matrices(y, z)  # (F, N, 3, 3)
    r_a = frames[:, :-1]
    q_rel = np.swapaxes(r_a, -1, -2) @ frames[:, 1:]
    theta = rotation_log(q_rel)
    if elasticity.equilibrium is None:
        dtheta = theta
    else:
        try:
            theta0 = np.broadcast_to(elasticity.equilibrium, (n_f, n_s - 1, 3))
        except ValueError as exc:
            raise ValueError(
                f"equilibrium has shape {elasticity.equilibrium.shape}, "
                f"expected (F, N-1, 3) = {(n_f, n_s - 1, 3)}"
            ) from exc
        dtheta = theta - theta0
    assert elasticity.shear_modulus is not None  # set by Elasticity.__post_init__
    k_b, k_t = joint_stiffness(d, l, elasticity.young_modulus, elasticity.shear_modulus)
    kdiag = np.stack((k_b, k_b, k_t), axis=-1)  # (F, N-1, 3)
    u = kdiag * dtheta
    jit = inverse_jacobian_transposed(theta)  # J^{-T}
    moment_body = (jit @ u[..., None])[..., 0]
    moment = (r_a @ moment_body[..., None])[..., 0]
    # J^{-T} K J^{-1}, K diagonal: (jit * kdiag[..., None, :]) @ jit^T
    tan_body = (jit * kdiag[..., None, :]) @ np.swapaxes(jit, -1, -2)
    tangent = r_a @ tan_body @ np.swapaxes(r_a, -1, -2)
    energy = 0.5 * np.einsum("...a,...a->...", dtheta, u)
    return JointState(theta, moment, tangent, energy)
