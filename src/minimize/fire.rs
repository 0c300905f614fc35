//! FIRE, the fast inertial relaxation engine (Bitzek et al., PRL 97, 170201, 2006),
//! with its published parameters and an Euler-Cromer MD step.

use super::{
    Minimizer, Objective, Observer, Outcome, Point, Settings, checkpoint, finish_first_order,
    stiffness_bound,
};
use crate::error::Result;
use crate::numeric::dot;

/// FIRE with Bitzek et al.'s parameters; the time step is set from a Gershgorin
/// bound on the initial Hessian (dt_max = 1/sqrt(lambda_max), half the MD limit).
#[derive(Debug, Clone, Copy)]
pub struct Fire {
    /// Steps with P > 0 before dt may grow (N_min = 5).
    pub n_min: usize,
    /// dt growth factor (1.1).
    pub f_inc: f64,
    /// dt shrink factor on an uphill step (0.5).
    pub f_dec: f64,
    /// Initial mixing alpha (0.1).
    pub alpha_start: f64,
    /// alpha decay factor (0.99).
    pub f_alpha: f64,
    /// dt_max in units of 1/sqrt(lambda_max) (1).
    pub dt_max_factor: f64,
}

impl Default for Fire {
    fn default() -> Self {
        Fire {
            n_min: 5,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha_start: 0.1,
            f_alpha: 0.99,
            dt_max_factor: 1.0,
        }
    }
}

impl Minimizer for Fire {
    fn name(&self) -> &'static str {
        "fire"
    }

    fn minimize(
        &self,
        f: &dyn Objective,
        x0: Vec<f64>,
        s: &Settings,
        obs: &mut dyn Observer,
    ) -> Result<Outcome> {
        let n = f.dim();
        let dt_max = self.dt_max_factor / stiffness_bound(f, &x0).sqrt();
        let mut dt = 0.1 * dt_max;
        let mut alpha = self.alpha_start;
        let mut n_pos = 0usize;
        let mut x = x0;
        let mut v = vec![0.0; n];
        let mut g = vec![0.0; n];
        let mut e = f.gradient(&x, &mut g);
        for it in 0..=s.max_iter {
            if checkpoint(self.name(), f, s, obs, Point::at(it, &x, e, &g))? <= s.tol {
                return finish_first_order(self.name(), f, x, e, &g, it, s);
            }
            // F = -g; P = F.v
            let p: f64 = -dot(&v, &g);
            if p > 0.0 {
                let vn = v.iter().map(|a| a * a).sum::<f64>().sqrt();
                let fn_ = g.iter().map(|a| a * a).sum::<f64>().sqrt();
                let mix = alpha * vn / fn_;
                for k in 0..n {
                    v[k] = (1.0 - alpha) * v[k] - mix * g[k];
                }
                if n_pos > self.n_min {
                    dt = (dt * self.f_inc).min(dt_max);
                    alpha *= self.f_alpha;
                }
                n_pos += 1;
            } else {
                // uphill: freeze, shrink the step, reset the mixing and the counter
                v.fill(0.0);
                dt *= self.f_dec;
                alpha = self.alpha_start;
                n_pos = 0;
            }
            for k in 0..n {
                v[k] -= dt * g[k];
                x[k] += dt * v[k];
            }
            e = f.gradient(&x, &mut g);
        }
        unreachable!("the loop returns at it == max_iter")
    }
}
