"""The paper's closed-form reference laws, used to set up inputs and to draw comparison
lines beside the simulated results (never in place of them): the FMU computes every
simulated number, and its own calculated parameters give eqs. (19) and (22)."""

import numpy as np


def restitution_from_normal_damping_ratio(zeta_n):
    """Eq. (15): R_en = exp(-zeta_n pi / sqrt(1 - zeta_n^2)); how a study sets zeta_n."""
    zeta_n = np.asarray(zeta_n, dtype=float)
    return np.exp(-zeta_n * np.pi / np.sqrt(1.0 - zeta_n**2))


def rigid_body_tangential_ratio(mu, normal_restitution, incidence_angle):
    """Eq. (7) clamped at 0: R_et = max(0, 1 - mu (1 + R_en) cot(alpha_1)), the rigid-body law
    (Coulomb friction mobilised through the whole impact; 0 where it would rebound back)."""
    value = 1.0 - np.asarray(mu) * (1.0 + np.asarray(normal_restitution)) / np.tan(incidence_angle)
    return np.maximum(value, 0.0)


def slides_throughout(mu, normal_restitution, incidence_angle):
    """Whether the rigid-body impact slides through the whole contact: tan(alpha_1) > mu (1 + R_en)."""
    return np.tan(incidence_angle) > np.asarray(mu) * (1.0 + np.asarray(normal_restitution))
