//! Exact linear stability of the discrete model (docs/model.md, "Modes and linear stability").
//!
//! The flat state is invariant under a shift by one cell, so its Hessian is
//! block-circulant: a displacement u_j = U e^{i theta j}, theta = 2 pi m / N,
//! sees the 4x4 Hermitian block H(m)_{ab} = sum over local pieces of site 0 of
//! h_{rs} e^{i theta (o_s - o_r)} (o the pieces' lateral-edge offsets). One site's
//! pieces give every block in O(1) work; no 4N x 4N matrix is ever formed.

pub mod ring;
mod ring_blocks;
pub mod ring_weakly;
mod weakly;
pub use weakly::{Bifurcation, WeaklyNonlinear, weakly_nonlinear};

use crate::energy::Model;
use crate::error::{Error, Result};
use crate::modes::{ModeShape, Phase};
use crate::numeric::brent;
use crate::params::Params;
use crate::schema::Columns;
use crate::tissue::{AX, AY, BX, BY, Tissue};
use nalgebra::{Complex, Matrix4, Vector4};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Complex numbers of the Bloch blocks.
pub type C64 = Complex<f64>;

/// The local Hessian pieces of one site of the flat state: everything the
/// Bloch blocks need.
#[derive(Debug, Clone)]
pub struct FlatPieces {
    n_cells: usize,
    /// The site Hessian by offset: H(theta) = sum_d A_d e^(i theta d), d = -2..2
    /// (the pieces couple sites at most two apart).
    by_offset: [Matrix4<f64>; 5],
    /// The parameters (the non-local stroma's stiffness per mode comes from them).
    params: Params,
    /// Width of a flat cell.
    width: f64,
}

impl FlatPieces {
    /// Pieces of the flat state of `p` at its strain (validated).
    pub fn new(p: &Params) -> Result<Self> {
        let model = Model::new(p)?;
        // Three lateral edges suffice: site 0 reaches edges -1, 0 and 1 only.
        let w = p.flat_width();
        let stencil = Tissue::flat_in_box(&Params { n_cells: 3, ..*p }, 3.0 * w);
        let mut by_offset = [Matrix4::<f64>::zeros(); 5];
        model.for_site(
            &stencil.dofs,
            crate::energy::Coordinates::absolute(stencil.box_length),
            0,
            &mut |lh| {
                let k = lh.vars.len();
                for (r, &(or, cr)) in lh.vars.iter().enumerate() {
                    for (s, &(os, cs)) in lh.vars.iter().enumerate() {
                        by_offset[(os - or + 2) as usize][(cr, cs)] += lh.hess[r * k + s];
                    }
                }
            },
        );
        Ok(FlatPieces {
            n_cells: p.n_cells,
            by_offset,
            params: *p,
            width: w,
        })
    }

    /// The 4x4 Hermitian block H(m) (dofs bx, by, ax, ay of one lateral edge),
    /// with the non-local stroma's w kappa_m on the basal height.
    pub fn block(&self, m: usize) -> Matrix4<C64> {
        let mut h = self.block_theta(2.0 * PI * m as f64 / self.n_cells as f64);
        if self.params.has_nonlocal_stroma() {
            h[(BY, BY)] += C64::from(self.width * self.params.mode_stroma(m));
        }
        h
    }

    /// The block of a continuous wavenumber q (theory frame, Bloch phase q w0) of
    /// the infinite chain: the non-local stroma at its stiffness for q.
    pub fn block_q(&self, q: f64) -> Matrix4<C64> {
        let mut h = self.block_theta(q * self.params.w0());
        if self.params.has_nonlocal_stroma() {
            h[(BY, BY)] += C64::from(self.width * self.params.stroma_stiffness(q));
        }
        h
    }

    /// The 4x4 block of a continuous Bloch phase theta (theta = 2 pi m / N for mode m).
    pub fn block_theta(&self, theta: f64) -> Matrix4<C64> {
        let mut h = Matrix4::<C64>::zeros();
        for (k, a) in self.by_offset.iter().enumerate() {
            let e = C64::from_polar(1.0, theta * (k as f64 - 2.0));
            h += a.map(|v| e * v);
        }
        h
    }

    /// Eigenvalues of H(m), ascending.
    pub fn spectrum(&self, m: usize) -> [f64; 4] {
        let e = self.block(m).symmetric_eigenvalues();
        let mut v = [e[0], e[1], e[2], e[3]];
        v.sort_by(f64::total_cmp);
        v
    }

