"""Hidden cases of lesson 09's checks (instructor only)."""

import numpy as np

from gradelib import control
from gradelib.checks import Case


def impedance_hidden() -> list:
    rng = np.random.default_rng(1091)
    cases = []
    for k in range(2):
        x, v = rng.uniform(-0.005, 0.005), rng.uniform(-0.2, 0.2)
        f, x_d = rng.uniform(0.0, 20.0), rng.uniform(-0.01, 0.02)
        M, B, K, m = rng.uniform(0.5, 3.0), rng.uniform(5.0, 80.0), rng.uniform(100.0, 2000.0), rng.uniform(0.5, 5.0)
        args = tuple(round(float(a), 4) for a in (x, v, f, x_d, M, B, K, m))
        cases.append(Case(f"imp/hidden-{k}", "", args, "u = m a_ref - F_ext, a_ref = (F_ext - B_d xdot - K_d (x - x_d)) / M_d, "
                          "F_ext = -f_meas", kind="scalar", hidden=True,
                          reference=lambda a=args: control.ImpedanceController(*a[4:])(0.0, *a[:4], 1e-3)))
    return cases


def contact_metrics_hidden() -> list:
    M, B, K, k_e, x_d, x_e = 1.5, 35.0, 800.0, 3000.0, 0.006, 0.0015

    def reference(part):
        poles = control.second_order_metrics(M, B, K + k_e)
        return {"zeta": poles["zeta"], "w_n": poles["wn"], "f_ss": control.impedance_steady_state(K, k_e, x_d, x_e)["f_ss"]}[part]

    return [Case(f"cm/hidden-{part}", "", (part, M, B, K, k_e, x_d, x_e), "zeta = B_d / (2 sqrt(M_d (K_d + k_e))), "
                 "w_n = sqrt((K_d + k_e) / M_d), f = K_d k_e / (K_d + k_e) (x_d - x_e)", kind="scalar", hidden=True,
                 reference=lambda part=part: reference(part)) for part in ("zeta", "w_n", "f_ss")]


HIDDEN = {"check_impedance_law": impedance_hidden, "check_contact_metrics": contact_metrics_hidden}
