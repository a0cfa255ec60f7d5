//! Line plots of trajectories as PNG or SVG, with text.
//!
//! Text is drawn with DejaVu Sans, whose bytes are compiled into the crate
//! (`assets/DejaVuSans.ttf`, licence in `assets/LICENSE-DejaVu.txt`) and registered once as
//! plotters' `sans-serif` family, so plots never depend on fonts installed on the machine.
//! Each variable is drawn in its own colour (the `plotters` 99-colour palette, in the order
//! given) and named in the legend; the x axis is labelled `t`.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::register_font;

use crate::error::ModelError;
use crate::output::refused;
use crate::shared_error::ExternalError;
use crate::trajectory::Trajectory;

/// The bundled font (Bitstream Vera licence with public-domain DejaVu changes).
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the bundled font the first time a plot is drawn; the registry is global, so a
/// second registration would only repeat the work. Whether it loaded is all plotters tells.
fn font_loads() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS).is_ok())
}

impl Trajectory {
    /// Plots the named variables against time to `path` (`.png` or `.svg`), `width × height`
    /// pixels, with tick labels, the x label `t` and a legend naming the variables; the same
    /// as [`Trajectory::plot_with`] without title or y label.
    ///
    /// # Errors
    /// [`ModelError::NotDeclared`] for an unknown variable, [`ModelError::OutputRefused`] for
    /// another extension or an empty trajectory, [`ModelError::Plot`] (with the backend's
    /// error as its source) for a drawing or saving failure.
    pub fn plot(&self, vars: &[&str], path: &Path, size: (u32, u32)) -> Result<(), ModelError> {
        self.plot_with(vars, path, size, None, None)
    }

    /// Like [`Trajectory::plot`], with an optional `title` above the chart and an optional
    /// `y_label` on the value axis (a unit such as `"m"`).
    ///
    /// # Errors
    /// As [`Trajectory::plot`].
    pub fn plot_with(
        &self,
        vars: &[&str],
        path: &Path,
        size: (u32, u32),
        title: Option<&str>,
        y_label: Option<&str>,
    ) -> Result<(), ModelError> {
        let mut series = Vec::with_capacity(vars.len());
        for v in vars {
            let col = self
                .column(v)
                .ok_or_else(|| ModelError::NotDeclared { name: v.to_string(), role: "state" })?;
            series.push((*v, col));
        }
        if self.is_empty() {
            return Err(refused(path, "the trajectory is empty"));
        }
        if !font_loads() {
            return Err(refused(path, "the bundled font does not load"));
        }
        let text = Text { title, y_label };
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                draw(BitMapBackend::new(path, size).into_drawing_area(), self.times(), &series, text)
            }
            Some("svg") => draw(SVGBackend::new(path, size).into_drawing_area(), self.times(), &series, text),
            _ => return Err(refused(path, "use .png or .svg")),
        }
        .map_err(|e| ModelError::Plot { what: path.display().to_string(), source: e })
    }
}

/// The optional text of a plot.
#[derive(Clone, Copy)]
struct Text<'a> {
    title: Option<&'a str>,
    y_label: Option<&'a str>,
}