    /// Lowest eigenvalue of H(m) and its eigenvector.
    pub fn lowest(&self, m: usize) -> (f64, Vector4<C64>) {
        let eig = self.block(m).symmetric_eigen();
        let k = eig.eigenvalues.imin();
        (eig.eigenvalues[k], eig.eigenvectors.column(k).into_owned())
    }
}

/// The lowest eigenvalue of a Bloch block. The flat state is mirror symmetric,
/// so the x-x and y-y couplings are even in the site offset and the x-y ones odd:
/// H_xx, H_yy real, H_xy imaginary. Multiplying the y dofs by i (a unitary
/// similarity) makes the block real symmetric, whose eigenvalues are several
/// times cheaper than the complex ones; where round-off leaves more than 1e-12
/// of the block in the parts that vanish by symmetry, the complex block is used.
pub fn lowest_of_block(h: &Matrix4<C64>) -> f64 {
    let is_y = |k: usize| k == BY || k == AY;
    let mut r = nalgebra::Matrix4::<f64>::zeros();
    let (mut size, mut off) = (0.0f64, 0.0f64);
    for i in 0..4 {
        for j in 0..4 {
            let v = h[(i, j)];
            size = size.max(v.norm());
            // conj(d_i) h_ij d_j with d = i on y dofs
            let (re, im) = match (is_y(i), is_y(j)) {
                (false, true) => (-v.im, v.re),
                (true, false) => (v.im, -v.re),
                _ => (v.re, v.im),
            };
            r[(i, j)] = re;
            off = off.max(im.abs());
        }
    }
    if off <= 1e-12 * size {
        r.symmetric_eigenvalues().min()
    } else {
        h.symmetric_eigenvalues().min()
    }
}

/// Thickness modulation of a Bloch eigenvector: tau = Lambda / Y with
/// Lambda = U_ay - U_by (lateral-length change) and Y = U_by (basal height).
pub fn mode_tau(u: &Vector4<C64>) -> ModeShape {
    shape_of(u[BY], u[AY] - u[BY])
}

/// The mode shape of an eigenvector's complex amplitudes Y (basal displacement)
/// and Lambda (lateral-length change), its arbitrary complex phase removed so
/// that Y is real and positive.
pub(crate) fn shape_of(y: C64, lam: C64) -> ModeShape {
    let ph = if y.norm() > 0.0 {
        y.conj() / y.norm()
    } else {
        C64::new(1.0, 0.0)
    };
    let (y, lam) = (y * ph, lam * ph);
    ModeShape::from_amplitudes([y.re, y.im], [lam.re, lam.im])
}

/// The threshold of one mode of the discrete model.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct Threshold {
    /// Critical strain eps_c (from the stress-free length unless the paper's reference is chosen).
    pub eps_c: f64,
    /// Load of the flat state at threshold, mu_c = -dE/dLx.
    pub mu_c: f64,
    /// 2 h^2 eps_c, the theory's leading-order relation (docs/model.md).
    pub mu_c_from_strain: f64,
    /// Wavenumber q = 2 pi m / (N w0).
    pub q: f64,
    /// Thickness modulation of the critical mode.
    pub tau: Option<f64>,
    /// Imaginary part of Lambda / Y (a check: 0 for a clean mode).
    pub tau_imag: Option<f64>,
    /// sign(tau).
    pub phase: Phase,
    /// Fourier mode m.
    pub mode: usize,
    /// Cells in the box (a sweep's input: no column).
    #[columns(skip)]
    pub n_cells: usize,
    /// How it was found ("bloch" or "relax").
    pub method: &'static str,
}

/// The flat state's local pieces for a continuous wavenumber q (theory frame): the
/// infinite chain, with the Winkler stroma tuned to q (K_bar = K q, as K_bar = K q1
/// for the fundamental mode of a box).
fn pieces_at_q(p: &Params, q: f64) -> Result<FlatPieces> {
    if p.stroma != crate::params::Stroma::Winkler {
        return FlatPieces::new(p);
    }
    FlatPieces::new(&Params {
        stroma_modulus: p.stroma_modulus * q / p.q1(),
        ..*p
    })
}

