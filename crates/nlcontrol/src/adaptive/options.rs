//! The parameters of the adaptive designs when they run as [`crate::Design`] plugins: poles,
//! adaptation gain, observer poles and backstepping gains, with the text form of poles used by
//! model files and the command line (`-1,-2;-3+2i,-3-2i`).
//!
//! None has a default: the paper's `AdaptiveTracking[sys, poles, adgain]` and
//! `ApproximateAdaptiveTracking[sys, poles, observerpoles, UpdateLawGain]` take them all as
//! required arguments, so a missing one is an [`NlError::MissingOption`] naming it.

use nalgebra::Complex;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::adaptive::tracking::Gain;
use crate::error::NlError;

/// Parameters of `adaptive_tracking`, `approximate_adaptive_tracking` and
/// `adaptive_backstepping` as design plugins (the field [`crate::DesignOptions::adaptive`]). Every field
/// defaults to empty, i.e. "not given".
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptiveOptions {
    /// Error-dynamics poles: one list per output with `r_i` poles each, or a single list of
    /// `Σ r_i` poles split over the outputs in order. Real parts must be negative; complex
    /// poles come in conjugate pairs. Serialized as lists of numbers, or strings such as
    /// `"-1+2i"`; read also from one flat list (a single group) or from the text form of
    /// [`parse_pole_lists`].
    #[serde(with = "pole_lists")]
    pub poles: Vec<Vec<Complex<f64>>>,
    /// Poles of the error observer of `approximate_adaptive_tracking`, arranged as `poles`.
    #[serde(with = "pole_lists")]
    pub observer_poles: Vec<Vec<Complex<f64>>>,
    /// Adaptation gain `Γ`: one value for every unknown, or one value per unknown (read from a
    /// single number too).
    #[serde(deserialize_with = "one_or_many")]
    pub gain: Vec<f64>,
    /// The gains `c_i > 0` of `adaptive_backstepping`, one per state.
    pub step_gains: Vec<f64>,
}

impl AdaptiveOptions {
    /// The poles, or [`NlError::MissingOption`] for `method`.
    ///
    /// # Errors
    /// [`NlError::MissingOption`] when no pole is given.
    pub fn poles_for(&self, method: &str) -> Result<&[Vec<Complex<f64>>], NlError> {
        if self.poles.iter().all(Vec::is_empty) {
            return Err(missing(method, "poles", "the error-dynamics poles, r_i per output (e.g. -1,-2)"));
        }
        Ok(&self.poles)
    }

    /// The observer poles, or [`NlError::MissingOption`] for `method`.
    ///
    /// # Errors
    /// [`NlError::MissingOption`] when no observer pole is given.
    pub fn observer_poles_for(&self, method: &str) -> Result<&[Vec<Complex<f64>>], NlError> {
        if self.observer_poles.iter().all(Vec::is_empty) {
            return Err(missing(
                method,
                "observer_poles",
                "the poles of the error observer, r_i per output (e.g. -5,-6)",
            ));
        }
        Ok(&self.observer_poles)
    }

    /// The adaptation gain, or [`NlError::MissingOption`] for `method`.
    ///
    /// # Errors
    /// [`NlError::MissingOption`] when no gain is given.
    pub fn gain_for(&self, method: &str) -> Result<Gain, NlError> {
        match self.gain.as_slice() {
            [] => Err(missing(method, "gain", "the adaptation gain, one value or one per unknown")),
            [g] => Ok(Gain::Scalar(*g)),
            v => Ok(Gain::Vector(v.to_vec())),
        }
    }

    /// The backstepping gains, or [`NlError::MissingOption`] for `method`.
    ///
    /// # Errors
    /// [`NlError::MissingOption`] when none is given.
    pub fn step_gains_for(&self, method: &str) -> Result<&[f64], NlError> {
        if self.step_gains.is_empty() {
            return Err(missing(method, "step_gains", "the positive gains c_i of the steps, one per state"));
        }
        Ok(&self.step_gains)
    }
}

fn missing(method: &str, option: &str, what: &str) -> NlError {
    NlError::MissingOption { method: method.into(), option: option.into(), what: what.into() }
}

