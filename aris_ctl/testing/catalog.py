"""Canonical test plants, named like the physical models (docs/conventions.md).

Every model has inputs ``u:coil<i>``, ``w:a_in:<axis>`` (base acceleration), ``w:a_d:<axis>``
(direct acceleration) and outputs ``a:E:<axis>`` (inertial acceleration), ``y:rel_pos:<axis>``,
``y:acc:<axis>`` (accelerometer, feedthrough from the coils: D22 != 0) and ``x:<state>``.

* :func:`sdof`: spring-mass-damper on a moving base (one axis).
* :func:`rigid_body`: planar rigid body (translation x, rotation z) on two springs.
* :func:`two_mass`: base - spring - mass 1 - spring - mass 2, actuator on mass 1, E on mass 2.

Generalized plants: :func:`generalized` (the isolators with their default weights),
:func:`scherer_ex7`, :func:`distillation_rp` and :func:`random_plant` (seeded, of any order:
the benchmarks' scaling plants).
"""

from __future__ import annotations

import control
import numpy as np


def sdof(m: float = 1.0, k: float = 1.0, c: float = 0.2, kf: float = 1.0) -> control.StateSpace:
    """Single DOF: r'' = -(k r + c r')/m + kf u/m - a_in + a_d, r = relative position.

    Examples
    --------
    >>> import control as ct
    >>> plant = sdof()
    >>> plant.input_labels
    ['u:coil1', 'w:a_in:x', 'w:a_d:x']
    >>> ct.poles(plant)  # s**2 + 0.2 s + 1
    array([-0.1+0.99498744j, -0.1-0.99498744j])
    """
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0, 0.0, 0.0], [kf / m, -1.0, 1.0]])  # u, a_in, a_d
    acc = np.array([[-k / m, -c / m]])                      # inertial = a_in + r''
    dacc = np.array([[kf / m, 0.0, 1.0]])
    C = np.vstack([acc, [[1.0, 0.0]], acc, np.eye(2)])
    D = np.vstack([dacc, np.zeros((1, 3)), dacc, np.zeros((2, 3))])
    return control.ss(A, B, C, D, inputs=["u:coil1", "w:a_in:x", "w:a_d:x"],
                      outputs=["a:E:x", "y:rel_pos:x", "y:acc:x", "x:x_a:x", "x:x_b:x"],
                      states=["x_a:x", "x_b:x"], name="sdof")


def rigid_body(m: float = 2.0, J: float = 0.5, k: float = 0.5, l1: float = 0.3,
               l2: float = 0.5, kf: float = 1.0) -> control.StateSpace:
    """Planar rigid body: x translation and z rotation, springs at -l1 and +l2, coils at +-l."""
    K = np.array([[2 * k, k * (l2 - l1)], [k * (l2 - l1), k * (l1 ** 2 + l2 ** 2)]])
    Minv = np.diag([1 / m, 1 / J])
    Bu = kf * np.array([[1.0, 1.0], [-0.4, 0.4]])           # two coils at +-0.4
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -0.02 * np.eye(2)]])
    # inputs: coils (2), a_in:x, alpha_in:z, a_d:x, alpha_d:z
    Bw = np.vstack([np.zeros((2, 4)), np.hstack([-np.eye(2), np.eye(2)])])
    B = np.hstack([np.vstack([np.zeros((2, 2)), Minv @ Bu]), Bw])
    acc_x = A[2:3, :]                                        # inertial accel x = a_in + r''
    dacc = np.hstack([B[2:3, :2], [[0.0, 0.0, 1.0, 0.0]]])
    C = np.vstack([acc_x, np.eye(4)[[0]], np.eye(4)[[1]], acc_x, np.eye(4)])
    D = np.vstack([dacc, np.zeros((2, 6)), dacc, np.zeros((4, 6))])
    return control.ss(A, B, C, D,
                      inputs=["u:coil1", "u:coil2", "w:a_in:x", "w:alpha_in:z", "w:a_d:x",
                              "w:alpha_d:z"],
                      outputs=["a:E:x", "y:rel_pos:x", "y:rel_rot:z", "y:acc:x", "x:x_a:x",
                               "x:x_d:z", "x:x_b:x", "x:x_e:z"],
                      states=["x_a:x", "x_d:z", "x_b:x", "x_e:z"], name="rigid_body")


