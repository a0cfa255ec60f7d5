//! MJCF numbers and frames: vectors of numbers, the `<compiler>` settings that change what
//! they mean (`angle`, `eulerseq`), and the orientation of a body, joint or geom frame from
//! whichever of `quat`, `axisangle`, `euler`, `xyaxes` or `zaxis` it gives.

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};

use super::xml::El;
use crate::error::MultibodyError;

/// The `<compiler>` settings the reader honours.
#[derive(Clone, Debug)]
pub(super) struct Compiler {
    /// Angles in degrees (MuJoCo's default) or radians.
    pub degrees: bool,
    /// The Euler sequence: three of `xyzXYZ`, lower case for axes that move with the frame.
    pub eulerseq: [char; 3],
    /// `inertiafromgeom`: `true`, `false` or `auto` (the default: from geoms where a body has
    /// no `<inertial>`).
    pub inertia_from_geom: InertiaFromGeom,
    /// `autolimits` (joint limits from `range` alone); only recorded.
    pub autolimits: bool,
    /// `settotalmass`: the bodies' masses and inertias are scaled to this total.
    pub total_mass: Option<f64>,
    /// `inertiagrouprange`: the geom groups whose geoms give mass.
    pub inertia_groups: [i64; 2],
}

/// `inertiafromgeom`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum InertiaFromGeom {
    /// Always from the geoms (an `<inertial>` is ignored).
    Always,
    /// Never (a body without `<inertial>` has no mass).
    Never,
    /// From the geoms where there is no `<inertial>`.
    Auto,
}

impl Default for Compiler {
    fn default() -> Compiler {
        Compiler {
            degrees: true,
            eulerseq: ['x', 'y', 'z'],
            inertia_from_geom: InertiaFromGeom::Auto,
            autolimits: true,
            total_mass: None,
            inertia_groups: [0, 5],
        }
    }
}

/// The numbers of an attribute, with its element for errors.
pub(super) fn numbers(el: &El, name: &str, text: &str) -> Result<Vec<f64>, MultibodyError> {
    text.split_whitespace()
        .map(|w| {
            w.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| el.err(format!("`{name}`: `{w}` is not a finite number")))
        })
        .collect()
}

/// Exactly `N` numbers.
pub(super) fn fixed<const N: usize>(el: &El, name: &str, text: &str) -> Result<[f64; N], MultibodyError> {
    let v = numbers(el, name, text)?;
    <[f64; N]>::try_from(v.as_slice())
        .map_err(|_| el.err(format!("`{name}` needs {N} numbers, it has {}", v.len())))
}

impl Compiler {
    /// The `<compiler>` elements of the model (later ones win).
    ///
    /// # Errors
    /// Values that are not what MuJoCo accepts, and `coordinate="global"` (positions in the
    /// world frame, which MuJoCo 2.x removed).
    pub fn of(root: &El) -> Result<Compiler, MultibodyError> {
        let mut c = Compiler::default();
        for el in root.all("compiler") {
            if let Some(a) = el.own("angle") {
                c.degrees = match a {
                    "degree" => true,
                    "radian" => false,
                    other => return Err(el.err(format!("`angle` is `degree` or `radian`, not `{other}`"))),
                };
            }
            if let Some(seq) = el.own("eulerseq") {
                let chars: Vec<char> = seq.chars().collect();
                if chars.len() != 3 || !chars.iter().all(|c| "xyzXYZ".contains(*c)) {
                    return Err(el.err(format!("`eulerseq` is three of xyzXYZ, not `{seq}`")));
                }
                c.eulerseq = [chars[0], chars[1], chars[2]];
            }
            if let Some(v) = el.own("inertiafromgeom") {
                c.inertia_from_geom = match v {
                    "true" => InertiaFromGeom::Always,
                    "false" => InertiaFromGeom::Never,
                    "auto" => InertiaFromGeom::Auto,
                    other => {
                        return Err(
                            el.err(format!("`inertiafromgeom` is true, false or auto, not `{other}`"))
                        );
                    }
                };
            }
            if let Some(v) = el.own("autolimits") {
                c.autolimits = v == "true";
            }
            if let Some(v) = el.own("settotalmass") {
                let m = fixed::<1>(el, "settotalmass", v)?[0];
                c.total_mass = (m > 0.0).then_some(m);
            }
            if let Some(v) = el.own("inertiagrouprange") {
                let [lo, hi] = fixed::<2>(el, "inertiagrouprange", v)?;
                c.inertia_groups = [lo as i64, hi as i64];
            }
            for changes in ["boundmass", "boundinertia"] {
                if el.own(changes).is_some_and(|v| v.trim().parse::<f64>().is_ok_and(|x| x != 0.0)) {
                    return Err(
                        el.err(format!("`{changes}` is not imported (it changes the bodies' masses)"))
                    );
                }
            }
            if el.own("balanceinertia") == Some("true") {
                return Err(el.err("`balanceinertia` is not imported (it changes the bodies' inertias)"));
            }
            if el.own("coordinate").is_some_and(|v| v != "local") {
                return Err(el.err(
                    "`coordinate=\"global\"` is not supported: frames must be local (loading and saving the file in \
                     MuJoCo 2.3.3 or older converts it)"
                ));
            }
        }
        Ok(c)
    }

