//! Discrete Fourier transforms of complex `f64` sequences, by rustfft, behind a
//! non-generic interface.
//!
//! rustfft's planner instantiates every one of its algorithms for the number
//! type at the place it is called: called in the library, that was a fifth of
//! the library's compiled code, built again for its unit tests. Called here, it
//! is compiled once, in parallel with the rest, and the library only calls
//! these functions. The transforms are rustfft's, unnormalised:
//! X_m = sum_j x_j e^{-2 pi i m j / N} forward, the conjugate sign inverse.
//!
//! ```
//! use epiflex_fft::{Complex64, Plan};
//! let mut x: Vec<Complex64> = (0..8).map(|j| Complex64::new((j as f64).cos(), 0.0)).collect();
//! let original = x.clone();
//! Plan::forward(8).process(&mut x);
//! Plan::inverse(8).process(&mut x);
//! for (a, b) in x.iter().zip(&original) {
//!     assert!((a / 8.0 - b).norm() < 1e-14);
//! }
//! ```

use std::sync::Arc;

/// A complex number of two `f64` (num-complex's, as rustfft takes it).
pub use rustfft::num_complex::Complex64;

/// A transform of one length and direction.
#[derive(Clone)]
pub struct Plan(Arc<dyn rustfft::Fft<f64>>);

impl Plan {
    /// The forward transform of length `n`.
    pub fn forward(n: usize) -> Plan {
        Plan(rustfft::FftPlanner::new().plan_fft_forward(n))
    }

    /// The inverse (unnormalised) transform of length `n`.
    pub fn inverse(n: usize) -> Plan {
        Plan(rustfft::FftPlanner::new().plan_fft_inverse(n))
    }

    /// Transforms `data` in place; its length must be the plan's.
    pub fn process(&self, data: &mut [Complex64]) {
        self.0.process(data)
    }

    /// The plan's length.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether the plan is of length zero.
    pub fn is_empty(&self) -> bool {
        self.0.len() == 0
    }
}

impl std::fmt::Debug for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Plan(len {})", self.0.len())
    }
}