def two_mass(m1: float = 1.0, m2: float = 0.5, k1: float = 1.0, k2: float = 4.0,
             c1: float = 0.05, c2: float = 0.02, kf: float = 1.0) -> control.StateSpace:
    """Two masses in series on a moving base; coil on mass 1, E and sensors on mass 2."""
    Kmat = np.array([[k1 + k2, -k2], [-k2, k2]])
    Cmat = np.array([[c1 + c2, -c2], [-c2, c2]])
    Minv = np.diag([1 / m1, 1 / m2])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ Kmat, -Minv @ Cmat]])
    # relative coordinates r_i = x_i - base: r'' = ... - a_in ; a_d acts on mass 2
    B = np.zeros((4, 3))
    B[2, 0] = kf / m1
    B[2:, 1] = -1.0
    B[3, 2] = 1.0
    acc2 = A[3:4, :]
    dacc = np.array([[0.0, 0.0, 1.0]])
    C = np.vstack([acc2, [[0, 1, 0, 0]], acc2, np.eye(4)])
    D = np.vstack([dacc, np.zeros((1, 3)), dacc, np.zeros((4, 3))])
    return control.ss(A, B, C, D, inputs=["u:coil1", "w:a_in:x", "w:a_d:x"],
                      outputs=["a:E:x", "y:rel_pos:x", "y:acc:x", "x:x_a:x", "x:x_a:y",
                               "x:x_b:x", "x:x_b:y"],
                      states=["r1", "r2", "v1", "v2"], name="two_mass")


MODELS = {"sdof": sdof, "rigid_body": rigid_body, "two_mass": two_mass}


def default_design(name: str):
    """A DesignSpec that gives a well-posed generalized plant for catalog model ``name``."""
    from ..config.sections.design import DesignSpec

    spec = {
        "performance": {"acceleration": {"weight": {"shape": "bandpass", "low": 0.05, "high": 3.0,
                                                    "gain": 10.0}},
                        "rattlespace": {"weight": {"gain": 1.0}},
                        "current": {"weight": {"gain": 0.3}}},
        "disturbances": {"a_in": {"weight": {"shape": "lowpass", "corner": 5.0, "gain": 1.0}}},
        "noise": {"rel_pos": {"gain": 0.01}, "rel_rot": {"gain": 0.01}, "acc": {"gain": 0.05}},
        "measurements": [g for g in ("rel_pos", "rel_rot", "acc")
                         if any(o.startswith(f"y:{g}:") for o in MODELS[name]().output_labels)],
        "mixed": {"h2": {"inputs": ["w.a_in"], "outputs": ["z.acc"]},
                  "hinf": {"inputs": [], "outputs": []}},
    }
    return DesignSpec.model_validate(spec)


def generalized(name: str):
    """Ready generalized plant (PartitionedPlant) of catalog model ``name``."""
    from ..design.generalized import build_generalized_plant

    return build_generalized_plant(MODELS[name](), default_design(name))


def scherer_ex7():
    """Scherer, Gahinet & Chilali (1997), Example 7, with both objectives on one channel.

    ``x' = A x + B1 w + B2 u``, ``z = [x2; x3; u]``, ``y = x2 + 2 w``; the mixed problem
    puts the H2 and the H-infinity objective on the same w -> z channel (H2 optimum 7.74835,
    H-infinity optimum 5.21506).

    References
    ----------
    .. [1] C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI
       optimization", IEEE TAC 42(7), 896-911, 1997, Example 7.
    """
    import numpy as np

    from ..design.plant import PartitionedPlant

    A = np.array([[0.0, 10.0, 2.0], [-1.0, 1.0, 0.0], [0.0, 2.0, -5.0]])
    C1 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    z = ["z.x2", "z.x3", "z.u"]
    return PartitionedPlant(A, np.array([[1.0], [0.0], [1.0]]), np.array([[0.0], [1.0], [0.0]]),
                            C1, np.array([[0.0, 1.0, 0.0]]), np.zeros((3, 1)),
                            np.array([[0.0], [0.0], [1.0]]), np.array([[2.0]]),
                            np.zeros((1, 1)), ["w.w"], ["u.u"], z, ["y.y"],
                            h2_w=["w.w"], h2_z=z, hinf_w=["w.w"], hinf_z=z,
                            meta={"source": "Scherer, Gahinet & Chilali 1997, Example 7"})


