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

    #[test]
    fn a_token_is_current_in_its_scope_only_and_scopes_nest() {
        let (outer, inner) = (Token::new(), Token::new());
        inner.cancel();
        outer.scope(|| {
            assert!(check().is_ok());
            assert!(matches!(inner.scope(check), Err(Error::Cancelled)));
            assert!(check().is_ok(), "the outer token is current again");
            assert!(current().is_some_and(|t| !t.is_cancelled()));
        });
        assert!(current().is_none());
        // handed on to another thread, the token stops its work there too
        let t = Token::new();
        t.cancel();
        let handed = Some(t.clone());
        let r = std::thread::spawn(move || scoped(&handed, check))
            .join()
            .unwrap();
        assert!(matches!(r, Err(Error::Cancelled)));
    }
}
