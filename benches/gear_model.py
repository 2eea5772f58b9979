"""The model of docs/model.md in numpy, for the benchmarks' peers (benches/sweep.py's scipy
RK45, benches/peer.py's numba + numbalsoda): the dimensionless groups of sections 3 and 4
computed here from the SI values, the right-hand side of the Newton-consistent form in the
prescribed-frequency mode, and the static equilibrium of section 6."""

import math

import numpy as np


def groups(over):
    """Dimensionless groups (docs/model.md sections 3 and 4), computed here from the SI values."""
    p = dict(m1=1.2, m2=5.9, worm_inertia=2.9e-4, wheel_inertia=0.016, km=2e9, ksup=1e8, bc=1e-4,
             input_torque=300.0, load_torque=3700.0, em=2e-5)
    p.update(over)
    z1, z2, mod, d1 = 3, 37, 0.004, 0.044
    r1, r2 = d1 / 2, mod * z2 / 2
    beta, alpha = math.atan(z1 * mod / d1), math.radians(20)
    a1, a2, a3 = math.cos(alpha) * math.sin(beta), math.sin(alpha), math.cos(alpha) * math.cos(beta)
    m1, bc = p["m1"], p["bc"]
    wn = math.sqrt(p["km"] / m1)
    mass = np.array([m1, m1, m1, p["m2"], p["m2"], p["m2"], p["worm_inertia"] / r1**2, p["wheel_inertia"] / r2**2])
    k = p["ksup"] / (mass[:6] * wn**2)
    xi = np.concatenate([0.05 * np.sqrt(p["ksup"] / mass[:6]) / wn, [0.05, 0.05]])
    return dict(
        g=np.array([a1, a2, -a3, -a1, -a2, a3, a1, a3]), mu=m1 / mass, k=k, xi=xi, km=p["km"] / (m1 * wn**2),
        ka=0.2, xip=0.08, em=p["em"] / bc, b=1.0, bj=1.0,
        q=np.array([0, 0, 0, 0, 0, 0, p["input_torque"] / (m1 * r1 * bc * wn**2),
                    p["load_torque"] / (m1 * r2 * bc * wn**2)]),
    )


def dead_zone(x, b):
    return np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))


def rhs(G, omega):
    g, mu, k, xi, q = G["g"], G["mu"], G["k"], G["xi"], G["q"]

    def f(t, y):
        pos, vel = y[:8], y[8:]
        ph = omega * t
        xn = g @ pos - G["em"] * math.cos(ph)
        xnd = g @ vel + G["em"] * omega * math.sin(ph)
        b = G["b"]
        p = G["km"] * (1 + G["ka"] * math.cos(ph)) * (xn - b if xn > b else (xn + b if xn < -b else 0.0))
        p += 2 * G["xip"] * xnd
        acc = -2 * xi * vel + mu * (q - g * p)
        acc[:6] -= k * dead_zone(pos[:6], G["bj"])
        return np.concatenate([vel, acc])

    return f


def equilibrium(G):
    """The static equilibrium under the mean mesh force (balanced torques: P = fg/a1)."""
    g, mu, k = G["g"], G["mu"], G["k"]
    p = G["q"][6] / g[6]
    y = np.zeros(16)
    f = -mu[:6] * g[:6] * p / k
    y[:6] = np.where(f > 0, f + G["bj"], np.where(f < 0, f - G["bj"], 0.0))
    target = G["b"] + p / G["km"]
    y[7] = (target - (g[:7] @ y[:7] - G["em"])) / g[7]
    return y