def distillation_rp(M: float = 2.0, wb: float = 0.05, A: float = 2e-5):
    """Skogestad & Postlethwaite's distillation column, robust performance with input
    uncertainty (the D-K iteration example of sec. 8.12.4).

    G(s) = 1/(75 s + 1) [[87.8, -86.4], [108.2, -109.6]], diagonal complex input uncertainty
    G (I + w_I Delta_I) with w_I = (s + 0.2)/(0.5 s + 1), performance w_P S with
    w_P = (s/M + wb)/(s + wb A) (the book's code, Table 8.1: 0.5 (10 s + 1)/(10 s + 1e-5)).
    Channels: w = [w.delta.1, w.delta.2, w.r.1, w.r.2],
    z = [z.delta.1, z.delta.2, z.e.1, z.e.2], y = r - G (u + w_delta) (2 channels), u (2).
    Structure: two 1 x 1 complex blocks, then a 2 x 2 performance block. The book reports
    mu_RP = 1.18 for the gamma-optimal H-infinity controller and 0.974 after D-K iteration.

    References
    ----------
    .. [1] S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., 2005,
       sec. 8.12.4 (Table 8.2).
    """
    from ..design.plant import PartitionedPlant

    g = np.array([[87.8, -86.4], [108.2, -109.6]])
    wi = control.ss(control.tf([1, 0.2], [0.5, 1]))
    wp = control.ss(control.tf([1 / M, wb], [1, wb * A]))
    wi_a, wi_b, wi_c, wi_d = (float(np.asarray(m).item()) for m in (wi.A, wi.B, wi.C, wi.D))
    wp_a, wp_b, wp_c, wp_d = (float(np.asarray(m).item()) for m in (wp.A, wp.B, wp.C, wp.D))
    I2, Z2 = np.eye(2), np.zeros((2, 2))
    # states [x_G (G = g / (75 s + 1), output x_G), x_I, x_P]; inputs [w_delta, r, u];
    # outputs [z_delta = w_I u, z_e = w_P (x_G - r), y = r - x_G]
    Aa = np.block([[-I2 / 75, Z2, Z2], [Z2, wi_a * I2, Z2], [wp_b * I2, Z2, wp_a * I2]])
    B = np.block([[g / 75, Z2, g / 75], [Z2, Z2, wi_b * I2], [Z2, -wp_b * I2, Z2]])
    C = np.block([[Z2, wi_c * I2, Z2], [wp_d * I2, Z2, wp_c * I2], [-I2, Z2, Z2]])
    D = np.block([[Z2, Z2, wi_d * I2], [Z2, -wp_d * I2, Z2], [Z2, I2, Z2]])
    w, u = ["w.delta.1", "w.delta.2", "w.r.1", "w.r.2"], ["u.1", "u.2"]
    z, y = ["z.delta.1", "z.delta.2", "z.e.1", "z.e.2"], ["y.1", "y.2"]
    return PartitionedPlant(Aa, B[:, :4], B[:, 4:], C[:4], C[4:], D[:4, :4], D[:4, 4:],
                            D[4:, :4], D[4:, 4:], w, u, z, y,
                            meta={"source": "Skogestad & Postlethwaite 2005, sec. 8.12.4"})


def damped_mass(c: float = 0.5, m: float = 1.0, q: float = 1.0, r: float = 1.0, v: float = 1.0,
                d22: float = 0.0):
    """Single-DOF damped mass, velocity state, as a PartitionedPlant: m x' = -c x + u + w1,
    z = [sqrt(q) x; sqrt(r) u], y = x + sqrt(v) w2 (+ d22 u); its H2 design has a closed form.

    >>> damped_mass().n, damped_mass().w
    (1, ['w.f', 'w.n'])
    """
    from ..design.plant import PartitionedPlant

    a, b = -c / m, 1.0 / m
    return PartitionedPlant([[a]], [[b, 0.0]], [[b]], [[np.sqrt(q)], [0.0]], [[1.0]],
                            np.zeros((2, 2)), [[0.0], [np.sqrt(r)]], [[0.0, np.sqrt(v)]],
                            [[d22]], ["w.f", "w.n"], ["u.f"], ["z.x", "z.u"], ["y.x"])


def random_plant(n: int, seed: int, nw: int = 3, nz: int = 3, nu: int = 2, ny: int = 2):
    """Seeded random generalized plant of ``n`` states (the benchmarks' scaling plants).

    A = randn/sqrt(n) - 0.5 I (a few unstable modes; badly scaled at larger n: the optimal
    H-infinity level is 15 at n = 6, 3.1e4 at n = 48), ``nw`` disturbances + ``ny`` sensor
    noises, ``nz`` performance outputs + ``nu`` weighted controls, D12 = [0; I] (full column
    rank), D21 = [0, I] (full row rank), D11 = 0, D22 = 0; stabilizable and detectable
    (generically).

    >>> random_plant(6, seed=6).n, len(random_plant(6, seed=6).w)
    (6, 5)
    """
    from ..design.plant import PartitionedPlant

    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) / np.sqrt(n) - 0.5 * np.eye(n)
    B1 = np.hstack([rng.standard_normal((n, nw)), np.zeros((n, ny))])
    B2 = rng.standard_normal((n, nu))
    C1 = np.vstack([rng.standard_normal((nz, n)), np.zeros((nu, n))])
    C2 = rng.standard_normal((ny, n))
    D12 = np.vstack([np.zeros((nz, nu)), np.eye(nu)])
    D21 = np.hstack([np.zeros((ny, nw)), np.eye(ny)])
    W, Z = nw + ny, nz + nu
    return PartitionedPlant(A, B1, B2, C1, C2, np.zeros((Z, W)), D12, D21, np.zeros((ny, nu)),
                            [f"w.{i}" for i in range(W)], [f"u.{i}" for i in range(nu)],
                            [f"z.{i}" for i in range(Z)], [f"y.{i}" for i in range(ny)],
                            meta={"source": f"random n={n} seed={seed}"})