    /// An angle of the file in radians.
    pub fn angle(&self, a: f64) -> f64 {
        if self.degrees { a.to_radians() } else { a }
    }

    /// The orientation an element gives (its own attributes, or those `attr` looks up):
    /// identity when none, an error when it gives more than one.
    pub fn orientation(
        &self,
        el: &El,
        attr: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Matrix3<f64>, MultibodyError> {
        let given: Vec<&str> = ["quat", "axisangle", "euler", "xyaxes", "zaxis"]
            .into_iter()
            .filter(|a| attr(a).is_some())
            .collect();
        if given.len() > 1 {
            return Err(el.err(format!("orientation given twice ({})", given.join(", "))));
        }
        let Some(&which) = given.first() else { return Ok(Matrix3::identity()) };
        let text = attr(which).unwrap_or_default();
        let r = match which {
            "quat" => {
                let [w, x, y, z] = fixed::<4>(el, which, &text)?;
                let q = nalgebra::Quaternion::new(w, x, y, z);
                if q.norm() == 0.0 {
                    return Err(el.err("`quat` is zero"));
                }
                UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner()
            }
            "axisangle" => {
                let [x, y, z, a] = fixed::<4>(el, which, &text)?;
                let axis = Unit::try_new(Vector3::new(x, y, z), 0.0)
                    .ok_or_else(|| el.err("`axisangle` has a zero axis"))?;
                Rotation3::from_axis_angle(&axis, self.angle(a)).into_inner()
            }
            "euler" => {
                let angles = fixed::<3>(el, which, &text)?;
                let mut r = Matrix3::identity();
                for (c, a) in self.eulerseq.iter().zip(angles) {
                    let axis = match c.to_ascii_lowercase() {
                        'x' => Vector3::x_axis(),
                        'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let step = Rotation3::from_axis_angle(&axis, self.angle(a)).into_inner();
                    // Moving axes compose on the right, fixed ones on the left.
                    r = if c.is_ascii_lowercase() { r * step } else { step * r };
                }
                r
            }
            "xyaxes" => {
                let v = fixed::<6>(el, which, &text)?;
                let x = Vector3::new(v[0], v[1], v[2]);
                let y = Vector3::new(v[3], v[4], v[5]);
                let xn = x.try_normalize(0.0).ok_or_else(|| el.err("`xyaxes` has a zero x axis"))?;
                let yn = (y - xn * xn.dot(&y))
                    .try_normalize(1e-12)
                    .ok_or_else(|| el.err("`xyaxes`: y is along x"))?;
                Matrix3::from_columns(&[xn, yn, xn.cross(&yn)])
            }
            _ => {
                let z = Vector3::from(fixed::<3>(el, which, &text)?);
                let z = z.try_normalize(0.0).ok_or_else(|| el.err("`zaxis` is zero"))?;
                Rotation3::rotation_between(&Vector3::z(), &z)
                    .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
                    .into_inner()
            }
        };
        Ok(r)
    }
}
