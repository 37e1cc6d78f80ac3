"""Collision rule of the Delta model, seed (2.1)-(2.2).

``n_hat`` is the unit vector from particle j to particle i at contact (the seed's ``sigma_hat``
points from 2 to 1), so an approaching pair has ``g_n = (v_i - v_j) . n_hat < 0``. The rule maps
``g_n -> -alpha g_n + 2 Delta``: the normal relative speed becomes ``alpha |g_n| + 2 Delta`` and
the pair always separates. With the opposite sign of ``n_hat`` the Delta kick would push the pair
together.
"""

from numba import njit


@njit(cache=True, _nrt=False)  # allocates nothing: no reference counting (see kernels.leaf)
def collide(vel, i, j, nx, ny, alpha, delta):
    """Apply (2.1)-(2.2) in place to rows ``i`` and ``j`` of ``vel`` (m = 1); return ``g_n``.

    The kinetic energy changes by ``(1/4)[(alpha^2 - 1) g_n^2 - 4 alpha Delta g_n + 4 Delta^2]``.
    """
    g_n = (vel[i, 0] - vel[j, 0]) * nx + (vel[i, 1] - vel[j, 1]) * ny
    kick = 0.5 * (1.0 + alpha) * g_n - delta
    vel[i, 0] -= kick * nx
    vel[i, 1] -= kick * ny
    vel[j, 0] += kick * nx
    vel[j, 1] += kick * ny
    return g_n
