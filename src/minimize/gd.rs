//! Plain overdamped gradient descent, dx/dt = F (paper, Materials and Methods),
//! kept as the reference: a fixed step dt = 1/lambda_max from a Gershgorin bound.

use super::{
    Minimizer, Objective, Observer, Outcome, Point, Settings, checkpoint, finish_first_order,
    stiffness_bound,
};
use crate::error::Result;

/// Overdamped gradient descent with a fixed, stable step.
#[derive(Debug, Clone, Copy)]
pub struct GradientDescent {
    /// Step in units of 1/lambda_max (stable below 2).
    pub dt_factor: f64,
}

impl Default for GradientDescent {
    fn default() -> Self {
        GradientDescent { dt_factor: 1.0 }
    }
}

impl Minimizer for GradientDescent {
    fn name(&self) -> &'static str {
        "gd"
    }

    fn minimize(
        &self,
        f: &dyn Objective,
        x0: Vec<f64>,
        s: &Settings,
        obs: &mut dyn Observer,
    ) -> Result<Outcome> {
        let dt = self.dt_factor / stiffness_bound(f, &x0);
        let mut x = x0;
        let mut g = vec![0.0; f.dim()];
        let mut e = f.gradient(&x, &mut g);
        for it in 0..=s.max_iter {
            if checkpoint(self.name(), f, s, obs, Point::at(it, &x, e, &g))? <= s.tol {
                return finish_first_order(self.name(), f, x, e, &g, it, s);
            }
            for (xk, gk) in x.iter_mut().zip(&g) {
                *xk -= dt * gk;
            }
            e = f.gradient(&x, &mut g);
        }
        unreachable!("the loop returns at it == max_iter")
    }
}
