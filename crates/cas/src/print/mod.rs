//! Printers: plain syntax (the parser's), C99, MATLAB/Octave and LaTeX.

mod c;
mod latex;
mod matlab;
mod plain;

pub use c::{C_PRELUDE, to_c};
pub use latex::to_latex;
pub use matlab::to_matlab;
pub use plain::to_plain;
