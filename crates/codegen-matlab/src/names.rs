//! MATLAB text: names come from [`poincare_codegen_c::NameMap`] (shared with the MEX gateway and
//! the file names of every target), strings and comments from here.

/// `s` inside a single-quoted MATLAB string: quotes doubled, line breaks (which would end the
/// string) as spaces.
pub(crate) fn quoted(s: &str) -> String {
    comment(s).replace('\'', "''")
}

/// `s` as text in a `%` comment: a line break would end the comment.
pub(crate) fn comment(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}