/// Reads one pole: `-2`, `-1.5e3`, `-1+2i`, `-1-2.5i`, `3i`, `-i` (`j` may stand for `i`).
///
/// # Errors
/// [`NlError::InvalidOption`] for text that is not a number of that form.
///
/// # Example
/// ```
/// use nalgebra::Complex;
/// use poincare_nlcontrol::adaptive::parse_pole;
/// assert_eq!(parse_pole("-1+2i").unwrap(), Complex::new(-1.0, 2.0));
/// assert_eq!(parse_pole(" -3 ").unwrap(), Complex::new(-3.0, 0.0));
/// assert!(parse_pole("fast").is_err());
/// ```
pub fn parse_pole(text: &str) -> Result<Complex<f64>, NlError> {
    let bad = |reason: &str| NlError::InvalidOption {
        option: "pole".into(),
        value: text.trim().into(),
        reason: reason.into(),
    };
    let s = text.trim();
    let num = |t: &str| -> Result<f64, NlError> {
        let v: f64 = t.parse().map_err(|_| bad("not a number (write e.g. -2 or -1+2i)"))?;
        if v.is_finite() { Ok(v) } else { Err(bad("not finite")) }
    };
    let Some(body) = s.strip_suffix(['i', 'j']) else {
        return Ok(Complex::new(num(s)?, 0.0));
    };
    // The sign that starts the imaginary part: the last `+`/`-` that is not a leading sign or
    // the sign of an exponent.
    let bytes = body.as_bytes();
    let split = (1..bytes.len())
        .rev()
        .find(|&k| matches!(bytes[k], b'+' | b'-') && !matches!(bytes[k - 1], b'e' | b'E'));
    let (re, im) = match split {
        Some(k) => (num(&body[..k])?, &body[k..]),
        None => (0.0, body),
    };
    let im = match im {
        "" | "+" => 1.0,
        "-" => -1.0,
        t => num(t)?,
    };
    Ok(Complex::new(re, im))
}

/// Reads pole lists: poles separated by `,`, outputs by `;` (`-1,-2;-3,-4`).
///
/// # Errors
/// [`NlError::InvalidOption`] naming `option` and the pole that cannot be read.
///
/// # Example
/// ```
/// let p = poincare_nlcontrol::adaptive::parse_pole_lists("-1,-2; -3", "poles").unwrap();
/// assert_eq!(p.len(), 2);
/// assert_eq!(p[1][0].re, -3.0);
/// ```
pub fn parse_pole_lists(text: &str, option: &str) -> Result<Vec<Vec<Complex<f64>>>, NlError> {
    text.split(';')
        .map(|group| {
            group
                .split(',')
                .map(|p| {
                    parse_pole(p).map_err(|e| match e {
                        NlError::InvalidOption { value, reason, .. } => {
                            NlError::InvalidOption { option: option.into(), value, reason }
                        }
                        other => other,
                    })
                })
                .collect()
        })
        .collect()
}

/// Reads a list of numbers separated by `,` (gains).
///
/// # Errors
/// [`NlError::InvalidOption`] naming `option` and the entry that is not a finite number.
///
/// # Example
/// ```
/// assert_eq!(poincare_nlcontrol::adaptive::parse_numbers("1, 2.5e1", "gain").unwrap(), vec![1.0, 25.0]);
/// ```
pub fn parse_numbers(text: &str, option: &str) -> Result<Vec<f64>, NlError> {
    text.split(',')
        .map(|t| {
            let t = t.trim();
            t.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| NlError::InvalidOption {
                option: option.into(),
                value: t.into(),
                reason: "not a finite number".into(),
            })
        })
        .collect()
}

/// The adaptation gain: a number, a list of numbers or the text of `--gain` (`"1,10"`), read
/// as a list.
pub(crate) fn one_or_many<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        One(f64),
        Many(Vec<f64>),
        Text(String),
    }
    // Serde's own message for an untagged enum names none of its forms.
    let repr = Repr::deserialize(d).map_err(|_| {
        serde::de::Error::custom("expected a number, a list of numbers or their text (\"1,10\")")
    })?;
    match repr {
        Repr::One(x) => Ok(vec![x]),
        Repr::Many(v) => Ok(v),
        Repr::Text(t) => parse_numbers(&t, "gain").map_err(serde::de::Error::custom),
    }
}

