//! The system's I/O error as the source of errors that are `Clone` and `PartialEq`.

use std::sync::Arc;

use thiserror::Error;

/// An I/O error that can be cloned and compared, so that it can be the source of a
/// [`crate::ModelError`] (and of the errors of crates above it, such as
/// `poincare_multibody::MultibodyError`). It prints and chains as
/// the error it holds; two are equal when they have the same kind and message.
///
/// # Example
/// ```
/// use poincare_model::IoError;
///
/// let e = IoError::from(std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"));
/// assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
/// assert_eq!(e.to_string(), "no such file");
/// assert_eq!(e.clone(), e);
/// ```
#[derive(Debug, Clone, Error)]
#[error(transparent)]
pub struct IoError(Arc<std::io::Error>);

impl IoError {
    /// The kind of the error.
    pub fn kind(&self) -> std::io::ErrorKind {
        self.0.kind()
    }

    /// The error itself.
    pub fn get(&self) -> &std::io::Error {
        &self.0
    }
}

impl From<std::io::Error> for IoError {
    fn from(e: std::io::Error) -> IoError {
        IoError(Arc::new(e))
    }
}

impl PartialEq for IoError {
    fn eq(&self, other: &IoError) -> bool {
        self.kind() == other.kind() && self.0.to_string() == other.0.to_string()
    }
}
