"""An independent Eq. 2 response for tests: scipy's lsim of each joint's transfer function, driven by the route."""

import numpy as np
from scipy import signal
from scipy.interpolate import CubicSpline

JOINT_ORDER = ("ankle", "knee", "hip")


def eq2_response(config, route, t):
    """(q, qd, qdd) (len(t), 3) at times ``t`` (s, a uniform grid from 0): scipy's not-a-knot CubicSpline
    through the route's samples, its last sample held after the end, through each joint's Eq. 2 transfer
    function 1 / (w^2 s^2 + 2 w zeta s + 1) and its s G(s) for the speed (scipy.signal.lsim, linear input
    interpolation, from rest at the first sample); the acceleration from Eq. 2 itself."""
    u = CubicSpline(route.t, route.q, bc_type="not-a-knot")(np.minimum(t, route.t[-1]))
    q, qd, qdd = (np.empty_like(u) for _ in range(3))
    for j, name in enumerate(JOINT_ORDER):
        m = getattr(config.motor, name)
        den = [m.omega_s**2, 2 * m.omega_s * m.zeta, 1.0]
        _, y, _ = signal.lsim(signal.lti([1.0], den), u[:, j] - u[0, j], t)
        _, qd[:, j], _ = signal.lsim(signal.lti([1.0, 0.0], den), u[:, j] - u[0, j], t)
        q[:, j] = y + u[0, j]
        qdd[:, j] = (u[:, j] - q[:, j] - 2 * m.omega_s * m.zeta * qd[:, j]) / m.omega_s**2
    return q, qd, qdd


def eq2_every_ms(config, route, end_s, every=1):
    """(t, q, qd, qdd): ``eq2_response`` on a 1 ms grid from 0 to ``end_s`` (s), every ``every``-th sample
    (every=10: the route's and the evaluation's 10 ms times)."""
    fine = np.arange(round(end_s / 1e-3) + 1) * 1e-3
    return (fine[::every], *(x[::every] for x in eq2_response(config, route, fine)))