/// A tick label short enough for the axis: scientific notation for very small or very large
/// magnitudes (gap deviations are around 1e-4 m), otherwise at most four decimals. A value
/// below `1e-9 · span` (the axis length) is rounding noise of a zero tick and prints as `0`.
fn tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if a == 0.0 || a < 1e-9 * span {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    t: &[f64],
    series: &[(&str, Vec<f64>)],
    text: Text<'_>,
) -> Result<(), ExternalError>
where
    DB::ErrorType: 'static,
{
    let fail = |e: DrawingAreaErrorKind<DB::ErrorType>| ExternalError::new(e);
    root.fill(&WHITE).map_err(fail)?;
    let (t0, t1) = (t[0], *t.last().unwrap_or(&t[0]));
    let finite = series.iter().flat_map(|(_, s)| s).filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let mut builder = ChartBuilder::on(&root);
    builder.margin(12).x_label_area_size(45).y_label_area_size(if text.y_label.is_some() { 95 } else { 75 });
    if let Some(title) = text.title {
        builder.caption(title, ("sans-serif", 22));
    }
    let mut chart = builder.build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad)).map_err(fail)?;
    let (x_span, y_span) = (t1 - t0, hi - lo + 2.0 * pad);
    let (x_tick, y_tick) = (|v: &f64| tick(*v, x_span), |v: &f64| tick(*v, y_span));
    let mut mesh = chart.configure_mesh();
    mesh.x_desc("t")
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235));
    if let Some(y) = text.y_label {
        mesh.y_desc(y);
    }
    mesh.draw().map_err(fail)?;
    if lo < 0.0 && hi > 0.0 {
        let axis = LineSeries::new([(t0, 0.0), (t1, 0.0)], RGBColor(170, 170, 170));
        chart.draw_series(axis).map_err(fail)?;
    }
    for (i, (name, s)) in series.iter().enumerate() {
        let colour = Palette99::pick(i);
        let pts = t.iter().zip(s).filter(|(_, v)| v.is_finite()).map(|(a, b)| (*a, *b));
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(fail)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(fail)?;
    root.present().map_err(fail)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Trajectory {
        let mut tr = Trajectory::new(vec!["x1".into(), "theta_hat".into()]);
        for k in 0..200 {
            let t = k as f64 * 1e-4;
            tr.push(t, &[2e-4 * (300.0 * t).sin(), 1e4 * (1.0 - (-200.0 * t).exp())]);
        }
        tr
    }

    /// Pixels of the band `rows` that are nearly black: only text is drawn in black there.
    fn dark_pixels(buf: &[u8], width: usize, rows: std::ops::Range<usize>) -> usize {
        buf[rows.start * width * 3..rows.end * width * 3]
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c < 80))
            .count()
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.0, 1.0), "0");
        assert_eq!(tick(0.5, 1.0), "0.5");
        assert_eq!(tick(12.0, 1.0), "12");
        assert_eq!(tick(-2.5e-4, 1.0), "-2.50e-4");
        assert_eq!(tick(1.0e6, 1.0), "1.00e6");
        assert_eq!(tick(-1.11e-16, 0.2), "0");
    }

    #[test]
    fn png_and_svg_carry_title_labels_and_legend() {
        let tr = sample();
        let dir = std::env::temp_dir().join(format!("poincare-jit-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let title = Some("Gap deviations, p = 1e4");
        let (png, svg) = (dir.join("labels.png"), dir.join("labels.svg"));
        tr.plot_with(&["x1", "theta_hat"], &png, (640, 400), title, Some("m")).unwrap();
        tr.plot_with(&["x1", "theta_hat"], &svg, (640, 400), title, Some("m")).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        // plotters writes each text element's content on a line of its own.
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        for needle in ["x1", "theta_hat", "Gap deviations, p = 1e4", "t", "m", "0.01"] {
            assert!(lines.contains(&needle), "{needle} missing from the SVG");
        }
        assert!(text.matches("<text").count() >= 10, "tick labels missing");
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 10_000, "PNG of {} bytes", bytes.len());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bitmap_text_is_rasterised() {
        let tr = sample();
        assert!(font_loads());
        let (w, h) = (480usize, 300usize);
        let series = [("x1", tr.column("x1").unwrap())];
        let render = |title| {
            let mut buf = vec![0u8; w * h * 3];
            let root = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
            draw(root, tr.times(), &series, Text { title, y_label: None }).unwrap();
            buf
        };
        // The caption band (above the chart) holds nothing but the title.
        let titled = render(Some("Parameter estimate"));
        let plain = render(None);
        assert!(dark_pixels(&titled, w, 0..34) > 50);
        assert_eq!(dark_pixels(&plain, w, 0..12), 0);
        // Below the frame and its tick marks: the tick labels, then the x label "t".
        assert!(dark_pixels(&plain, w, h - 50..h - 12) > 100);
        assert!(dark_pixels(&plain, w, h - 30..h - 12) > 5);
    }
}