/// The root eps_c(q) of the lowest eigenvalue at wavenumber q, from `guess` (a
/// nearby root) or the theory's estimate, without the round-off check of
/// [`resolved`] (for searches; the result they report is checked).
fn root_at_q(p: &Params, q: f64, guess: Option<f64>) -> Result<f64> {
    let (guess, scale) = match guess {
        Some(g) => (g, 1e-3 * g.abs().max(1e-6)),
        None => {
            let n_equiv = 2.0 * PI / (q * p.w0());
            let g = crate::theory::eps_c_estimate(
                &Params {
                    n_cells: (n_equiv.round() as usize).max(3),
                    ..*p
                },
                1,
            );
            (g, 0.25 * g.abs().max(1e-4))
        }
    };
    let mut f = |e: f64| lowest_at_q(p, q, e);
    let (a, b) = bracket(&mut f, guess, scale)?;
    brent(&mut f, a, b, 1e-13, 200)
}

/// Lowest eigenvalue of the Bloch block at continuous wavenumber q and strain eps.
fn lowest_at_q(p: &Params, q: f64, eps: f64) -> f64 {
    match pieces_at_q(&p.with_strain(eps), q) {
        Ok(f) => lowest_of_block(&f.block_q(q)),
        Err(_) => f64::NAN,
    }
}

/// The instability of the flat state at a continuous wavenumber.
#[derive(Debug, Clone, Serialize)]
pub struct AtWavenumber {
    /// Wavenumber q (theory frame, 2 pi / (wavelength in units of N w0)).
    pub q: f64,
    /// Critical strain.
    pub eps_c: f64,
    /// Load of the flat state at eps_c.
    pub mu_c: f64,
    /// Thickness modulation of the critical mode.
    pub tau: Option<f64>,
    /// sign(tau).
    pub phase: Phase,
}

/// Critical strain and mode of the infinite chain at a continuous wavenumber q (with
/// the stroma tuned to q): the dispersion eps_c(q) whose minimum is the optimal
/// wavenumber, free of the integer N of a box.
pub fn at_wavenumber(p: &Params, q: f64) -> Result<AtWavenumber> {
    p.validate()?;
    if !(q > 0.0 && q * p.w0() < PI) {
        return Err(Error::InvalidParameter {
            name: "q",
            value: q.to_string(),
            range: format!("0 < q < pi / w0 = {}", PI / p.w0()),
        });
    }
    let eps_c = root_at_q(p, q, None)?;
    let mut f = |e: f64| lowest_at_q(p, q, e);
    let eps_c = resolved(&mut f, eps_c, q, p.h(), || format!("q = {q:.4e}"))?;
    let at = p.with_strain(eps_c);
    let eig = pieces_at_q(&at, q)?.block_q(q).symmetric_eigen();
    let k = eig.eigenvalues.imin();
    let shape = mode_tau(&eig.eigenvectors.column(k).into_owned());
    Ok(AtWavenumber {
        q,
        eps_c,
        mu_c: at.flat_load(),
        tau: shape.tau,
        phase: shape.phase,
    })
}

/// The wavenumber in (q_lo, q_hi) that minimises the dispersion eps_c(q) (Brent, to
/// 1e-9 relative in q), with its threshold.
pub fn minimum_wavenumber(p: &Params, q_lo: f64, q_hi: f64) -> Result<AtWavenumber> {
    // (a warm start from the last root would be faster, but near Delta_c at large
    // kappa_A the roots' noise, ~1e-9 on eps_c ~ -3e-6, makes q0 depend on the
    // path at the 1e-4 level: every root from the theory's estimate)
    let (q, _) = crate::numeric::minimize(
        |q| root_at_q(p, q, None).unwrap_or(f64::NAN),
        q_lo,
        q_hi,
        1e-9 * q_hi,
        200,
    )?;
    at_wavenumber(p, q)
}

/// The infinite sheet's threshold near a box's wavenumber q: the
/// [`minimum_wavenumber`] in (0.7 q, 1.4 q). Its load is the P_c of a fold's
/// theory (Diamant & Witten); a box's own threshold, at the wavelengths the
/// box allows, lies 0.1 % to 0.2 % above it in the long boxes of
/// docs/model.md, "A fold on a fluid".
pub fn sheet_threshold(p: &Params, q: f64) -> Result<AtWavenumber> {
    minimum_wavenumber(p, 0.7 * q, 1.4 * q)
}

/// Lowest eigenvalue of H(m) at strain eps (NaN where the flat state does not exist).
pub fn lowest_eigenvalue(p: &Params, m: usize, eps: f64) -> f64 {
    match FlatPieces::new(&p.with_strain(eps)) {
        // eigenvalues only: the root needs no eigenvector
        Ok(f) => lowest_of_block(&f.block(m)),
        Err(_) => f64::NAN,
    }
}

