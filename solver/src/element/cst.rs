//! Corotational constant-strain triangle (seed eqs. 2-5, made objective).
//!
//! With reference shape-function gradients `g_k = grad N_k` (1/m) and
//! current node positions `x_k`, the deformation gradient is
//!
//! ```text
//! F = sum_k x_k (x) g_k                        (2x2, constant per element)
//! F = R U                                      (polar decomposition)
//! eps = U - I                                  (corotated small strain)
//! sigma = lambda' tr(eps) I + 2 mu eps         (plane Lame constants, Pa)
//! f_k = -A t R sigma g_k                       (internal force on node k, N)
//! ```
//!
//! In 2D the rotation has the closed form
//! `R = [[c, -s], [s, c]]` with `(c, s) = (F00 + F11, F10 - F01) / r`,
//! `r = |(F00 + F11, F10 - F01)|`, which makes `R^T F` symmetric.
//!
//! * A rigid motion (any rotation angle) gives `U = I` and zero force: the
//!   element force is objective.
//! * For small displacements `R -> I` and `eps -> sym(grad u)`, so
//!   `f = -K_e u` with the linear CST stiffness `K_e = A t B^T D B` of the
//!   seed (eq. 2-3): the field can be compared with a P1 finite-element
//!   solution on the same mesh.
//! * The force is conservative: for an isotropic material sigma commutes
//!   with U, so `R sigma` is the first Piola stress of the energy
//!   `W = A t (lambda'/2 tr(eps)^2 + mu eps:eps)`, and `f_k = -dW/dx_k`.
//!
//! `stress` is reported in the global frame, `R sigma R^T`, tension
//! positive.

/// Reference gradients and area of the triangle `x0 x1 x2` (counter-
/// clockwise). Returns `None` for a degenerate or clockwise triangle.
pub fn reference(x: [[f64; 2]; 3]) -> Option<([[f64; 2]; 3], f64)> {
    let two_a = (x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]);
    if two_a.is_nan() || two_a <= 0.0 {
        return None;
    }
    let mut g = [[0.0; 2]; 3];
    for k in 0..3 {
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        // grad N_k = perp(x_l - x_j) / (2A), pointing towards node k.
        g[k] = [(x[j][1] - x[l][1]) / two_a, (x[l][0] - x[j][0]) / two_a];
    }
    Some((g, 0.5 * two_a))
}

/// Result of one element evaluation.
#[derive(Debug, Clone, Copy)]
pub struct CstOut {
    pub force: [[f64; 2]; 3],
    pub stress: [f64; 3],
    pub strain: [f64; 3],
    /// det F, the ratio of current to reference area.
    pub jacobian: f64,
}

/// Evaluate one element. `lame = (lambda', mu)`, `t` thickness.
#[inline(always)]
pub fn element(x: [[f64; 2]; 3], g: &[[f64; 2]; 3], area: f64, lame: (f64, f64), t: f64) -> CstOut {
    let mut f = [[0.0; 2]; 2];
    for k in 0..3 {
        f[0][0] += x[k][0] * g[k][0];
        f[0][1] += x[k][0] * g[k][1];
        f[1][0] += x[k][1] * g[k][0];
        f[1][1] += x[k][1] * g[k][1];
    }
    let (cx, sx) = (f[0][0] + f[1][1], f[1][0] - f[0][1]);
    let r = (cx * cx + sx * sx).sqrt();
    let (c, s) = if r > 0.0 { (cx / r, sx / r) } else { (1.0, 0.0) };
    // U = R^T F (symmetric by construction).
    let u00 = c * f[0][0] + s * f[1][0];
    let u11 = -s * f[0][1] + c * f[1][1];
    let u01 = 0.5 * ((c * f[0][1] + s * f[1][1]) + (-s * f[0][0] + c * f[1][0]));
    let (exx, eyy, exy) = (u00 - 1.0, u11 - 1.0, u01);
    let (lambda, mu) = lame;
    let tr = lambda * (exx + eyy);
    let (sxx, syy, sxy) = (tr + 2.0 * mu * exx, tr + 2.0 * mu * eyy, 2.0 * mu * exy);
    // P = R sigma.
    let p00 = c * sxx - s * sxy;
    let p01 = c * sxy - s * syy;
    let p10 = s * sxx + c * sxy;
    let p11 = s * sxy + c * syy;
    let at = area * t;
    let mut force = [[0.0; 2]; 3];
    for k in 0..3 {
        force[k][0] = -at * (p00 * g[k][0] + p01 * g[k][1]);
        force[k][1] = -at * (p10 * g[k][0] + p11 * g[k][1]);
    }
    // Global-frame stress R sigma R^T and strain R eps R^T.
    let rot = |a: f64, b: f64, d: f64| {
        let (cc, ss, cs) = (c * c, s * s, c * s);
        [cc * a - 2.0 * cs * d + ss * b, ss * a + 2.0 * cs * d + cc * b, cs * (a - b) + (cc - ss) * d]
    };
    CstOut {
        force,
        stress: rot(sxx, syy, sxy),
        strain: rot(exx, eyy, exy),
        jacobian: f[0][0] * f[1][1] - f[0][1] * f[1][0],
    }
}

/// Strain energy `A t (lambda'/2 tr(eps)^2 + mu eps:eps)` of one element, J.
pub fn energy(x: [[f64; 2]; 3], g: &[[f64; 2]; 3], area: f64, lame: (f64, f64), t: f64) -> f64 {
    let o = element(x, g, area, lame, t);
    energy_of(o.stress, o.strain, area, t)
}

/// Strain energy `A t sigma:eps / 2` from an element's stress and strain
/// (`[xx, yy, xy]`, either frame: the product is frame-independent), J.
#[inline]
pub fn energy_of(stress: [f64; 3], strain: [f64; 3], area: f64, t: f64) -> f64 {
    let ([sxx, syy, sxy], [exx, eyy, exy]) = (stress, strain);
    0.5 * area * t * (sxx * exx + syy * eyy + 2.0 * sxy * exy)
}

/// The linear CST stiffness `K_e = A t B^T D B` (6x6, dofs ordered
/// `x0 y0 x1 y1 x2 y2`), N/m.
pub fn linear_stiffness(g: &[[f64; 2]; 3], area: f64, lame: (f64, f64), t: f64) -> [[f64; 6]; 6] {
    let (lambda, mu) = lame;
    let d = [[lambda + 2.0 * mu, lambda, 0.0], [lambda, lambda + 2.0 * mu, 0.0], [0.0, 0.0, mu]];
    // B: rows (exx, eyy, gamma_xy).
    let mut b = [[0.0; 6]; 3];
    for k in 0..3 {
        b[0][2 * k] = g[k][0];
        b[1][2 * k + 1] = g[k][1];
        b[2][2 * k] = g[k][1];
        b[2][2 * k + 1] = g[k][0];
    }
    let mut k = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            let mut s = 0.0;
            for p in 0..3 {
                for q in 0..3 {
                    s += b[p][i] * d[p][q] * b[q][j];
                }
            }
            k[i][j] = area * t * s;
        }
    }
    k
}
