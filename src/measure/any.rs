//! The contours of a file, a strip's or a ring's: what `measure` reads before
//! it knows which.

use super::contours::{Contours, at, surfaces};
use super::ring::{ClosedContours, is_closed};
use crate::error::Result;
use std::path::Path;

/// The contours of a file: a strip's (open surfaces) or a ring's (each surface
/// closing on itself, its first point repeated at its end).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyContours {
    /// Open surfaces, graphs over x.
    Open(Contours),
    /// Closed surfaces around a lumen.
    Closed(ClosedContours),
}

impl AnyContours {
    /// Reads `surface,x,y` rows: closed contours where the basal surface's last
    /// point repeats its first, open ones otherwise.
    pub fn parse(text: &str, path: &Path) -> Result<AnyContours> {
        let (apical, basal) = surfaces(text, path)?;
        if is_closed(&basal) || is_closed(&apical) {
            return ClosedContours::new(apical, basal)
                .map(AnyContours::Closed)
                .map_err(|e| at(e, path));
        }
        Contours::new(apical, basal)
            .map(AnyContours::Open)
            .map_err(|e| at(e, path))
    }

    /// Reads and checks a contours file.
    pub fn from_file(path: &Path) -> Result<AnyContours> {
        let text = crate::files::read_to_string(path)?;
        AnyContours::parse(&text, path)
    }
}