/// Brackets the zero of `f` (decreasing through zero as eps grows) starting at `guess`.
fn bracket(f: &mut impl FnMut(f64) -> f64, guess: f64, scale: f64) -> Result<(f64, f64)> {
    let f0 = f(guess);
    if !f0.is_finite() {
        return Err(Error::NoThreshold(format!(
            "the flat state does not exist at strain {guess}"
        )));
    }
    let dir = if f0 > 0.0 { 1.0 } else { -1.0 };
    let mut step = scale.max(1e-6);
    let (mut a, mut fa) = (guess, f0);
    for _ in 0..80 {
        let b = (a + dir * step).clamp(-0.99, 0.99);
        let fb = f(b);
        if !fb.is_finite() {
            // ran past the flat state's existence: shrink the step
            step *= 0.5;
            continue;
        }
        if fa * fb <= 0.0 {
            return Ok(if a < b { (a, b) } else { (b, a) });
        }
        if b == a {
            break;
        }
        a = b;
        fa = fb;
        step *= 2.0;
    }
    Err(Error::NoThreshold(format!(
        "no stability threshold found for strains in (-0.99, 0.99) starting from {guess}"
    )))
}

/// Critical strain of mode m: the root in eps of the lowest eigenvalue of H(m),
/// bracketed from `guess` and refined by Brent to 1e-13.
pub fn critical_strain(p: &Params, m: usize, guess: f64) -> Result<f64> {
    // a caller's cancellation ([`crate::cancel`]) stops an optimum's scan over N
    crate::cancel::check()?;
    p.validate()?;
    if m == 0 || m >= p.n_cells {
        return Err(Error::InvalidParameter {
            name: "mode",
            value: m.to_string(),
            range: format!("1 <= mode <= {}", p.n_cells - 1),
        });
    }
    let mut f = |e: f64| lowest_eigenvalue(p, m, e);
    let scale = 0.25 * guess.abs().max(1e-4);
    let (a, b) = bracket(&mut f, guess, scale)?;
    let eps_c = brent(&mut f, a, b, 1e-13, 200)?;
    let q = 2.0 * PI * m as f64 / p.theory_length();
    resolved(&mut f, eps_c, q, p.h(), || {
        format!("mode {m} at N = {}", p.n_cells)
    })
}

/// eps_c when its round-off ([`resolution`]) is within 1 % of it, or 1e-3 of the
/// bare sheet's eps_0 = q^2 / (8 h^2) where eps_c crosses zero (wrinkling onset);
/// otherwise the error that says the Bloch analysis cannot resolve it.
fn resolved(
    f: &mut impl FnMut(f64) -> f64,
    eps_c: f64,
    q: f64,
    h: f64,
    what: impl FnOnce() -> String,
) -> Result<f64> {
    let spread = resolution(f, eps_c);
    let floor = 1e-3 * q * q / (8.0 * h * h);
    if spread.is_nan() || spread > 1e-2 * eps_c.abs() + floor {
        return Err(Error::ThresholdUnresolved {
            what: what(),
            eps_c,
            spread,
        });
    }
    Ok(eps_c)
}

/// The uncertainty of a root eps_c of the lowest eigenvalue from its round-off: a
/// quadratic fitted to seven samples within 5 % of the root, three times the
/// residual's scatter over the slope. Near threshold at large N the eigenvalue
/// ~ q^4 is a small difference of entries ~ kA, and its noise sets the limit.
pub(crate) fn resolution(f: &mut impl FnMut(f64) -> f64, eps_c: f64) -> f64 {
    let d = 0.05 * eps_c.abs() + 1e-9;
    let pts: Vec<(f64, f64)> = (-3..=3)
        .map(|k| {
            let t = k as f64 / 3.0;
            (t, f(eps_c + t * d))
        })
        .collect();
    // least squares for lambda = c0 + c1 t + c2 t^2 on the symmetric points
    let n = pts.len() as f64;
    let (s2, s4) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, _)| (a + t * t, b + t.powi(4)));
    let (sy, sty, stty) = pts.iter().fold((0.0, 0.0, 0.0), |(a, b, c), (t, y)| {
        (a + y, b + t * y, c + t * t * y)
    });
    let c1 = sty / s2;
    let det = n * s4 - s2 * s2;
    let c0 = (s4 * sy - s2 * stty) / det;
    let c2 = (n * stty - s2 * sy) / det;
    let ss: f64 = pts
        .iter()
        .map(|(t, y)| (y - c0 - c1 * t - c2 * t * t).powi(2))
        .sum();
    let sigma = (ss / (n - 3.0)).sqrt();
    if !sigma.is_finite() || c1 == 0.0 {
        return f64::INFINITY;
    }
    3.0 * sigma / c1.abs() * d
}

