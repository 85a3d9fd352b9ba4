"""The fig3_nominal closed loop in plain floats, with hand-derived (closed-form) Lie derivatives.

This one source is run two ways: by CPython (fig3_numpy.py, under SciPy's solve_ivp) and,
loaded as a second module copy and compiled with numba @njit (fig3_numba.py). It is written
in the numba-compatible subset: scalar floats, float tuples, no objects.

Model (SI, the coefficients `diveplane export-model` prints), state x = (z, w, q, theta):
    H = Z_w w + Z_q' q + m z_G q^2 - K F(w, q)                       (heave force)
    P = M_w w + M_q' q - m z_G w q + K G(w, q) - W (x_GB cos th + z_GB sin th)
    f = (-U sin th + w cos th,  Mi00 H + Mi01 P,  Mi10 H + Mi11 P,  q),   K = rho C_D / 2
    F = int b(x) u|u| dx,  G = int x b(x) u|u| dx,  u = w - x q, b piecewise linear.
On each piece of a segment where u keeps one sign s, u|u| = s u^2, so with the moments
    S_k = int b(x) sgn(u) x^k dx   (k = 0..3, closed form per piece, split at x = w/q)
F = w^2 S0 - 2wq S1 + q^2 S2 and G = w^2 S1 - 2wq S2 + q^2 S3. The moving split point adds
nothing to the first two derivatives (integrand and its w/q-derivative vanish there), so
    F_w = 2(w S0 - q S1), F_q = -2(w S1 - q S2), G_w = 2(w S1 - q S2), G_q = -2(w S2 - q S3)
    F_ww = 2 S0, F_wq = -2 S1, F_qq = 2 S2,  G_ww = 2 S1, G_wq = -2 S2, G_qq = 2 S3.
Lie derivatives (Eq. 49-50), with phi = xi_2 = C~ f(x):
    xi_3 = grad(phi) . f,   a* = f' Hess(phi) f + grad(phi) . J_f f,
    b*   = f' Hess(phi) b + grad(phi) . J_f b.
The law is Eq. (56) with sat(S/epsilon); the command is (s + lambda_c)^4 y_r = lambda_c^4 z*,
either integrated with the plant as 4 more states (loop_rhs9, as diveplane does) or evaluated
in closed form (loop_rhs, the 5-state variant).

Parameter tuples (see pack()):
    P (plant or nominal): U, m, W, x_GB, z_GB, Z_delta, M_delta, Z_w, Z_q', M_w, M_q',
                          Mi00, Mi01, Mi10, Mi11, K
    S (stations): x0, b0, x1, b1, ...
    C (controller): c~0..3, b0..3, lambda0, lambda1, lambda2, k1, k2, epsilon,
                    lambda_c, initial depth, target depth
"""
import math


def pack(model):
    """(P_plant, S_plant, P_nominal, S_nominal, C) as tuples of Python floats."""

    def coeffs(m):
        mi = m["mass_inv"]
        p = (m["speed"], m["mass"], m["weight"], m["x_gb"], m["z_gb"], m["z_delta"], m["m_delta"],
             m["z_w"], m["z_q_net"], m["m_w"], m["m_q_net"], mi[0][0], mi[0][1], mi[1][0], mi[1][1],
             m["half_rho_cd"])
        s = tuple(float(v) for st in m["stations"] for v in st)
        return tuple(float(v) for v in p), s

    ctrl, cmd = model["controller"], model["command"]
    pp, sp = coeffs(model["plant"])
    pn, sn = coeffs(ctrl["nominal"])
    c = tuple(float(v) for v in (*ctrl["c_tilde"], *ctrl["b"], *ctrl["lambda"], ctrl["k1"], ctrl["k2"],
                                 ctrl["epsilon"], cmd["lambda_c"], cmd["initial_depth"], cmd["target_depth"]))
    return pp, sp, pn, sn, c


def piece(w, q, lo, hi, c0, slope):
    """sgn(u) * int_lo^hi (c0 + slope x) x^k dx, k = 0..3, for u = w - x q of one sign."""
    mid = 0.5 * (hi + lo)
    sg = -1.0 if w - mid * q < 0.0 else 1.0
    l2 = lo * lo
    l3 = l2 * lo
    l4 = l3 * lo
    l5 = l4 * lo
    h2 = hi * hi
    h3 = h2 * hi
    h4 = h3 * hi
    h5 = h4 * hi
    d1 = hi - lo
    d2 = (h2 - l2) * 0.5
    d3 = (h3 - l3) * (1.0 / 3.0)
    d4 = (h4 - l4) * 0.25
    d5 = (h5 - l5) * 0.2
    return (sg * (c0 * d1 + slope * d2), sg * (c0 * d2 + slope * d3),
            sg * (c0 * d3 + slope * d4), sg * (c0 * d4 + slope * d5))


