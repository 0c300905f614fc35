//! Newton for objectives with a dense non-local Hessian term ([`NonLocal`]): the
//! step solves H p = -g by preconditioned conjugate gradients, the operator the
//! sparse part's envelope matrix plus the non-local term by its own (FFT)
//! product. No dense matrix is formed; each product is O(N log N).
//!
//! The preconditioner, where the term is a circulant on one variable per site
//! (a stroma under a periodic chain: [`NonLocal::sites`]), is the envelope
//! Cholesky factor of the sparse part together with auxiliary layers whose
//! Schur complement is the term to ~5e-3 at every wavelength
//! ([`KernelLayers`]): exact for the cells' non-uniformity, near exact for the
//! stroma, so CG's iterations hardly grow with the box (docs/benchmarks.md,
//! "Wrinkles on a half-space stroma"). Otherwise (the ring) it is the sparse
//! part's factor with a diagonal stand-in for the term
//! ([`NonLocal::preconditioner_diagonal`]), which misses the term at the long
//! waves. EPIFLEX_PRECONDITIONER=sparse selects the second everywhere, for
//! benchmarks side by side.
//!
//! The certificate is the same as for the sparse Newton (docs/model.md, "Certified
//! minimum"): force, Newton step and noise step within their tolerances and the
//! Hessian positive definite, which conjugate gradients test as they go (a
//! direction of non-positive curvature ends them) and inverse iteration confirms
//! with the lowest eigenvalue.

use super::linalg::{Factor, Hessian, KernelLayers, Pattern, SymbolicCholesky, lowest_pairs};
use super::{
    Certificate, HessianLayout, NonLocal, Objective, Observer, Outcome, Point, Settings,
    certify_polished, checkpoint, conclude,
};
use crate::error::{Error, Result};
use crate::numeric::dot;
use epiflex_fft::{Complex64, Plan};

/// H v in the reduced variables: the envelope matrix (the sparse part) plus the
/// non-local term.
struct Operator<'a> {
    nl: &'a dyn NonLocal,
    pat: &'a Pattern,
    h: &'a Hessian,
    x: &'a [f64],
    /// A multiple of the identity added (0 but for shifted eigen-analyses).
    shift: f64,
}

impl<'a> Operator<'a> {
    /// The operator at x with the envelope matrix h.
    fn new(
        nl: &'a dyn NonLocal,
        pat: &'a Pattern,
        h: &'a Hessian,
        x: &'a [f64],
        shift: f64,
    ) -> Self {
        Operator {
            nl,
            pat,
            h,
            x,
            shift,
        }
    }

    fn apply(&self, v: &[f64]) -> Vec<f64> {
        let mut out = self.h.matvec(v);
        if self.shift != 0.0 {
            out.iter_mut()
                .zip(v)
                .for_each(|(o, a)| *o += self.shift * a);
        }
        let mut extra = vec![0.0; v.len()];
        self.nl.apply(self.x, &self.pat.expand(v), &mut extra);
        for (o, e) in out.iter_mut().zip(self.pat.reduce(&extra)) {
            *o += e;
        }
        out
    }
}