/// Threshold, mode shape and load of mode m (Bloch analysis).
///
/// ```
/// use epiflex::{Params, stability::threshold};
/// let t = threshold(&Params::new(40), 1, None).unwrap();
/// // eps_0 = pi^2 / (2 h^2 L^2), L = 20: the discrete model is within a few per cent
/// let eps0 = std::f64::consts::PI.powi(2) / (2.0 * 4.0 * 400.0);
/// assert!((t.eps_c / eps0 - 1.0).abs() < 0.03);
/// ```
pub fn threshold(p: &Params, m: usize, guess: Option<f64>) -> Result<Threshold> {
    let guess = guess.unwrap_or_else(|| crate::theory::eps_c_estimate(p, m));
    let eps_c = critical_strain(p, m, guess)?;
    let at = p.with_strain(eps_c);
    let pieces = FlatPieces::new(&at)?;
    let (_, u) = pieces.lowest(m);
    let shape = mode_tau(&u);
    Ok(Threshold {
        eps_c,
        mu_c: at.flat_load(),
        mu_c_from_strain: 2.0 * p.h().powi(2) * eps_c,
        q: 2.0 * PI * m as f64 / p.theory_length(),
        tau: shape.tau,
        tau_imag: shape.tau_imag,
        phase: shape.phase,
        mode: m,
        n_cells: p.n_cells,
        method: "bloch",
    })
}

/// The first mode to go unstable under increasing compression (lowest eps_c
/// over m = 1..N/2; modes m and N - m are conjugate).
pub fn first_unstable_mode(p: &Params) -> Result<Threshold> {
    p.validate()?;
    let ms: Vec<usize> = (1..=p.n_cells / 2).collect();
    // A short mode may stay stable for every strain the flat state exists at:
    // it simply has no threshold and cannot be first.
    // the first crossing of the lowest eigenvalue over all modes: one root of
    // min_m lambda_m(eps), each evaluation one flat state and N/2 Bloch blocks
    let lowest = |e: f64| -> (f64, usize) {
        match FlatPieces::new(&p.with_strain(e)) {
            Ok(f) => ms
                .iter()
                .map(|&m| (f.lowest(m).0, m))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a }),
            Err(_) => (f64::NAN, 0),
        }
    };
    let mut g = |e: f64| lowest(e).0;
    let guess = ms
        .iter()
        .map(|&m| crate::theory::eps_c_estimate(p, m))
        .filter(|e| e.is_finite())
        .fold(f64::INFINITY, f64::min);
    let guess = if guess.is_finite() { guess } else { 0.0 };
    let no = || Error::NoThreshold("no mode becomes unstable for strains in (-0.99, 0.99)".into());
    let (a, b) = bracket(&mut g, guess, 0.25 * guess.abs().max(1e-4)).map_err(|_| no())?;
    let eps = brent(&mut g, a, b, 1e-13, 200)?;
    // the mode that crosses there (the lowest just past the root)
    let m = lowest(eps + 1e-9 * eps.abs().max(1e-9)).1;
    if m == 0 {
        return Err(no());
    }
    threshold(p, m, Some(eps))
}

/// [`first_unstable_mode`] knowing the threshold `t` of one mode: where every
/// other mode m = 1..N/2 is stable at t's strain (its lowest Bloch eigenvalue
/// above 1e-9 of the area modulus), t's mode is the first, from one evaluation of the
/// N/2 blocks instead of a root over them (a tenth of the cost at N = 40);
/// else the root. The lowest eigenvalue of each mode falls monotonically with
/// the compression of the flat state in every case tested against the root
/// (`the_first_unstable_mode_knowing_one_threshold_is_the_root`).
pub fn first_unstable_mode_knowing(p: &Params, t: &Threshold) -> Result<Threshold> {
    let m0 = t.mode.min(p.n_cells - t.mode);
    let f = FlatPieces::new(&p.with_strain(t.eps_c))?;
    // the eigenvalues' round-off is ~1e-13 of the blocks' scale, the area modulus
    let floor = 1e-9 * p.area_modulus.max(1.0);
    let others_stable = (1..=p.n_cells / 2)
        .filter(|&m| m != m0)
        .all(|m| f.lowest(m).0 > floor);
    if others_stable {
        Ok(t.clone())
    } else {
        first_unstable_mode(p)
    }
}

