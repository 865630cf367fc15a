"""Visual servoing: pinhole camera, interaction matrices, IBVS and PBVS, simulated.

Taught in lesson ``10_visual_servoing``.

Conventions
-----------
* Poses are 4x4 homogeneous transforms named ``X_AB`` (frame B expressed in frame A); ``X_WC``
  is the camera in the world. Camera frame: z along the optical axis, x right, y down.
* A camera twist ``(v, omega)`` is expressed in the camera frame. A point fixed in the world has,
  in camera coordinates, ``Pdot = -v - omega x P``.
* Normalised image coordinates ``x = X/Z, y = Y/Z``; pixels ``u = f_x x + c_x, v = f_y y + c_y``
  with the intrinsics ``K = [[f_x, 0, c_x], [0, f_y, c_y], [0, 0, 1]]``.
* Quaternions, where used, are scipy's **scalar-last** ``(x, y, z, w)``. (The textbook chapter in
  the sources multiplies quaternions unpacked as ``(w, x, y, z)`` but returns ``(x, y, z, w)``
  and inverts them as ``(x, y, z, w)``: lesson 10 shows what that does.)

The point-feature interaction matrix (Chaumette and Hutchinson, IEEE RAM 2006), ``sdot = L (v, omega)``:

    L = [[-1/Z, 0, x/Z, x y, -(1 + x^2), y],
         [0, -1/Z, y/Z, 1 + y^2, -x y, -x]]
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .validation import as_float_array

__all__ = [
    "intrinsics",
    "project",
    "to_normalised",
    "interaction_matrix",
    "interaction_matrix_pixels",
    "twist_exp",
    "pose",
    "ibvs_step",
    "simulate_ibvs",
    "simulate_pbvs",
]


def intrinsics(f: float, cx: float, cy: float, fy: float | None = None) -> np.ndarray:
    """The 3x3 intrinsic matrix of a pinhole camera (pixels)."""
    fy = f if fy is None else fy
    return np.array([[f, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def _check_depth(Z):
    Z = as_float_array(Z, "Z")
    if np.any(Z <= 0):
        raise ValueError(f"Z must be positive (points in front of the camera), got min {Z.min():g}")
    return Z


def project(P_C, K=None) -> np.ndarray:
    """Project camera-frame points (N, 3) to normalised coordinates (N, 2), or pixels if ``K`` is given."""
    P = as_float_array(P_C, "P_C").reshape(-1, 3)
    Z = _check_depth(P[:, 2])
    xy = P[:, :2] / Z[:, None]
    if K is None:
        return xy
    K = as_float_array(K, "K")
    return xy @ K[:2, :2].T + K[:2, 2]


def to_normalised(uv, K) -> np.ndarray:
    """Pixels (N, 2) to normalised coordinates (N, 2)."""
    uv = as_float_array(uv, "uv").reshape(-1, 2)
    K = as_float_array(K, "K")
    return (uv - K[:2, 2]) / np.array([K[0, 0], K[1, 1]])


def interaction_matrix(x, y, Z) -> np.ndarray:
    """Interaction matrix of a point feature in normalised coordinates, shape (2, 6).

    Examples
    --------
    >>> interaction_matrix(0.0, 0.0, 2.0)
    array([[-0.5,  0. ,  0. ,  0. , -1. ,  0. ],
           [ 0. , -0.5,  0. ,  1. , -0. , -0. ]])
    """
    Z = float(_check_depth(Z))
    x, y = float(x), float(y)
    return np.array([[-1 / Z, 0.0, x / Z, x * y, -(1 + x * x), y], [0.0, -1 / Z, y / Z, 1 + y * y, -x * y, -x]])


def interaction_matrix_pixels(u, v, Z, K) -> np.ndarray:
    """Interaction matrix of a point feature in pixels, shape (2, 6): ``diag(f_x, f_y) L(x, y, Z)``.

    Examples
    --------
    >>> interaction_matrix_pixels(200, 300, 2.0, intrinsics(800, 500, 500))
    array([[-400. ,    0. , -150. ,   75. , -912.5, -200. ],
           [   0. , -400. , -100. ,  850. ,  -75. ,  300. ]])
    """
    K = as_float_array(K, "K")
    if K.shape != (3, 3):
        raise ValueError(f"K must be the 3x3 intrinsic matrix, got shape {K.shape}")
    x, y = to_normalised([[u, v]], K)[0]
    return np.diag([K[0, 0], K[1, 1]]) @ interaction_matrix(x, y, Z)


def twist_exp(twist, dt: float) -> np.ndarray:
    """4x4 transform of moving with the body twist ``(v, omega)`` for ``dt`` seconds (exact exponential)."""
    twist = as_float_array(twist, "twist")
    v, w = twist[:3] * dt, twist[3:] * dt
    theta = np.linalg.norm(w)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if theta < 1e-12:
        R, V = np.eye(3) + W, np.eye(3) + W / 2
    else:
        A = np.sin(theta) / theta
        B = (1 - np.cos(theta)) / theta**2
        C = (theta - np.sin(theta)) / theta**3
        R = np.eye(3) + A * W + B * W @ W
        V = np.eye(3) + B * W + C * W @ W
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, V @ v
    return X


def pose(rotvec=(0, 0, 0), translation=(0, 0, 0)) -> np.ndarray:
    """4x4 transform from a rotation vector (radians) and a translation."""
    X = np.eye(4)
    X[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    X[:3, 3] = translation
    return X


def _camera_points(X_WC, P_W):
    X_CW = np.linalg.inv(X_WC)
    return P_W @ X_CW[:3, :3].T + X_CW[:3, 3]


def _stacked_L(xy, Z):
    return np.vstack([interaction_matrix(x, y, z) for (x, y), z in zip(xy, Z)])


def ibvs_step(s, s_star, Z, Z_star=None, gain: float = 1.0, depth: str = "current") -> np.ndarray:
    """IBVS camera twist ``-gain L^+ (s - s*)`` for stacked normalised features (N, 2).

    ``depth``: "current" (L at the current features and depths), "desired" (at ``s*``, ``Z*``) or
    "mean" (the average of both matrices).
    """
    s, s_star = as_float_array(s, "s").reshape(-1, 2), as_float_array(s_star, "s_star").reshape(-1, 2)
    e = (s - s_star).ravel()
    if depth == "current":
        L = _stacked_L(s, Z)
    elif depth == "desired":
        L = _stacked_L(s_star, Z_star)
    elif depth == "mean":
        L = 0.5 * (_stacked_L(s, Z) + _stacked_L(s_star, Z_star))
    else:
        raise ValueError(f"depth must be 'current', 'desired' or 'mean', got {depth!r}")
    return -gain * np.linalg.pinv(L) @ e


def simulate_ibvs(P_W, X_WC0, X_WC_star, T: float = 5.0, dt: float = 0.01, gain: float = 1.0, depth: str = "current"):
    """Simulate IBVS on world points ``P_W`` (N, 3) from ``X_WC0`` toward the view from ``X_WC_star``.

    Returns a dict: ``t``, ``error`` (steps, 2N), ``X_WC`` (steps, 4, 4), ``twist`` (steps, 6), and
    ``failed`` (a point went behind the camera or the camera ran away).
    """
    P_W = as_float_array(P_W, "P_W").reshape(-1, 3)
    P_star = _camera_points(X_WC_star, P_W)
    s_star, Z_star = project(P_star), P_star[:, 2]
    X = np.array(X_WC0, float)
    rec = {"t": [], "error": [], "X_WC": [], "twist": []}
    failed = False
    for k in range(int(round(T / dt))):
        P_C = _camera_points(X, P_W)
        if np.any(P_C[:, 2] <= 1e-3) or np.abs(X[:3, 3]).max() > 1e3:
            failed = True
            break
        s = project(P_C)
        twist = ibvs_step(s, s_star, P_C[:, 2], Z_star, gain, depth)
        for key, val in zip(rec, (k * dt, (s - s_star).ravel(), X.copy(), twist)):
            rec[key].append(val)
        X = X @ twist_exp(twist, dt)
    out = {k: np.array(v) for k, v in rec.items()}
    out["failed"] = failed
    return out


def simulate_pbvs(X_WC0, X_WC_star, T: float = 5.0, dt: float = 0.01, gain: float = 1.0, P_W=None):
    """PBVS: ``v = -gain R^T t``-style control on the pose error ``X_C*C = X_WC*^-1 X_WC``.

    With ``(t, theta u)`` the translation and rotation vector of the error, the twist in the
    current camera frame is ``v = -gain R^T t, omega = -gain theta u`` (the camera moves along a
    straight line in space and rotates about a fixed axis). Feature errors are recorded when
    ``P_W`` is given.
    """
    X = np.array(X_WC0, float)
    X_star_inv = np.linalg.inv(X_WC_star)
    rec = {"t": [], "X_WC": [], "twist": [], "error": []}
    if P_W is not None:
        P_W = as_float_array(P_W, "P_W").reshape(-1, 3)
        s_star = project(_camera_points(X_WC_star, P_W))
    for k in range(int(round(T / dt))):
        E = X_star_inv @ X  # current camera in the desired camera frame
        R, t = E[:3, :3], E[:3, 3]
        theta_u = Rotation.from_matrix(R).as_rotvec()
        twist = np.concatenate([-gain * R.T @ t, -gain * theta_u])
        rec["t"].append(k * dt)
        rec["X_WC"].append(X.copy())
        rec["twist"].append(twist)
        if P_W is not None:
            rec["error"].append((project(_camera_points(X, P_W)) - s_star).ravel())
        X = X @ twist_exp(twist, dt)
    return {k: np.array(v) for k, v in rec.items()}