def moments(w, q, S):
    """S_k = int b(x) sgn(w - x q) x^k dx over the body, k = 0..3."""
    s0 = s1 = s2 = s3 = 0.0
    split = q != 0.0
    r = w / q if split else 0.0
    for i in range(len(S) // 2 - 1):
        xa = S[2 * i]
        ba = S[2 * i + 1]
        xb = S[2 * i + 2]
        bb = S[2 * i + 3]
        slope = (bb - ba) / (xb - xa)
        c0 = ba - slope * xa
        if split and xa < r < xb:
            a = piece(w, q, xa, r, c0, slope)
            b = piece(w, q, r, xb, c0, slope)
            s0 += a[0] + b[0]
            s1 += a[1] + b[1]
            s2 += a[2] + b[2]
            s3 += a[3] + b[3]
        else:
            a = piece(w, q, xa, xb, c0, slope)
            s0 += a[0]
            s1 += a[1]
            s2 += a[2]
            s3 += a[3]
    return s0, s1, s2, s3


def crossflow(w, q, S):
    """(F, G) = (int b u|u| dx, int x b u|u| dx)."""
    s0, s1, s2, s3 = moments(w, q, S)
    return w * w * s0 - 2.0 * w * q * s1 + q * q * s2, w * w * s1 - 2.0 * w * q * s2 + q * q * s3


def plant_rhs(w, q, th, heave, pitch, P, S):
    """Eq. (5): x' = f(x) + forcing, with extra heave force and pitch moment."""
    F, G = crossflow(w, q, S)
    mzg = P[1] * P[4]
    h = P[7] * w + P[8] * q + mzg * q * q - P[15] * F + heave
    sn = math.sin(th)
    cs = math.cos(th)
    p = P[9] * w + P[10] * q - mzg * w * q + P[15] * G - P[2] * (P[3] * cs + P[4] * sn) + pitch
    return -P[0] * sn + w * cs, P[11] * h + P[12] * p, P[13] * h + P[14] * p, q


def lie(z, w, q, th, P, S, C):
    """(xi1, xi2, xi3, a*, b*) of Eq. (49)-(50) along the nominal drift, closed form."""
    U = P[0]
    W = P[2]
    xg = P[3]
    zg = P[4]
    Zw = P[7]
    Zq = P[8]
    Mw = P[9]
    Mq = P[10]
    m00 = P[11]
    m01 = P[12]
    m10 = P[13]
    m11 = P[14]
    K = P[15]
    mzg = P[1] * zg
    c0 = C[0]
    c1 = C[1]
    c2 = C[2]
    c3 = C[3]
    b0 = C[4]
    b1 = C[5]
    b2 = C[6]
    b3 = C[7]
    s0, s1, s2, s3 = moments(w, q, S)
    F = w * w * s0 - 2.0 * w * q * s1 + q * q * s2
    G = w * w * s1 - 2.0 * w * q * s2 + q * q * s3
    Fw = 2.0 * (w * s0 - q * s1)
    Fq = -2.0 * (w * s1 - q * s2)
    Gw = -Fq
    Gq = -2.0 * (w * s2 - q * s3)
    sn = math.sin(th)
    cs = math.cos(th)
    # drift f(x)
    H = Zw * w + Zq * q + mzg * q * q - K * F
    Pm = Mw * w + Mq * q - mzg * w * q + K * G - W * (xg * cs + zg * sn)
    f0 = -U * sn + w * cs
    f1 = m00 * H + m01 * Pm
    f2 = m10 * H + m11 * Pm
    f3 = q
    # first derivatives of H, P, f0 (none depend on z)
    Hw = Zw - K * Fw
    Hq = Zq + 2.0 * mzg * q - K * Fq
    Pw = Mw - mzg * q + K * Gw
    Pq = Mq - mzg * w + K * Gq
    Pth = W * (xg * sn - zg * cs)
    f0w = cs
    f0th = -U * cs - w * sn
    # second derivatives
    Hww = -K * 2.0 * s0
    Hwq = K * 2.0 * s1
    Hqq = 2.0 * mzg - K * 2.0 * s2
    Pww = K * 2.0 * s1
    Pwq = -mzg - K * 2.0 * s2
    Pqq = K * 2.0 * s3
    Pthth = W * (xg * cs + zg * sn)
    f0wth = -sn
    f0thth = U * sn - w * cs
    # phi = C~ f = c0 f0 + alpha H + beta P + c3 q
    alpha = c1 * m00 + c2 * m10
    beta = c1 * m01 + c2 * m11
    pw = c0 * f0w + alpha * Hw + beta * Pw
    pq = alpha * Hq + beta * Pq + c3
    pth = c0 * f0th + beta * Pth
    pww = alpha * Hww + beta * Pww
    pwq = alpha * Hwq + beta * Pwq
    pqq = alpha * Hqq + beta * Pqq
    pwth = c0 * f0wth
    pthth = c0 * f0thth + beta * Pthth
    xi1 = c0 * z + c1 * w + c2 * q + c3 * th
    xi2 = c0 * f0 + c1 * f1 + c2 * f2 + c3 * f3
    xi3 = pw * f1 + pq * f2 + pth * f3
    # grad(phi) . J_f v for v = f and v = b
    hv = Hw * f1 + Hq * f2
    pv = Pw * f1 + Pq * f2 + Pth * f3
    jf = pw * (m00 * hv + m01 * pv) + pq * (m10 * hv + m11 * pv) + pth * f2
    hv = Hw * b1 + Hq * b2
    pv = Pw * b1 + Pq * b2 + Pth * b3
    jb = pw * (m00 * hv + m01 * pv) + pq * (m10 * hv + m11 * pv) + pth * b2
    # f' Hess(phi) v
    hff = pww * f1 * f1 + 2.0 * pwq * f1 * f2 + pqq * f2 * f2 + 2.0 * pwth * f1 * f3 + pthth * f3 * f3
    hfb = (pww * f1 * b1 + pwq * (f1 * b2 + f2 * b1) + pqq * f2 * b2 + pwth * (f1 * b3 + f3 * b1)
           + pthth * f3 * b3)
    return xi1, xi2, xi3, hff + jf, hfb + jb


def reference(t, C):
    """[y_r, y_r', y_r'', y_r'''] of (s + lambda_c)^4 y_r = lambda_c^4 z*, at rest at t = 0."""
    lam = C[14]
    zs = C[16]
    e0 = C[15] - zs
    tau = lam * max(t, 0.0)
    ex = math.exp(-tau)
    t2 = tau * tau
    t3 = t2 * tau
    return (zs + e0 * ex * (1.0 + tau + t2 / 2.0 + t3 / 6.0), -e0 * lam * ex * t3 / 6.0,
            -e0 * lam * lam * ex * (t2 / 2.0 - t3 / 6.0), -e0 * lam * lam * lam * ex * (tau - t2 + t3 / 6.0))


def law_r(z, w, q, th, integ, r0, r1, r2, r3, PN, SN, C):
    """(delta, xi1 - y_r, S, b*): the Eq. (56) camber for the reference r0..r3 = y_r and its
    first three derivatives, the integrand of the surface's integral, the sliding variable
    S = e'' + lambda2 e' + lambda1 e + lambda0 int(e) dt and b*."""
    xi1, xi2, xi3, a_star, b_star = lie(z, w, q, th, PN, SN, C)
    e0 = xi1 - r0
    e1 = xi2 - r1
    e2 = xi3 - r2
    l0 = C[8]
    l1 = C[9]
    l2 = C[10]
    s = e2 + l2 * e1 + l1 * e0 + l0 * integ
    sw = min(1.0, max(-1.0, s / C[13]))
    v = -a_star + r3 - l2 * e2 - l1 * e1 - l0 * e0 - C[11] * s - C[12] * sw
    return v / b_star, e0, s, b_star


def camber_r(z, w, q, th, integ, r0, r1, r2, r3, PN, SN, C):
    """(delta, xi1 - y_r): the first two outputs of law_r, what the loop's right-hand side needs."""
    delta, e0, s, b_star = law_r(z, w, q, th, integ, r0, r1, r2, r3, PN, SN, C)
    return delta, e0


def camber(t, z, w, q, th, integ, PN, SN, C):
    """camber_r with the closed-form reference(t)."""
    r0, r1, r2, r3 = reference(t, C)
    return camber_r(z, w, q, th, integ, r0, r1, r2, r3, PN, SN, C)


def loop_rhs(t, z, w, q, th, integ, PP, SP, PN, SN, C):
    """The 5-state closed loop (z, w, q, theta, int (xi1 - y_r) dt), y_r in closed form."""
    delta, e0 = camber(t, z, w, q, th, integ, PN, SN, C)
    d0, d1, d2, d3 = plant_rhs(w, q, th, PP[5] * delta, PP[6] * delta, PP, SP)
    return d0, d1, d2, d3, e0


def loop_rhs9(t, z, w, q, th, integ, y0, y1, y2, y3, PP, SP, PN, SN, C):
    """The 9-state closed loop, as diveplane integrates it: (z, w, q, theta, int (xi1 - y_r) dt,
    y_r, y_r', y_r'', y_r''') with the command generator's model
    y_r'''' = lambda^4 (z* - y_r) - 4 lambda y_r''' - 6 lambda^2 y_r'' - 4 lambda^3 y_r'."""
    lam = C[14]
    lam2 = lam * lam
    y4 = lam2 * lam2 * (C[16] - y0) - 4.0 * lam * y3 - 6.0 * lam2 * y2 - 4.0 * lam2 * lam * y1
    delta, e0 = camber_r(z, w, q, th, integ, y0, y1, y2, y3, PN, SN, C)
    d0, d1, d2, d3 = plant_rhs(w, q, th, PP[5] * delta, PP[6] * delta, PP, SP)
    return d0, d1, d2, d3, e0, y1, y2, y3, y4


JIT_FUNCTIONS = ("piece", "moments", "crossflow", "plant_rhs", "lie", "reference", "law_r", "camber_r", "camber", "loop_rhs",
                 "loop_rhs9")