/// A pole as written: a plain number when real, else text `a+bi`.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum PoleRepr {
    Real(f64),
    Text(String),
}

/// Pole lists as written: the text form of [`parse_pole_lists`], one flat list (a single
/// group) or one list per output.
#[derive(Deserialize)]
#[serde(untagged)]
enum PoleListsRepr {
    Text(String),
    Flat(Vec<PoleRepr>),
    Grouped(Vec<Vec<PoleRepr>>),
}

/// Serde of pole lists in the text form of [`parse_pole`].
pub(crate) mod pole_lists {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[Vec<Complex<f64>>], s: S) -> Result<S::Ok, S::Error> {
        let repr: Vec<Vec<PoleRepr>> = v
            .iter()
            .map(|row| {
                row.iter()
                    .map(|p| {
                        if p.im == 0.0 {
                            PoleRepr::Real(p.re)
                        } else {
                            PoleRepr::Text(format!("{}{:+}i", p.re, p.im))
                        }
                    })
                    .collect()
            })
            .collect();
        repr.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<Complex<f64>>>, D::Error> {
        let repr = match PoleListsRepr::deserialize(d)? {
            PoleListsRepr::Text(t) => return parse_pole_lists(&t, "poles").map_err(serde::de::Error::custom),
            PoleListsRepr::Flat(row) if row.is_empty() => Vec::new(),
            PoleListsRepr::Flat(row) => vec![row],
            PoleListsRepr::Grouped(rows) => rows,
        };
        repr.into_iter()
            .map(|row| {
                row.into_iter()
                    .map(|p| match p {
                        PoleRepr::Real(x) => Ok(Complex::new(x, 0.0)),
                        PoleRepr::Text(t) => parse_pole(&t).map_err(serde::de::Error::custom),
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_in_every_written_form() {
        let c = Complex::new;
        assert_eq!(parse_pole("-1-2.5i").unwrap(), c(-1.0, -2.5));
        assert_eq!(parse_pole("-1e3+1e-2j").unwrap(), c(-1000.0, 0.01));
        assert_eq!(parse_pole("-2e+1").unwrap(), c(-20.0, 0.0));
        assert_eq!(parse_pole("3i").unwrap(), c(0.0, 3.0));
        assert_eq!(parse_pole("-i").unwrap(), c(0.0, -1.0));
        assert_eq!(parse_pole("-4+i").unwrap(), c(-4.0, 1.0));
        assert!(parse_pole("").is_err());
        assert!(parse_pole("-1+xi").is_err());
        let err = parse_pole_lists("-1,oops", "observer_poles").unwrap_err().to_string();
        assert!(err.contains("observer_poles") && err.contains("oops"), "{err}");
    }

    #[test]
    fn options_round_trip_through_json() {
        let o = AdaptiveOptions {
            poles: vec![
                vec![Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)],
                vec![Complex::new(-3.0, 0.0)],
            ],
            gain: vec![10.0],
            ..AdaptiveOptions::default()
        };
        let text = serde_json::to_string(&o).unwrap();
        assert!(text.contains("\"-1+2i\"") && text.contains("-3.0"), "{text}");
        let back: AdaptiveOptions = serde_json::from_str(&text).unwrap();
        assert_eq!(back, o);
        let none: AdaptiveOptions = serde_json::from_str("{}").unwrap();
        assert!(
            matches!(none.poles_for("m"), Err(NlError::MissingOption { option, .. }) if option == "poles")
        );
        assert!(serde_json::from_str::<AdaptiveOptions>("{\"pole\": []}").is_err());
        // The shorter forms a system file may use.
        let short: AdaptiveOptions =
            serde_json::from_str(r#"{"poles": "-1+2i,-1-2i;-3", "observer_poles": [-4, "-5"], "gain": 10}"#)
                .unwrap();
        assert_eq!(short.poles, o.poles);
        assert_eq!(short.observer_poles, vec![vec![Complex::new(-4.0, 0.0), Complex::new(-5.0, 0.0)]]);
        assert_eq!(short.gain, vec![10.0]);
        let err = serde_json::from_str::<AdaptiveOptions>(r#"{"poles": "-1,fast"}"#).unwrap_err();
        assert!(err.to_string().contains("`fast`"), "{err}");
    }
}
