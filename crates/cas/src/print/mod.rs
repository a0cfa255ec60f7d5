//! Printers: plain syntax (the parser's), C99, MATLAB/Octave and LaTeX.

mod c;
mod latex;
mod matlab;
mod plain;

pub use plain::to_plain;
// printers-exports
