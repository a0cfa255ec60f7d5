//! Parsing arbitrary UTF-8 never panics, and whatever parses prints to text that parses back
//! to the same expression.
//!
//! Run with `cargo +nightly fuzz run parse` from `crates/cas`.

#![no_main]

use libfuzzer_sys::fuzz_target;
use poincare_cas::{ParseOptions, parse_with};

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    for allow in [false, true] {
        let opts = ParseOptions { allow_undefined_functions: allow };
        if let Ok(e) = parse_with(src, &opts) {
            let printed = e.to_string();
            let again = parse_with(&printed, &ParseOptions { allow_undefined_functions: true });
            // NaN payloads are not kept by the text form; everything else round-trips.
            if !printed.contains("nan") {
                assert_eq!(again, Ok(e), "{src:?} printed as {printed:?}");
            }
        }
    }
});
