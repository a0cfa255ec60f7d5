//! Writing trajectories: CSV, JSON, and line plots as PNG or SVG.
//!
//! Plots carry no text (no axis labels or legend): text rendering in `plotters` needs a
//! system font library or a bundled font, and the numbers are in the CSV. Each variable is
//! drawn in its own colour (the `plotters` 99-colour palette, in the order given), inside a
//! frame spanning the time range and the value range.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use crate::error::JitError;
use crate::trajectory::Trajectory;

impl Trajectory {
    /// The trajectory as CSV: a header `t,<names>` and one line per recorded time
    /// (shortest round-trip formatting of each `f64`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("t");
        for n in self.names() {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for k in 0..self.len() {
            let _ = write!(s, "{:?}", self.times()[k]);
            for v in self.state(k).unwrap_or(&[]) {
                let _ = write!(s, ",{v:?}");
            }
            s.push('\n');
        }
        s
    }

    /// The trajectory as JSON: `{"names": [...], "t": [...], "states": {name: [...]},
    /// "stats": {...}}` (non-finite values become `null`).
    pub fn to_json(&self) -> String {
        let states: serde_json::Map<String, serde_json::Value> = self
            .names()
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), serde_json::json!(self.column_at(i))))
            .collect();
        let v = serde_json::json!({
            "names": self.names(),
            "t": self.times(),
            "states": states,
            "stats": self.stats,
        });
        v.to_string()
    }

    /// Writes CSV (`.csv`) or JSON (`.json`), chosen by the extension of `path`.
    ///
    /// # Errors
    /// [`JitError::Output`] for another extension or an I/O failure.
    pub fn write(&self, path: &Path) -> Result<(), JitError> {
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => self.to_csv(),
            Some("json") => self.to_json(),
            _ => return Err(output_error(path, "unknown extension (use .csv or .json)")),
        };
        std::fs::write(path, text).map_err(|e| output_error(path, e))
    }

    /// Plots the named variables against time to `path` (`.png` or `.svg`), `width × height`
    /// pixels.
    ///
    /// # Errors
    /// [`JitError::NotDeclared`] for an unknown variable, [`JitError::Output`] for another
    /// extension, an empty trajectory or a drawing failure.
    pub fn plot(&self, vars: &[&str], path: &Path, size: (u32, u32)) -> Result<(), JitError> {
        let mut series = Vec::with_capacity(vars.len());
        for v in vars {
            let col =
                self.column(v).ok_or_else(|| JitError::NotDeclared { name: v.to_string(), role: "state" })?;
            series.push(col);
        }
        if self.is_empty() {
            return Err(output_error(path, "the trajectory is empty"));
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") => draw(BitMapBackend::new(path, size).into_drawing_area(), self.times(), &series),
            Some("svg") => draw(SVGBackend::new(path, size).into_drawing_area(), self.times(), &series),
            _ => {
                Err(JitError::Output { what: path.display().to_string(), message: "use .png or .svg".into() })
            }
        }
        .map_err(|m| output_error(path, m))
    }
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> JitError {
    JitError::Output { what: path.display().to_string(), message: e.to_string() }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    t: &[f64],
    series: &[Vec<f64>],
) -> Result<(), JitError>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| JitError::Output { what: "plot".into(), message: e.to_string() };
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (t0, t1) = (t[0], *t.last().unwrap_or(&t[0]));
    let finite = series.iter().flatten().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
        .map_err(|e| fail(&e))?;
    chart
        .plotting_area()
        .draw(&Rectangle::new([(t0, lo - pad), (t1, hi + pad)], BLACK.stroke_width(1)))
        .map_err(|e| fail(&e))?;
    if lo < 0.0 && hi > 0.0 {
        let axis = LineSeries::new([(t0, 0.0), (t1, 0.0)], RGBColor(200, 200, 200));
        chart.draw_series(axis).map_err(|e| fail(&e))?;
    }
    for (i, s) in series.iter().enumerate() {
        let pts = t.iter().zip(s).filter(|(_, v)| v.is_finite()).map(|(a, b)| (*a, *b));
        chart.draw_series(LineSeries::new(pts, Palette99::pick(i).stroke_width(2))).map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
