"""Speed of the model-test analyses (issue target: decay analysis of a 10^6-sample record < 2 s).
Prints its figures; run as

    python benchmarks/bench_model_tests.py
"""

import numpy as np
from scipy.integrate import solve_ivp

from shiproll.studies.model_tests import analyse_decay, analyse_forced


def record(n):
    t = np.linspace(0, 120, n)
    sol = solve_ivp(lambda _, y: [y[1], -0.08 * y[1] - 0.6 * y[1] * abs(y[1]) - 1.69 * y[0]], (0, 120), [0.2, 0.0],
                    t_eval=t, rtol=1e-10, atol=1e-13)
    return t, sol.y[0] + 0.01 + 1e-4 * t + np.random.default_rng(0).normal(0, 0.001, n)



from _timing import timed  # noqa: E402  (scripts run from benchmarks/ or the root)


def main():
    t, x = record(1_000_000)
    r = timed("decay, 10^6 samples, decrement method (seed 001 eqs. 13-17)", lambda: analyse_decay(t, x, ode_fit=False))
    print(f"{'   p1, p2 recovered (true 0.08, 0.6)':62s} {r.p1:.4f}, {r.p2:.4f}")
    r = timed("decay, 10^6 samples, with the direct ODE fit as well", lambda: analyse_decay(t, x))
    print(f"{'   ODE fit p1, p2':62s} {r.ode_fit['p1']:.4f}, {r.ode_fit['p2']:.4f}")
    tf = np.linspace(0, 200, 1_000_000)
    motion = 0.17 * np.sin(1.36 * tf)
    moment = 90 * np.sin(1.36 * tf - 1.2) + np.random.default_rng(1).normal(0, 1, tf.size)
    timed("forced oscillation, 10^6 samples", lambda: analyse_forced(tf, motion, moment))


if __name__ == "__main__":
    main()
