//! Where a fit starts. A least-squares walk from one point finds the minimum
//! of chi^2 in its basin, and a point where the model cannot produce the
//! observables at all (a linear model that buckles while the data have no
//! length to set its wavelength) has no chi^2: a single start in the wrong
//! regime ended the fit, though the data lay elsewhere in the bounds. So the
//! linear model walks from the problem's start, and where that walk fails or
//! ends at a chi^2 above the number of measurements (more than noise gives), it
//! scans a grid of the box and walks again from each point better than the
//! first walk's end (at most three): the least chi^2 is the result.
//! A point without chi^2 is a region the walk leaves (its steps there are
//! rejected); only where no point scanned has one is it said that the
//! measurements are out of the model's reach.
//!
//! The nonlinear model (one relaxation a point) starts where its observables
//! put it (`nonlinear_start`), as before.

use super::{Fitted, Kind, Problem};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// How many of the scan's points better than the first walk's end the walk
/// starts from again.
const WALKS: usize = 3;

/// Points of the box `bounds`: a grid of cell centres (6 a side for one or two
/// parameters, 4 for three, 3 for four), beyond four parameters 100 points of
/// the Halton sequence. Deterministic.
pub(super) fn scan_points(bounds: &[(&str, f64, f64)]) -> Vec<Vec<f64>> {
    let k = bounds.len();
    let at = |u: &[f64]| -> Vec<f64> {
        u.iter()
            .zip(bounds)
            .map(|(t, &(_, lo, hi))| lo + t * (hi - lo))
            .collect()
    };
    let side: usize = match k {
        0 => return Vec::new(),
        1 | 2 => 6,
        3 => 4,
        4 => 3,
        _ => {
            return (1..=100)
                .map(|i| {
                    at(&(0..k)
                        .map(|d| halton(i, PRIMES[d % PRIMES.len()]))
                        .collect::<Vec<_>>())
                })
                .collect();
        }
    };
    let count = side.pow(k as u32);
    (0..count)
        .map(|mut i| {
            let u: Vec<f64> = (0..k)
                .map(|_| {
                    let c = i % side;
                    i /= side;
                    (c as f64 + 0.5) / side as f64
                })
                .collect();
            at(&u)
        })
        .collect()
}

const PRIMES: [usize; 8] = [2, 3, 5, 7, 11, 13, 17, 19];

/// The radical inverse of i in `base`: the Halton sequence's coordinate.
fn halton(mut i: usize, base: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

impl Problem {
    /// The least chi^2 in the bounds: for the linear model the walk from the
    /// problem's start and from the scan's best points; for the nonlinear one
    /// the walk from its start.
    pub(super) fn minimise(&self) -> Result<Fitted> {
        if self.kind == Kind::Nonlinear {
            return self.minimise_from(self.start());
        }
        // a walk that ends where chi^2 is what the noise gives needs no scan
        let first = self.minimise_from(self.start());
        let good = self.data.len().max(1) as f64;
        if matches!(&first, Ok(f) if f.chi2 <= good) {
            return first;
        }
        let candidates = scan_points(&self.fit);
        crate::cancel::check()?;
        // chi^2 at each point (in the candidates' order, whatever the threads)
        let scanned: Vec<Result<f64>> = candidates
            .par_iter()
            .map(|x| {
                let (_, e) = self.evaluate(x)?;
                Ok(self.residuals(&e).norm_squared())
            })
            .collect();
        let mut ranked: Vec<(usize, f64)> = scanned
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.as_ref().ok().map(|&c| (i, c)))
            .filter(|(_, c)| c.is_finite())
            .collect();
        ranked.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        if ranked.is_empty() && first.is_err() {
            let why = first.err().map_or_else(String::new, |e| e.to_string());
            return Err(Error::OutOfReach(format!(
                "at none of {} points of the bounds ({}) nor at the start can the model produce \
                 these measurements; at the start: {why}",
                candidates.len(),
                self.bounds_in_words()
            )));
        }
        // again from each point better than the first walk's end
        let bar = first.as_ref().map_or(f64::INFINITY, |f| f.chi2);
        let more: Vec<usize> = ranked
            .iter()
            .filter(|&&(_, c)| c < bar)
            .map(|r| r.0)
            .take(WALKS)
            .collect();
        let walks: Vec<Result<Fitted>> = more
            .par_iter()
            .map(|&i| self.minimise_from(candidates[i].clone()))
            .collect();
        let mut best = first;
        for w in walks {
            match (&best, w) {
                (Ok(b), Ok(f)) if f.chi2 < b.chi2 => best = Ok(f),
                (Err(_), Ok(f)) => best = Ok(f),
                _ => {}
            }
        }
        best
    }

    /// The fit's bounds in words: "delta in [1, 3], bm_rigidity in [0, 1]".
    fn bounds_in_words(&self) -> String {
        self.fit
            .iter()
            .map(|(n, lo, hi)| format!("{n} in [{lo}, {hi}]"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scan_covers_the_box_inside_its_bounds() {
        let b = [("gamma", 2.0, 8.0), ("delta", -1.0, 1.0)];
        let pts = scan_points(&b);
        assert_eq!(pts.len(), 36);
        assert!(
            pts.iter()
                .all(|x| x[0] > 2.0 && x[0] < 8.0 && x[1] > -1.0 && x[1] < 1.0)
        );
        // the first and last cells' centres
        assert!((pts[0][0] - 2.5).abs() < 1e-12 && (pts[35][1] - (1.0 - 1.0 / 6.0)).abs() < 1e-12);
        let five = [("a", 0.0, 1.0); 5];
        let h = scan_points(&five);
        assert_eq!(h.len(), 100);
        assert!((halton(1, 2) - 0.5).abs() < 1e-15 && (halton(5, 3) - 7.0 / 9.0).abs() < 1e-15);
        assert!(h.iter().flatten().all(|&v| v > 0.0 && v < 1.0));
    }
}
