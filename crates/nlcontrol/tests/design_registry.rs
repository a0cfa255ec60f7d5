//! The design registry with a name registered twice in this test binary, and a design of its
//! own kind of result and options: duplicates name both registrants and leave the other
//! designs usable, unknown names list the known ones, plugin results round-trip through JSON.

use poincare_cas::Expr;
use poincare_nlcontrol::{
    Analysis, Design, DesignOptions, DesignResult, NlError, PluginResult, System, ZeroTest, apply_design,
    design_by_name, design_names, make_system, read_result, register_design,
};
use serde::{Deserialize, Serialize};

/// The gain `k` of `u = -k y` for a first-order system `x' = a x + u`, `y = x`, that places
/// the pole at `-pole`: `k = a + pole`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Placement {
    gain: Expr,
}

impl std::fmt::Display for Placement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "u = -({}) y", self.gain)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlacementOptions {
    pole: f64,
}

struct Place;

impl Design for Place {
    fn name(&self) -> &'static str {
        "place_first_order"
    }
    fn description(&self) -> &'static str {
        "pole placement for x' = a x + u"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, _: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let own: PlacementOptions = opts.own_options(self.name())?;
        let a = sys.f()[0].diff(sys.x()[0]);
        Ok(Analysis::Plugin(PluginResult::new(self.name(), Placement { gain: a + Expr::float(own.pole) })))
    }
    fn own_options(&self) -> &'static [&'static str] {
        &["pole"]
    }
    fn read_result(&self, value: serde_json::Value) -> Result<Box<dyn DesignResult>, serde_json::Error> {
        read_result::<Placement>(value)
    }
}

/// A design registered twice under one name.
struct Twice;

impl Design for Twice {
    fn name(&self) -> &'static str {
        "twice"
    }
    fn description(&self) -> &'static str {
        "registered twice"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        Ok(Analysis::VectorRelativeDegree(sys.vector_relative_degree(zt)))
    }
}

register_design!(Place);
register_design!(Twice);
register_design!(Twice);

fn first_order() -> System {
    let [x, u, a] = ["x", "u", "a"].map(Expr::symbol);
    make_system().states(&[x]).inputs(&[u]).constants(&[a]).full_f(&[a * x + u]).h(&[x]).build().unwrap()
}

fn with_pole(pole: f64) -> DesignOptions {
    let mut opts = DesignOptions::default();
    opts.own.insert("pole".into(), pole.into());
    opts
}

#[test]
fn a_duplicate_design_names_both_registrants_and_the_others_stay_usable() {
    let Err(NlError::DuplicateDesign { name, registrants }) = design_by_name("twice") else {
        panic!("expected a duplicate error")
    };
    assert_eq!(name, "twice");
    let [first, second] = *registrants;
    assert_eq!((first.module, second.module), ("design_registry", "design_registry"));
    assert!(first.line < second.line && first.file.ends_with("design_registry.rs"), "{first} {second}");
    let e = apply_design(&mut first_order(), "twice", &DesignOptions::default()).unwrap_err();
    assert!(e.to_string().contains(&format!("design_registry.rs:{}", second.line)), "{e}");
    // The built-in designs and the other plugin still run.
    assert!(apply_design(&mut first_order(), "io_linearize", &DesignOptions::default()).is_ok());
    assert!(apply_design(&mut first_order(), "place_first_order", &with_pole(2.0)).is_ok());
    assert!(design_names().contains(&"twice") && design_names().contains(&"singh"));
}

#[test]
fn an_unknown_design_lists_the_known_ones() {
    let Err(NlError::UnknownDesign { known, .. }) = design_by_name("nope") else { panic!() };
    let listed: Vec<&str> = known.split(", ").collect();
    assert_eq!(listed, design_names());
    assert!(listed.windows(2).all(|w| w[0] < w[1]), "{known}");
}

#[test]
fn a_plugin_result_of_its_own_kind_round_trips_and_downcasts() {
    let mut sys = first_order();
    let result = apply_design(&mut sys, "place_first_order", &with_pole(3.0)).unwrap();
    let Analysis::Plugin(p) = &result else { panic!("{result:?}") };
    let gain = p.downcast_ref::<Placement>().unwrap().gain;
    assert_eq!(gain.eval(&[(Expr::symbol("a"), 1.5)]).unwrap(), 4.5);
    assert_eq!(p.to_string(), format!("u = -({gain}) y"));
    let text = result.to_design_json("place_first_order").unwrap();
    let (method, back) = Analysis::from_design_json(&text).unwrap();
    assert_eq!((method.as_str(), &back), ("place_first_order", &result));
    assert_eq!(Analysis::from_json(&result.to_json().unwrap()).unwrap(), result);
    // A result of an unknown design does not read back.
    let stranger = text.replace("\"design\": \"place_first_order\"", "\"design\": \"gone\"");
    assert!(Analysis::from_design_json(&stranger).unwrap_err().to_string().contains("gone"));
}

#[test]
fn own_options_are_checked_by_name() {
    let e = apply_design(&mut first_order(), "place_first_order", &DesignOptions::default()).unwrap_err();
    assert!(e.to_string().contains("missing field `pole`"), "{e}");
    // An own option of the wrong type keeps the JSON reader's error as the source.
    let mut wrong = DesignOptions::default();
    wrong.own.insert("pole".into(), "fast".into());
    let e = apply_design(&mut first_order(), "place_first_order", &wrong).unwrap_err();
    let NlError::InvalidOwnOptions { method, value, source } = &e else { panic!("{e:?}") };
    assert_eq!((method.as_str(), value.as_str()), ("place_first_order", r#"{"pole":"fast"}"#));
    assert!(source.get().is_data(), "{source}");
    let chained =
        std::error::Error::source(&e).and_then(|s| s.downcast_ref::<poincare_nlcontrol::JsonError>());
    assert_eq!(chained, Some(source));
    assert_eq!(
        e.to_string(),
        format!("option `[design] of place_first_order`: cannot read `{value}`: {}", source.get())
    );
    let mut typo = with_pole(1.0);
    typo.own.insert("pol".into(), 1.0.into());
    let e = apply_design(&mut first_order(), "place_first_order", &typo).unwrap_err();
    let NlError::UnknownOption { option, method, known, .. } = &e else { panic!("{e}") };
    assert_eq!((option.as_str(), method.as_str()), ("pol", "place_first_order"));
    assert!(known.contains("`pole`") && known.contains("`poles`"), "{known}");
    // A built-in design refuses keys it does not read.
    let e = apply_design(&mut first_order(), "io_linearize", &with_pole(1.0)).unwrap_err();
    assert!(e.to_string().contains("unknown field `pole` in [design] for io_linearize"), "{e}");
}
