//! Wall-clock medians and their formatting.

use std::time::Instant;

/// Median wall time in seconds of `reps` runs of `f` (at least one).
pub fn median_secs(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    median(&mut times)
}

/// The median (mean of the middle two for an even count); NaN for an empty list.
pub fn median(xs: &mut [f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 { xs[n / 2] } else { (xs[n / 2 - 1] + xs[n / 2]) / 2.0 }
}

/// `/proc/loadavg`'s three averages (1, 5, 15 min), or why not: wall times on a loaded machine
/// are longer, so the benchmarks print them below their tables.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or("unknown (no /proc/loadavg)".into(), |s| {
        s.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    })
}

/// The machine line printed below a benchmark's tables: cores, and the load average taken
/// before the run (`load_before`, from [`load_average`]) and now.
pub fn machine_line(load_before: &str) -> String {
    let cores = std::thread::available_parallelism().map_or(0, usize::from);
    format!(
        "Machine: {cores} cores; load average (1, 5, 15 min) {load_before} before, {} after the run.",
        load_average()
    )
}

/// A duration in seconds with a unit chosen for 3–4 significant digits.
pub fn fmt_secs(s: f64) -> String {
    if !s.is_finite() {
        return "-".into();
    }
    let (v, unit) = if s >= 1.0 {
        (s, "s")
    } else if s >= 1e-3 {
        (s * 1e3, "ms")
    } else if s >= 1e-6 {
        (s * 1e6, "µs")
    } else {
        (s * 1e9, "ns")
    };
    if v >= 100.0 { format!("{v:.0} {unit}") } else { format!("{v:.3} {unit}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_format() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
        assert_eq!(fmt_secs(0.0123), "12.300 ms");
        assert_eq!(fmt_secs(2.5e-7), "250 ns");
        assert_eq!(fmt_secs(1.5), "1.500 s");
    }
}