/// Buckling (the box length sets the mode) or wrinkling (an intrinsic wavelength).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Columns)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// eps_c(N) keeps falling as N grows: q = 2 pi / L.
    Buckling,
    /// eps_c(N) has an interior minimum at N_opt.
    Wrinkling,
}

/// The optimal wavelength over N (docs/model.md: q0 = 2 pi / (N_opt w0)).
#[derive(Debug, Clone, Serialize, Columns)]
pub struct Optimum {
    /// Buckling or wrinkling.
    pub regime: Regime,
    /// N minimising eps_c(N) on the scanned range.
    pub n_opt: usize,
    /// Whether that minimum is the range's upper end (buckling: eps_c keeps
    /// falling with N, the box's length sets q): then `n_opt` is the bound, not
    /// an optimum (the Python sweep's table shows NaN there).
    pub n_opt_at_range_end: bool,
    /// q0 = 2 pi / (N_opt w0).
    pub q0: f64,
    /// Continuous q0: the minimum of the dispersion eps_c(q) of the infinite chain
    /// between the wavenumbers of N_opt + 1 and N_opt - 1 cells
    /// ([`minimum_wavenumber`]); null in the buckling regime.
    pub q0_continuous: Option<f64>,
    /// eps_c at the continuous q0.
    pub eps_c_continuous: Option<f64>,
    /// tau at the continuous q0.
    pub tau_continuous: Option<f64>,
    /// The flat state's load at eps_c_continuous.
    pub mu_c_continuous: Option<f64>,
    /// eps_c at N_opt.
    pub eps_c: f64,
    /// tau at N_opt.
    pub tau: Option<f64>,
    /// sign(tau) at N_opt.
    pub phase: Phase,
    /// (N, eps_c(N)) at the N evaluated, sorted by N (every N with [`Search::Scan`]).
    pub scan: Vec<(usize, f64)>,
    /// The range of N searched.
    pub range: (usize, usize),
    /// How N_opt was found.
    pub search: Search,
}

/// Default N range: around the theory's estimate of the wavelength, or 3..=120 for buckling.
pub fn default_range(p: &Params) -> (usize, usize) {
    match crate::theory::q0_estimate(p) {
        Some(q) if q > 0.0 => {
            let n = 2.0 * PI / (q * p.w0());
            let lo = ((n / 3.0).floor() as usize).max(3);
            let hi = ((3.0 * n).ceil() as usize).clamp(lo + 8, 4000);
            (lo, hi)
        }
        _ => (3, 120),
    }
}

/// How [`optimum`] found N_opt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Columns)]
#[serde(rename_all = "lowercase")]
pub enum Search {
    /// A coarse grid, then golden-section refinement of its bracket.
    Bracket,
    /// Every N of the range (eps_c(N) was not unimodal on the coarse grid).
    Scan,
}

/// eps_c(N) of the fundamental mode for each N, in parallel, sorted by N.
fn eps_of(p: &Params, ns: &[usize]) -> Result<Vec<(usize, f64)>> {
    ns.par_iter()
        .map(|&n| {
            let q = Params { n_cells: n, ..*p };
            Ok((
                n,
                critical_strain(&q, 1, crate::theory::eps_c_estimate(&q, 1))?,
            ))
        })
        .collect()
}

/// Whether values along increasing N fall strictly, then rise strictly (a V,
/// either arm possibly empty): what a unimodal eps_c(N) shows on any subset.
fn v_shaped(pts: &[(usize, f64)]) -> bool {
    let k = (0..pts.len())
        .min_by(|&a, &b| pts[a].1.total_cmp(&pts[b].1))
        .unwrap_or(0);
    pts[..=k].windows(2).all(|w| w[1].1 < w[0].1) && pts[k..].windows(2).all(|w| w[1].1 > w[0].1)
}

/// The minimum of eps_c(N) over the integers of [lo, hi] by bracketing: eps_c on
/// a coarse geometric grid of 13 N, then golden-section search in the bracket around the
/// grid's minimum. Every evaluated point must lie on one V (unimodal); where
/// they do not, None (the caller scans every N).
/// eps_c at each N given.
type Evaluator<'a> = &'a dyn Fn(&[usize]) -> Result<Vec<(usize, f64)>>;

