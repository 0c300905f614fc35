//! Files read and written with the library's errors ([`Error::Read`],
//! [`Error::Write`]): outputs are written atomically (a temporary file in the
//! same folder, then a rename), so a reader never sees a half-written file and
//! an interrupted run loses no finished one.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The text of the file at `path`.
///
/// ```
/// let e = epiflex::files::read_to_string("no/such/file".as_ref()).unwrap_err();
/// assert!(e.to_string().starts_with("cannot read no/such/file: "));
/// ```
pub fn read_to_string(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|cause| Error::read(path, cause))
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a
/// rename (its folder made where missing).
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("a/b.txt");
/// epiflex::files::write_atomic(&path, b"done").unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"done");
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |cause| Error::write(path, cause);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}
