//! Errors of other libraries held behind an `Arc`, so that the error enums that carry them as
//! sources stay `Clone` and comparable.

use std::error::Error;
use std::fmt;
use std::sync::Arc;

/// An error held behind an `Arc`: cloning shares it, it prints and chains as the error it
/// holds (`Display` and [`Error::source`] are the inner error's), and two are equal when their
/// messages are. `Shared<serde_json::Error>` keeps the concrete type ([`Shared::get`]);
/// [`ExternalError`] holds any library's error.
///
/// # Example
/// ```
/// use poincare_model::Shared;
///
/// let e: Shared<serde_json::Error> = serde_json::from_str::<f64>("").unwrap_err().into();
/// assert!(e.get().is_eof(), "{e}");
/// assert_eq!(e.clone(), e);
/// ```
#[derive(Debug)]
pub struct Shared<E: ?Sized>(Arc<E>);

/// An error of a library underneath (the plot backend plotters, the implicit solvers of
/// diffsol), whatever its type.
///
/// # Example
/// ```
/// use poincare_model::ExternalError;
///
/// let e = ExternalError::new(std::fmt::Error);
/// assert_eq!(e.to_string(), std::fmt::Error.to_string());
/// assert!(e.get().downcast_ref::<std::fmt::Error>().is_some());
/// assert_eq!(e.clone(), e);
/// ```
pub type ExternalError = Shared<dyn Error + Send + Sync>;

impl<E: ?Sized> Shared<E> {
    /// The error itself.
    pub fn get(&self) -> &E {
        &self.0
    }
}

impl ExternalError {
    /// Wraps the library's error.
    pub fn new(e: impl Error + Send + Sync + 'static) -> ExternalError {
        Shared(Arc::new(e))
    }
}

impl<E: Error> From<E> for Shared<E> {
    fn from(e: E) -> Shared<E> {
        Shared(Arc::new(e))
    }
}

impl<E: ?Sized> Clone for Shared<E> {
    fn clone(&self) -> Shared<E> {
        Shared(Arc::clone(&self.0))
    }
}

impl<E: fmt::Display + ?Sized> fmt::Display for Shared<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<E: Error + ?Sized> Error for Shared<E> {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        self.0.source()
    }
}

impl<E: fmt::Display + ?Sized> PartialEq for Shared<E> {
    fn eq(&self, other: &Shared<E>) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}