thread_local! {
    static PRODUCTS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The number of conjugate-gradient iterations (operator products) run on this
/// thread so far: a cost measure for benchmarks (docs/benchmarks.md).
pub fn cg_iterations() -> usize {
    PRODUCTS.with(|c| c.get())
}

/// How conjugate gradients ended.
enum CgEnd {
    /// Converged (or out of iterations) inside the radius.
    Inside(Vec<f64>),
    /// Stopped at the radius: past it, or along a direction of non-positive
    /// curvature.
    Boundary(Vec<f64>),
    /// A direction of non-positive curvature with no radius to stop at.
    Negative(f64),
}

/// Conjugate gradients on A p = b preconditioned with `m` (a factorisation of
/// an approximation of A) from p = 0, to a residual of `rtol` |b| in the
/// preconditioned norm; with a `radius`, truncated at |p| = radius (Steihaug
/// 1983, Toint 1981): where an iterate would leave the ball or a direction of
/// non-positive curvature appears, the step goes along that direction to the
/// boundary. Without one, such a direction ends it ([`CgEnd::Negative`]).
fn cg(op: &Operator, m: &Precond, b: &[f64], rtol: f64, radius: Option<f64>) -> CgEnd {
    let n = b.len();
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z = r.clone();
    m.solve(&mut z);
    let mut d = z.clone();
    let mut rz = dot(&r, &z);
    let target = rtol * rtol * rz.abs();
    for _ in 0..(2 * n).clamp(50, 2000) {
        if rz.abs() <= target || rz == 0.0 {
            break;
        }
        PRODUCTS.with(|c| c.set(c.get() + 1));
        let ad = op.apply(&d);
        let curv = dot(&d, &ad);
        let alpha = rz / curv;
        let negative = curv.is_nan() || curv <= 0.0;
        match radius {
            None if negative => return CgEnd::Negative(curv / dot(&d, &d).max(1e-300)),
            Some(radius) => {
                let past = || {
                    let xn: f64 = x.iter().zip(&d).map(|(a, b)| (a + alpha * b).powi(2)).sum();
                    xn >= radius * radius
                };
                if negative || past() {
                    // tau >= 0 with |x + tau d| = radius
                    let (dd, xd, xx) = (dot(&d, &d), dot(&x, &d), dot(&x, &x));
                    let disc = (xd * xd + dd * (radius * radius - xx)).max(0.0);
                    let tau = (-xd + disc.sqrt()) / dd.max(1e-300);
                    x.iter_mut().zip(&d).for_each(|(a, b)| *a += tau * b);
                    return CgEnd::Boundary(x);
                }
            }
            None => {}
        }
        for k in 0..n {
            x[k] += alpha * d[k];
            r[k] -= alpha * ad[k];
        }
        z.copy_from_slice(&r);
        m.solve(&mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            d[k] = z[k] + beta * d[k];
        }
    }
    CgEnd::Inside(x)
}

/// Solves A p = b by [`cg`] without a radius: Err with the curvature of a
/// direction d with d.A d <= 0 (A not positive definite).
fn pcg(op: &Operator, m: &Precond, b: &[f64], rtol: f64) -> std::result::Result<Vec<f64>, f64> {
    match cg(op, m, b, rtol, None) {
        CgEnd::Inside(x) | CgEnd::Boundary(x) => Ok(x),
        CgEnd::Negative(curvature) => Err(curvature),
    }
}

/// The preconditioner of conjugate gradients (reduced variables).
enum Precond {
    /// A factorisation of the sparse part with a stand-in for the non-local term.
    Sparse(Factor),
    /// A factorisation of the sparse part with the non-local term's layers, of
    /// the variables' count (the layers' variables follow them: zero in the
    /// right-hand side, dropped from the solution, which is the Schur
    /// complement's solve).
    Layered(Factor, usize),
}

impl Precond {
    fn solve(&self, z: &mut [f64]) {
        match self {
            Precond::Sparse(f) => f.solve(z),
            Precond::Layered(f, dim) => {
                let mut aug = vec![0.0; f.dim()];
                aug[..*dim].copy_from_slice(z);
                f.solve(&mut aug);
                z.copy_from_slice(&aug[..*dim]);
            }
        }
    }
}

/// The symbolic factorisation of the sparse part's pattern with the non-local
/// term's layers, and the layers' values, found once per objective: where
/// [`NonLocal::sites`] says the term is a scalar circulant.
pub(crate) struct Layered {
    chol: SymbolicCholesky,
    values: Vec<f64>,
}

impl Layered {
    /// The layers of `nl` at x with `f`'s pattern, or None where the term is not
    /// a circulant on one variable per site (or the choice is the plain sparse
    /// factor: EPIFLEX_PRECONDITIONER=sparse, for benchmarks side by side).
    pub(crate) fn new(f: &dyn Objective, nl: &dyn NonLocal, x: &[f64]) -> Option<Layered> {
        if std::env::var("EPIFLEX_PRECONDITIONER").is_ok_and(|v| v == "sparse") {
            return None;
        }
        let dim = f.dim();
        let n = nl.sites().filter(|&n| n > 1 && dim.is_multiple_of(n))?;
        let b = dim / n;
        let (comp, column) = scalar_column(nl, x, n, b)?;
        let mut z: Vec<Complex64> = (0..n)
            .map(|j| Complex64::new(column[b * j + comp], 0.0))
            .collect();
        Plan::forward(n).process(&mut z);
        let stiffness: Vec<f64> = z.iter().map(|c| c.re).collect();
        // where the longest wave's stiffness, the sparse factor's stand-in, is
        // within a factor 10 of the kernel at every wave longer than four sites
        // (a layer stroma, whose kernel is nearly constant up to its depth's
        // wavenumber), CG needs no more iterations with it, and each is cheaper
        if (1..=n / 4).all(|k| stiffness[k] <= 10.0 * stiffness[1]) {
            return None;
        }
        let layers = KernelLayers::fit(n, b, comp, &stiffness)?;
        let pattern = Pattern::from_structure(
            layers.dim(),
            &|put: &mut dyn FnMut(usize, usize)| {
                f.hessian_pattern(x, put);
                layers.structure(put);
            },
            &f.pinned(),
            &f.ties(),
        );
        let chol = SymbolicCholesky::new(&pattern)?;
        let values = layers.values();
        Some(Layered { chol, values })
    }
}

/// The component c and the column of `nl` at the unit vector of component c of
/// site 0, where exactly one component responds and only in itself.
fn scalar_column(nl: &dyn NonLocal, x: &[f64], n: usize, b: usize) -> Option<(usize, Vec<f64>)> {
    let mut found = None;
    for c in 0..b {
        let mut e = vec![0.0; n * b];
        e[c] = 1.0;
        let mut out = vec![0.0; n * b];
        nl.apply(x, &e, &mut out);
        let size = out.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if size == 0.0 {
            continue;
        }
        let stray = (0..n * b)
            .filter(|i| i % b != c)
            .fold(0.0f64, |m, i| m.max(out[i].abs()));
        if found.is_some() || stray > 1e-12 * size {
            return None;
        }
        found = Some((c, out));
    }
    found
}

/// The preconditioner at x: the sparse part with the non-local term's layers
/// where there are ([`Layered`]), else [`sparse_preconditioner`]. `shift` is
/// added to the diagonal of the variables (shifted eigen-analyses).
fn preconditioner(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x: &[f64],
    (h, pat): (&Hessian, &Pattern),
    layered: Option<&Layered>,
    shift: f64,
) -> Result<Precond> {
    if let Some(l) = layered {
        let a = l.chol.assemble(|block| {
            f.hessian_blocks(x, block);
            block(&l.values);
        });
        // (the variables come first, free or not as in pat)
        let a = if shift != 0.0 {
            a.plus_diagonal(&free_diagonal(pat, shift))
        } else {
            a
        };
        return shifted_factor(&a).map(|m| Precond::Layered(m, pat.dim()));
    }
    if shift != 0.0 {
        let h = h.plus_diagonal(&free_diagonal(pat, shift));
        return sparse_preconditioner(&h, nl, pat).map(Precond::Sparse);
    }
    sparse_preconditioner(h, nl, pat).map(Precond::Sparse)
}

/// The sparse part's factorisation with the non-local term's stand-in diagonal,
/// or shifted up by decades until it exists (a preconditioner need not be the
/// matrix).
fn sparse_preconditioner(h: &Hessian, nl: &dyn NonLocal, pat: &Pattern) -> Result<Factor> {
    for level in 0.. {
        let Some(d) = nl.preconditioner_diagonal(level) else {
            break;
        };
        let d: Vec<(usize, f64)> = pat
            .reduce(&d)
            .into_iter()
            .enumerate()
            .filter(|&(_, v)| v != 0.0)
            .collect();
        if let Some(f) = h.plus_diagonal(&d).factor(0.0) {
            return Ok(f);
        }
    }
    shifted_factor(h)
}

/// The factor of h, or of h shifted up by decades until it exists.
fn shifted_factor(h: &Hessian) -> Result<Factor> {
    if let Some(f) = h.factor(0.0) {
        return Ok(f);
    }
    // past the Gershgorin bound the shifted matrix is diagonally dominant
    let scale = h.gershgorin();
    let mut shift = 1e-10 * scale;
    while shift <= 10.0 * scale {
        if let Some(f) = h.factor(shift) {
            return Ok(f);
        }
        shift *= 10.0;
    }
    Err(Error::Singular(
        "no shift makes the sparse Hessian factor".into(),
    ))
}

const RTOL: f64 = 1e-12;

/// Vectors beyond k in the block of the soft subspace (k > 1): the sidebands of
/// a long box cluster above the soft modes, and the block converges at the
/// ratio lambda_k / lambda_{k+guard+1}. With 3 instead of 1, 9870 half-space
/// cells at 1.002 eps_c take 5444 CG iterations instead of 7979 (58 s instead
/// of 84 s), 987 at 1.2 eps_c 45 Newton steps instead of 210; with 5, no
/// fewer at 9870 and 13428 at 987.
const SOFT_GUARD: usize = 3;

/// The envelope matrix of the sparse part at x and its preconditioner, with
/// the non-local term's layers where given.
fn matrix_and_preconditioner(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    cache: &HessianLayout,
    x: &[f64],
    layered: Option<&Layered>,
    shift: f64,
) -> Result<(Hessian, Precond)> {
    let h = cache.matrix(f, x);
    let m = preconditioner(f, nl, x, (&h, cache.pattern()), layered, shift)?;
    Ok((h, m))
}

/// H^-1 b in the reduced variables of `cache` at x, by PCG; None where the Hessian
/// shows a direction of non-positive curvature (it is not positive definite).
pub(crate) fn solve(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    cache: &HessianLayout,
    x: &[f64],
    b: &[f64],
) -> Result<Option<Vec<f64>>> {
    let (h, m) = matrix_and_preconditioner(f, nl, cache, x, Layered::new(f, nl, x).as_ref(), 0.0)?;
    let op = Operator::new(nl, cache.pattern(), &h, x, 0.0);
    Ok(pcg(&op, &m, b, RTOL).ok())
}

/// The k lowest eigenpairs of the Hessian at x (reduced variables) by block
/// inverse iteration on H + shift I (each solve by PCG): None where that is not
/// positive definite (CG meets a direction of non-positive curvature).
pub(crate) fn lowest_modes(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x: &[f64],
    cache: &HessianLayout,
    k: usize,
    shift: f64,
) -> Result<Option<super::linalg::Pairs>> {
    let (h, m) =
        matrix_and_preconditioner(f, nl, cache, x, Layered::new(f, nl, x).as_ref(), shift)?;
    let op = Operator::new(nl, cache.pattern(), &h, x, shift);
    Ok(operator_pairs(&op, &m, k, &[])
        .ok()
        .map(|p| p.into_iter().map(|(l, v)| (l - shift, v)).collect()))
}

/// The k lowest eigenpairs of the operator by block inverse iteration (each
/// solve by PCG; the Rayleigh quotients by the exact product: upper bounds on
/// the eigenvalues whatever the accuracy of the solves), to the products'
/// round-off (1e-14 of the sparse part's Gershgorin bound); Err with the
/// curvature CG met where the operator is not positive definite.
fn operator_pairs(
    op: &Operator,
    m: &Precond,
    k: usize,
    start: &[Vec<f64>],
) -> std::result::Result<super::linalg::Pairs, f64> {
    let mut negative = None;
    let mut solve = |v: &[f64]| match pcg(op, m, v, 1e-10) {
        Ok(w) => Some(w),
        Err(curvature) => {
            negative = Some(curvature);
            None
        }
    };
    let mut apply = |v: &[f64]| op.apply(v);
    let pairs = lowest_pairs(
        op.pat.free(),
        (k, if k > 1 { SOFT_GUARD } else { 1 }),
        (30, 1e-14 * op.h.gershgorin()),
        start,
        &mut solve,
        &mut apply,
    );
    match (pairs, negative) {
        (Some(p), None) if !p.is_empty() => Ok(p),
        (_, curvature) => Err(curvature.unwrap_or(f64::NEG_INFINITY)),
    }
}

/// The CG iterations of one solve H p = b at x (reduced variables), with the
/// layered preconditioner and with the sparse one: (layered, sparse); None
/// where the term has no layers or H is not positive definite.
#[cfg(test)]
pub(crate) fn iterations_side_by_side(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x: &[f64],
    b: &[f64],
) -> Option<(usize, usize)> {
    let cache = HessianLayout::new(f, x).ok()?;
    let layered = Layered::new(f, nl, x)?;
    let count = |l: Option<&Layered>| {
        let (h, m) = matrix_and_preconditioner(f, nl, &cache, x, l, 0.0).ok()?;
        let op = Operator::new(nl, cache.pattern(), &h, x, 0.0);
        let before = cg_iterations();
        pcg(&op, &m, b, RTOL).ok().map(|_| cg_iterations() - before)
    };
    let with = count(Some(&layered))?;
    let without = count(None)?;
    Some((with, without))
}

/// (i, d) for every free variable i.
fn free_diagonal(pat: &Pattern, d: f64) -> Vec<(usize, f64)> {
    (0..pat.dim())
        .filter(|&i| pat.is_free(i))
        .map(|i| (i, d))
        .collect()
}

/// The certificate of x with a non-local Hessian term.
pub(crate) fn certify(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x: &[f64],
    g: &[f64],
    cache: &HessianLayout,
    s: &Settings,
) -> Result<Certificate> {
    certify_with(f, nl, (x, g), cache, Layered::new(f, nl, x).as_ref(), s)
}

/// [`certify`] with the layers found once by the minimiser, which certifies up
/// to four times at its end (a polish each).
fn certify_with(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    (x, g): (&[f64], &[f64]),
    cache: &HessianLayout,
    layered: Option<&Layered>,
    s: &Settings,
) -> Result<Certificate> {
    let pat = cache.pattern();
    let (h, m) = matrix_and_preconditioner(f, nl, cache, x, layered, 0.0)?;
    let op = Operator::new(nl, pat, &h, x, 0.0);
    let max_force = f.max_force(g);
    let noise = f.gradient_noise(x, g);
    let noise_force = noise.as_ref().map_or(0.0, |d| f.max_force(d));
    let gr = pat.reduce(g);
    let not_pd = |curv: f64| Certificate::not_positive_definite(max_force, curv, noise_force);
    let minus: Vec<f64> = gr.iter().map(|v| -v).collect();
    let step = match pcg(&op, &m, &minus, RTOL) {
        Ok(p) => p,
        Err(curvature) => return Ok(not_pd(curvature)),
    };
    // the lowest eigenpair alone decides positive definiteness; the three
    // lowest only where the state is certified modulo soft modes or not at all
    // (their block converges slowly where the sidebands cluster, tripling a
    // certificate's cost)
    let lowest = |k: usize, start: &[Vec<f64>]| operator_pairs(&op, &m, k, start);
    let pairs = match lowest(1, &[]) {
        Ok(p) => p,
        Err(curvature) => return Ok(not_pd(curvature)),
    };
    let lambda = pairs[0].0;
    let pinned_free = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let decrement = -0.5 * dot(&gr, &step);
    let step_r = step;
    let step = pat.expand(&step_r);
    let newton_step = pinned_free(&step);
    let noise_r = match noise {
        Some(d) => match pcg(&op, &m, &pat.reduce(&d), 1e-8) {
            Ok(w) => w,
            Err(curvature) => return Ok(not_pd(curvature)),
        },
        None => Vec::new(),
    };
    let noise = if noise_r.is_empty() {
        Vec::new()
    } else {
        pat.expand(&noise_r)
    };
    let noise_step = pinned_free(&noise);
    let positive_definite = lambda > 0.0;
    let mut c = Certificate {
        max_force,
        newton_step,
        min_eigenvalue: lambda,
        lowest_eigenvalues: pairs.iter().map(|p| p.0).collect(),
        positive_definite,
        noise_force,
        noise_step,
        decrement,
        certified: positive_definite
            && max_force <= s.tol
            && newton_step <= s.step_tol
            && noise_step <= s.step_tol,
        soft_mode: None,
        step,
        noise,
        stiff_step: Vec::new(),
    };
    if !c.certified
        && positive_definite
        && let Ok(pairs) = lowest(3, &[pairs[0].1.clone()])
    {
        c.lowest_eigenvalues = pairs.iter().map(|p| p.0).collect();
        c.modulo_soft_modes(
            pat,
            (&gr, &step_r, &noise_r),
            &pairs,
            (&|g| f.max_force(g), f.value_noise(x)),
            s,
        );
    }
    Ok(c)
}

/// Trust-region Newton with truncated conjugate-gradient steps ([`cg`]):
/// the radius (Euclidean, over the free variables; 0.05 sqrt(A0) per variable
/// at the start) follows the ratio of actual to predicted decrease, as the
/// sparse Newton's does; inside it and where the Hessian is positive definite
/// the step is the Newton step.
pub(crate) fn minimize(
    name: &'static str,
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x0: Vec<f64>,
    s: &Settings,
    obs: &mut dyn Observer,
) -> Result<Outcome> {
    let cache = HessianLayout::new(f, &x0)?;
    let pat = cache.pattern();
    let layered = Layered::new(f, nl, &x0);
    let mut x = x0;
    let mut g = vec![0.0; f.dim()];
    let mut e = f.gradient(&x, &mut g);
    let free = (0..x.len()).filter(|&i| pat.is_free(i)).count().max(1) as f64;
    let max_radius = free.sqrt();
    let mut radius = 0.05 * free.sqrt();
    let mut stalled = 0usize;
    for it in 0.. {
        let mf = checkpoint(name, f, s, obs, Point::at(it, &x, e, &g))?;
        let (h, m) = matrix_and_preconditioner(f, nl, &cache, &x, layered.as_ref(), 0.0)?;
        let op = Operator::new(nl, pat, &h, &x, 0.0);
        let gr = pat.reduce(&g);
        let minus: Vec<f64> = gr.iter().map(|v| -v).collect();
        let noise = f.value_noise(&x);
        let mut next = None;
        for _ in 0..20 {
            // a noisy start of many cells has many local directions of negative
            // curvature: the truncated step keeps what CG gained in the others
            let (p, boundary) = match cg(&op, &m, &minus, RTOL, Some(radius)) {
                CgEnd::Inside(p) => (p, false),
                CgEnd::Boundary(p) => (p, true),
                // (with a radius it stops there instead)
                CgEnd::Negative(_) => break,
            };
            let full = pat.expand(&p);
            let len = full.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            if !boundary && (mf <= s.tol && len <= s.step_tol || stalled >= 3) {
                let (x, e, _, c) = certify_polished(f, pat, (x, e, g), &mut |x, g| {
                    certify_with(f, nl, (x, g), &cache, layered.as_ref(), s)
                })?;
                return conclude(name, x, e, it, c, s);
            }
            let hp = op.apply(&p);
            let pred = -(dot(&gr, &p) + 0.5 * dot(&p, &hp));
            let mut t = f.retract(&x, &full);
            pat.enforce(&x, &mut t);
            let mut gt = vec![0.0; t.len()];
            let et = f.gradient(&t, &mut gt);
            let plen = dot(&p, &p).sqrt();
            let rho = if !(et.is_finite() && f.admissible(&t)) {
                -1.0
            } else {
                super::decrease_ratio((e, et), (&g, &gt), (&x, &t), pred, noise)
            };
            if rho < 0.25 {
                radius = 0.5 * plen.max(1e-16);
            } else if rho > 0.75 && boundary {
                radius = (2.0 * radius).min(max_radius);
            }
            if rho > 0.05 {
                next = Some((t, gt, et));
                break;
            }
            if radius < 1e-14 {
                break;
            }
        }
        match next {
            Some((t, gt, et)) => {
                stalled = if e - et <= noise { stalled + 1 } else { 0 };
                x = t;
                g = gt;
                e = et;
            }
            None => {
                stalled += 1;
                if stalled > 5 || radius < 1e-14 {
                    let (x, e, _, c) = certify_polished(f, pat, (x, e, g), &mut |x, g| {
                        certify_with(f, nl, (x, g), &cache, layered.as_ref(), s)
                    })?;
                    return conclude(name, x, e, it, c, s);
                }
            }
        }
    }
    unreachable!("checkpoint ends the loop at max_iter")
}
