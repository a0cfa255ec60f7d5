"""The conical magnetic bearing of docs/benchmarks/magbear.md, written once for the Python
peers: the drift f(x; p) + the input channels, for any symbolic type with arithmetic (SymPy
symbols, CasADi SX entries)."""
import numpy as np


def plant(x, p, u=None):
    """The 18 right-hand sides with rotor speed `p`; with inputs `u` (8 of them) the voltage
    deviations are added to the flux equations, without them the drift alone is returned (the
    input matrix is then `1/N` on the flux rows, see `INPUT_GAIN`)."""
    pi = np.pi
    mu0, A, N, D0, h = 4e-7 * pi, 1e-3, INPUT_TURNS, 5e-4, 0.01
    sigma = pi / 12
    k = 1 / (mu0 * A)
    m = 2 * np.cos(sigma) * k * (1 + 2 * D0 / (pi * h)) * (0.002105**2 - 0.002061**2) / 9.81
    R = 43.284433 / (D0 * 0.002061) * mu0 * A * N / 2
    g, l, Jx, Jy, alpha, beta, gamma = -9.81, 0.2, 0.037, 0.635, 1e3, 1e4, 10.0
    V0 = [43.284433, 44.208506, 43.284433, 44.208506, 44.208506, 44.208506, 44.208506, 44.208506]
    axis = [0, 0, 1, 1, 2, 2, 3, 3]
    sign = [1, -1, 1, -1, 1, -1, 1, -1]
    gap = [D0 + sign[i] * x[axis[i]] for i in range(8)]
    F = [k * x[10 + i] ** 2 * (1 + 2 * gap[i] / (pi * h)) for i in range(8)]
    cs, mg = np.cos(sigma), m * g / 2
    H1 = (l**2 / Jy + 1 / m) * cs
    H2 = (l**2 / Jy - 1 / m) * cs
    ran = 2 * R / (mu0 * A * N)
    gy = p * Jx / (2 * Jy)
    a2m = alpha / (2 * m)
    f = [x[5], x[6], x[7], x[8], x[9]]
    f.append(a2m * (x[0] + x[1]) - gy * (x[7] - x[8]) - H1 * ((F[0] - F[1]) * cs - mg) + H2 * ((F[2] - F[3]) * cs - mg))
    f.append(a2m * (x[0] + x[1]) + gy * (x[7] - x[8]) - H1 * ((F[2] - F[3]) * cs - mg) + H2 * ((F[0] - F[1]) * cs - mg))
    f.append(a2m * (x[2] + x[3]) + gy * (x[5] - x[6]) - H1 * (F[4] - F[5]) * cs + H2 * (F[6] - F[7]) * cs)
    f.append(a2m * (x[2] + x[3]) - gy * (x[5] - x[6]) - H1 * (F[6] - F[7]) * cs + H2 * (F[4] - F[5]) * cs)
    f.append(-beta / m * x[4] - 2 * gamma / m * x[9] + np.sin(sigma) / m * ((F[0] + F[1] + F[4] + F[5]) - (F[2] + F[3] + F[6] + F[7])))
    for i in range(8):
        v = V0[i] if u is None else V0[i] + u[i]
        f.append((v - ran * gap[i] * x[10 + i]) / N)
    return f


# Coil turns: the input voltage enters the flux rows as u / N.
INPUT_TURNS = 200.0
INPUT_GAIN = 1 / INPUT_TURNS
