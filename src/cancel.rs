//! Cooperative cancellation of long computations (a relaxation, a branch, a
//! sweep, an inference): a caller that wants to stop a computation running on
//! another thread (Python's Ctrl-C) gives it a [`Token`] through [`Token::scope`]
//! and cancels the token; the computation stops at its next [`check`] with
//! [`Error::Cancelled`].
//!
//! The token is thread-local, so that concurrent computations of several threads
//! are cancelled one by one; the sweep hands its token on to its worker threads.
//! The CLI never cancels (a killed sweep resumes from its file).
//!
//! ```
//! use epiflex::cancel::{self, Token};
//! let t = Token::new();
//! assert!(t.scope(cancel::check).is_ok());
//! t.cancel();
//! assert!(t.scope(cancel::check).is_err());
//! assert!(cancel::check().is_ok()); // outside the scope: no token
//! ```

use crate::error::{Error, Result};
use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cancellation flag shared between the computation and its caller.
#[derive(Debug, Clone, Default)]
pub struct Token(Arc<AtomicBool>);

thread_local! {
    static CURRENT: RefCell<Option<Token>> = const { RefCell::new(None) };
}

impl Token {
    /// A token not cancelled.
    pub fn new() -> Self {
        Token::default()
    }

    /// Asks the computations under this token to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`Token::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Runs `f` on this thread with this token current (the previous one restored after).
    pub fn scope<R>(&self, f: impl FnOnce() -> R) -> R {
        let previous = CURRENT.with(|c| c.replace(Some(self.clone())));
        let r = f();
        CURRENT.with(|c| *c.borrow_mut() = previous);
        r
    }
}

/// The token current on this thread, if any (to hand on to worker threads).
pub fn current() -> Option<Token> {
    CURRENT.with(|c| c.borrow().clone())
}

/// Runs `f` under `token` where there is one, else as it is.
pub fn scoped<R>(token: &Option<Token>, f: impl FnOnce() -> R) -> R {
    match token {
        Some(t) => t.scope(f),
        None => f(),
    }
}

/// `Err(Error::Cancelled)` once the current token is cancelled.
pub fn check() -> Result<()> {
    if CURRENT.with(|c| c.borrow().as_ref().is_some_and(Token::is_cancelled)) {
        Err(Error::Cancelled)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Model, Params, Tissue};

    #[test]
    fn a_cancelled_token_stops_a_relaxation_and_a_sweep_and_leaves_others_alone() {
        let p = Params::new(20).with_strain(0.05);
        let model = Model::new(&p).unwrap();
        let start = Tissue::flat(&p).unwrap().with_harmonic(0.05, 1);
        let relax = || {
            crate::relax::relax(
                &model,
                &start,
                crate::minimize::Method::Gd,
                &Default::default(),
                &mut crate::minimize::Silent,
            )
        };
        let t = Token::new();
        t.cancel();
        assert!(matches!(t.scope(relax), Err(Error::Cancelled)));
        let k = Params {
            stroma_modulus: 0.01,
            ..Params::new(20)
        };
        assert!(matches!(
            t.scope(|| crate::stability::optimum(&k, None)),
            Err(Error::Cancelled)
        ));
        // a token on another thread, not cancelled, does not stop this one
        let other = Token::new();
        let n = other.scope(|| {
            let c = crate::sweep::Config::parse(
                "task = \"threshold\"\n[sweep]\ndelta = [0.0, 0.5, 1.0]\n",
                "t.toml",
            )
            .unwrap();
            crate::sweep::rows(&c, None, None).map(|(_, r)| r.len())
        });
        assert_eq!(n.unwrap(), 3);
        let c = crate::sweep::Config::parse(
            "task = \"threshold\"\n[sweep]\ndelta = [0.0, 0.5, 1.0]\n",
            "t.toml",
        )
        .unwrap();
        assert!(matches!(
            t.scope(|| crate::sweep::rows(&c, None, None)),
            Err(Error::Cancelled)
        ));
        assert!(current().is_none());
    }
}