fn bracket_minimum(eval: Evaluator, lo: usize, hi: usize) -> Result<Option<Vec<(usize, f64)>>> {
    // geometric in N (even in the wavelength's log): a short-wavelength well at
    // small N (wrinkling at N = 8 beside a buckling tail falling to N = 120) lies
    // between grid points a linear grid spaces by 15
    let m = 13;
    let ratio = (hi as f64 / lo as f64).ln();
    let mut grid: Vec<usize> = (0..m)
        .map(|k| {
            let n = (lo as f64 * (ratio * k as f64 / (m - 1) as f64).exp()).round() as usize;
            n.clamp(lo, hi)
        })
        .collect();
    grid.dedup();
    let mut seen: std::collections::BTreeMap<usize, f64> = eval(&grid)?.into_iter().collect();
    let coarse: Vec<(usize, f64)> = seen.iter().map(|(&n, &e)| (n, e)).collect();
    if !v_shaped(&coarse) {
        return Ok(None);
    }
    let k = (0..coarse.len())
        .min_by(|&a, &b| coarse[a].1.total_cmp(&coarse[b].1))
        .expect("non-empty grid");
    // the minimum lies between the grid's neighbours of its smallest value
    let (mut a, mut b) = (
        coarse[k.saturating_sub(1)].0,
        coarse[(k + 1).min(coarse.len() - 1)].0,
    );
    let mut f = |n: usize| -> Result<f64> {
        if let Some(&e) = seen.get(&n) {
            return Ok(e);
        }
        let e = eval(&[n])?[0].1;
        seen.insert(n, e);
        Ok(e)
    };
    // golden sections on the integers until the bracket holds three points
    const R: f64 = 0.381_966_011_250_105_1;
    while b - a > 2 {
        let c = a + ((b - a) as f64 * R).round().max(1.0) as usize;
        let d = (b - ((b - a) as f64 * R).round().max(1.0) as usize).max(c + 1);
        if d >= b {
            break;
        }
        if f(c)? <= f(d)? { b = d } else { a = c }
    }
    // both neighbours of the minimum (the continuous q0 lies between them)
    let mut best = a;
    for n in a..=b {
        if f(n)? < f(best)? {
            best = n;
        }
    }
    for n in [best.saturating_sub(1), best + 1] {
        if (lo..=hi).contains(&n) {
            f(n)?;
        }
    }
    let pts: Vec<(usize, f64)> = seen.into_iter().collect();
    Ok(v_shaped(&pts).then_some(pts))
}

/// The minimum of eps_c(N) over N in `range` (inclusive; default from
/// [`default_range`]) and the regime: by bracketing ([`Search::Bracket`]), or by
/// scanning every N where eps_c(N) is not unimodal on the coarse grid. `scan`
/// holds the N evaluated. [`optimum_scan`] scans every N.
///
/// ```
/// use epiflex::{Params, stability::{optimum, optimum_scan}};
/// let p = Params { delta: 2.0, ..Params::new(20) };
/// let (a, b) = (optimum(&p, None).unwrap(), optimum_scan(&p, None).unwrap());
/// assert_eq!((a.n_opt, a.eps_c), (b.n_opt, b.eps_c));
/// assert!(a.scan.len() < b.scan.len());
/// ```
pub fn optimum(p: &Params, range: Option<(usize, usize)>) -> Result<Optimum> {
    let (lo, hi) = check_range(p, range)?;
    match bracket_minimum(&|ns: &[usize]| eps_of(p, ns), lo, hi)? {
        Some(pts) => assemble(p, pts, (lo, hi), Search::Bracket),
        None => optimum_scan(p, range),
    }
}

fn check_range(p: &Params, range: Option<(usize, usize)>) -> Result<(usize, usize)> {
    let (lo, hi) = range.unwrap_or_else(|| default_range(p));
    if lo < 3 || hi < lo + 2 {
        return Err(Error::InvalidParameter {
            name: "n_range",
            value: format!("{lo}..{hi}"),
            range: "3 <= n_min and n_min + 2 <= n_max".into(),
        });
    }
    Ok((lo, hi))
}

/// [`optimum`] by eps_c(N) at every N of the range.
pub fn optimum_scan(p: &Params, range: Option<(usize, usize)>) -> Result<Optimum> {
    let (lo, hi) = check_range(p, range)?;
    let ns: Vec<usize> = (lo..=hi).collect();
    assemble(p, eps_of(p, &ns)?, (lo, hi), Search::Scan)
}

