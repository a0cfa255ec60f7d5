//! Printers: plain syntax (the parser's), C99, MATLAB/Octave and LaTeX.

mod plain;

pub use plain::to_plain;