/// The optimum from the evaluated points `scan` (sorted by N, their minimum a
/// local minimum of eps_c(N) on the integers, or at an end of the range).
fn assemble(
    p: &Params,
    scan: Vec<(usize, f64)>,
    range: (usize, usize),
    search: Search,
) -> Result<Optimum> {
    let k = (0..scan.len())
        .min_by(|&a, &b| scan[a].1.total_cmp(&scan[b].1))
        .expect("non-empty scan");
    let n_opt = scan[k].0;
    let interior = k > 0
        && k + 1 < scan.len()
        && scan[k - 1].0 + 1 == scan[k].0
        && scan[k].0 + 1 == scan[k + 1].0;
    let regime = if scan[k].0 == range.1 {
        Regime::Buckling
    } else {
        Regime::Wrinkling
    };
    let w0 = p.w0();
    let q_of = |n: usize| 2.0 * PI / (n as f64 * w0);
    let cont = if interior {
        Some(minimum_wavenumber(
            p,
            q_of(scan[k + 1].0),
            q_of(scan[k - 1].0),
        )?)
    } else {
        None
    };
    let best = threshold(
        &Params {
            n_cells: n_opt,
            ..*p
        },
        1,
        Some(scan[k].1),
    )?;
    Ok(Optimum {
        regime,
        n_opt,
        n_opt_at_range_end: n_opt == range.1,
        q0: q_of(n_opt),
        q0_continuous: cont.as_ref().map(|c| c.q),
        eps_c_continuous: cont.as_ref().map(|c| c.eps_c),
        mu_c_continuous: cont.as_ref().map(|c| c.mu_c),
        tau_continuous: cont.as_ref().and_then(|c| c.tau),
        eps_c: best.eps_c,
        tau: best.tau,
        phase: best.phase,
        scan,
        range,
        search,
    })
}

/// The critical mode m drawn at a finite amplitude: the eigenvector's mid-line
/// displacement is added to the flat state at eps_c, and each lateral edge is
/// turned (a finite rotation) to the eigenvector's tilt and given its first-order
/// length H + (delta ya - delta yb). A plain linear superposition would stretch
/// every tilted edge by H theta^2 / 2, which at drawing amplitudes swamps the
/// thickness modulation tau describes. `amplitude` is the largest vertex
/// displacement of the eigenvector.
pub fn mode_state(p: &Params, t: &Threshold, amplitude: f64) -> Result<Tissue> {
    let at = p.with_strain(t.eps_c);
    let (_, u) = FlatPieces::new(&at)?.lowest(t.mode);
    let flat = Tissue::flat(&at)?;
    let n = p.n_cells;
    let theta = 2.0 * PI * t.mode as f64 / n as f64;
    let mut disp = vec![0.0; 4 * n];
    for j in 0..n {
        let ph = C64::from_polar(1.0, theta * j as f64);
        for c in 0..4 {
            disp[4 * j + c] = (u[c] * ph).re;
        }
    }
    let big = disp
        .chunks_exact(2)
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max)
        .max(1e-300);
    let s = amplitude / big;
    let mut tissue = flat.clone();
    for j in 0..n {
        let f = &flat.dofs[4 * j..4 * j + 4];
        let d: Vec<f64> = disp[4 * j..4 * j + 4].iter().map(|v| s * v).collect();
        let h = f[AY] - f[BY];
        let mid = [
            0.5 * (f[BX] + f[AX] + d[BX] + d[AX]),
            0.5 * (f[BY] + f[AY] + d[BY] + d[AY]),
        ];
        let tilt = [d[AX] - d[BX], h];
        let norm = tilt[0].hypot(tilt[1]);
        let e = [tilt[0] / norm, tilt[1] / norm];
        let l = h + d[AY] - d[BY];
        let out = &mut tissue.dofs[4 * j..4 * j + 4];
        out[BX] = mid[0] - 0.5 * l * e[0];
        out[BY] = mid[1] - 0.5 * l * e[1];
        out[AX] = mid[0] + 0.5 * l * e[0];
        out[AY] = mid[1] + 0.5 * l * e[1];
    }
    Ok(tissue)
}

/// The largest drawing amplitude (as [`mode_state`] takes it) below `limit` at which
/// the drawn mode is a valid tissue (no inverted cell, no self-contact:
/// [`crate::contact::geometry_problem`]), found by bisection to 0.1 %.
pub fn max_mode_amplitude(p: &Params, t: &Threshold, limit: f64) -> Result<f64> {
    let ok = |a: f64| -> Result<bool> {
        Ok(crate::contact::geometry_problem(&mode_state(p, t, a)?).is_none())
    };
    if ok(limit)? {
        return Ok(limit);
    }
    let (mut lo, mut hi) = (0.0, limit);
    while hi - lo > 1e-3 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

#[cfg(test)]
mod bulk_tests;
#[cfg(test)]
mod tests;
