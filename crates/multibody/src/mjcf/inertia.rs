//! Mass properties of a body from its geoms, as MuJoCo computes them where a body has no
//! `<inertial>` (`inertiafromgeom`): every solid primitive of the `inertiagrouprange` (0–5 by default) with a mass above
//! 1e-14 (`density` × volume, density 1000 by default, or its `mass`), about its own centre
//! and in its own frame, combined by the parallel-axis theorem. The capsule is MuJoCo's solid
//! capsule: a cylinder and two hemispheres, each hemisphere's inertia about the capsule's
//! centre. `fromto` (which overrides `pos` and the orientation, as in MuJoCo) places a capsule, cylinder, box or ellipsoid at the midpoint with its z
//! axis along `from − to` and half-length `|to − from| / 2`.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::frames::{Compiler, fixed, numbers};
use super::xml::El;
use crate::error::MultibodyError;
use crate::urdf::spatial::{MassProperties, check_inertia, symmetric};

/// What a geom contributes.
pub(super) enum GeomMass {
    /// Mass properties in the body frame.
    Solid(MassProperties),
    /// Nothing: a plane, a geom of another group, a massless geom.
    Nothing,
}

/// The mass properties of geom `el` in the body frame; `attr` looks its attributes up
/// (its own, then its class's).
///
/// # Errors
/// A geom type whose inertia is not computed (a mesh or a height field that counts: give the
/// body an `<inertial>`), and malformed sizes or frames.
pub(super) fn geom_mass(
    el: &El,
    attr: &dyn Fn(&str) -> Option<String>,
    compiler: &Compiler,
) -> Result<GeomMass, MultibodyError> {
    let group: i64 = match attr("group") {
        Some(g) => g.trim().parse().map_err(|_| el.err(format!("`group` is not an integer: `{g}`")))?,
        None => 0,
    };
    let kind = attr("type").unwrap_or_else(|| "sphere".to_string());
    if !(compiler.inertia_groups[0]..=compiler.inertia_groups[1]).contains(&group) || kind == "plane" {
        return Ok(GeomMass::Nothing);
    }
    if attr("shellinertia").as_deref() == Some("true") {
        return Err(el.err("`shellinertia` is not imported (give the body an <inertial>)"));
    }
    let size = match attr("size") {
        Some(s) => numbers(el, "size", &s)?,
        None => Vec::new(),
    };
    let fromto = match attr("fromto") {
        Some(s) => Some(fixed::<6>(el, "fromto", &s)?),
        None => None,
    };
    let get = |i: usize| {
        size.get(i).copied().ok_or_else(|| el.err(format!("a {kind} needs {} size numbers", i + 1)))
    };
    // Half sizes in the geom frame, and the frame.
    let mut pos = Vector3::zeros();
    let rot;
    let half;
    match &fromto {
        Some(ft) => {
            if !matches!(kind.as_str(), "capsule" | "cylinder" | "box" | "ellipsoid") {
                return Err(el.err(format!("`fromto` does not apply to a {kind}")));
            }
            let (from, to) = (Vector3::new(ft[0], ft[1], ft[2]), Vector3::new(ft[3], ft[4], ft[5]));
            let d = from - to;
            let len = d.norm();
            if len == 0.0 {
                return Err(el.err("`fromto` of zero length"));
            }
            pos = (from + to) / 2.0;
            rot = Rotation3::rotation_between(&Vector3::z(), &d)
                .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
                .into_inner();
            let r = get(0)?;
            half = [r, r, len / 2.0];
        }
        None => {
            if let Some(p) = attr("pos") {
                pos = Vector3::from(fixed::<3>(el, "pos", &p)?);
            }
            rot = compiler.orientation(el, attr)?;
            half = match kind.as_str() {
                "sphere" => [get(0)?; 3],
                "capsule" | "cylinder" => [get(0)?, get(0)?, get(1)?],
                "box" | "ellipsoid" => [get(0)?, get(1)?, get(2)?],
                _ => [0.0; 3],
            };
        }
    }
    let volume = match kind.as_str() {
        "sphere" => 4.0 / 3.0 * std::f64::consts::PI * half[0].powi(3),
        "capsule" => {
            let (r, h) = (half[0], 2.0 * half[2]);
            std::f64::consts::PI * r * r * h + 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
        }
        "cylinder" => std::f64::consts::PI * half[0] * half[0] * 2.0 * half[2],
        "box" => 8.0 * half[0] * half[1] * half[2],
        "ellipsoid" => 4.0 / 3.0 * std::f64::consts::PI * half[0] * half[1] * half[2],
        other => {
            return Err(el.err(format!(
                "the inertia of a `{other}` geom is not computed: give the body an <inertial> (or the geom a \
                 group outside `inertiagrouprange`)"
            )));
        }
    };
    let scalar = |name: &str, default: f64| -> Result<f64, MultibodyError> {
        match attr(name) {
            Some(v) => Ok(fixed::<1>(el, name, &v)?[0]),
            None => Ok(default),
        }
    };
    let m = match attr("mass") {
        Some(v) => fixed::<1>(el, "mass", &v)?[0],
        None => scalar("density", 1000.0)? * volume,
    };
    if m < 0.0 {
        return Err(el.err(format!("negative mass {m}")));
    }
    if m <= 1e-14 {
        return Ok(GeomMass::Nothing);
    }
    let [a, b, c] = half;
    let diag = match kind.as_str() {
        "sphere" => [2.0 / 5.0 * m * a * a; 3],
        "capsule" => {
            let (r, h) = (a, 2.0 * c);
            let ms = m * 4.0 * r / (4.0 * r + 3.0 * h);
            let mc = m - ms;
            let side = mc * (3.0 * r * r + h * h) / 12.0
                + 2.0 / 5.0 * ms * r * r
                + ms * h * (3.0 * r + 2.0 * h) / 8.0;
            [side, side, mc * r * r / 2.0 + 2.0 / 5.0 * ms * r * r]
        }
        "cylinder" => {
            let (r, h) = (a, 2.0 * c);
            let side = m * (3.0 * r * r + h * h) / 12.0;
            [side, side, m * r * r / 2.0]
        }
        "box" => [m * (b * b + c * c) / 3.0, m * (a * a + c * c) / 3.0, m * (a * a + b * b) / 3.0],
        _ => [m * (b * b + c * c) / 5.0, m * (a * a + c * c) / 5.0, m * (a * a + b * b) / 5.0],
    };
    let inertia = rot * Matrix3::from_diagonal(&Vector3::from(diag)) * rot.transpose();
    Ok(GeomMass::Solid(MassProperties { mass: m, com: pos, inertia: (inertia + inertia.transpose()) * 0.5 }))
}

/// The mass properties of an `<inertial>` element in the body frame.
pub(super) fn inertial(el: &El, compiler: &Compiler) -> Result<MassProperties, MultibodyError> {
    let own = |n: &str| el.own(n).map(str::to_string);
    let mass =
        fixed::<1>(el, "mass", &own("mass").ok_or_else(|| el.err("an <inertial> needs a `mass`"))?)?[0];
    let pos = Vector3::from(fixed::<3>(
        el,
        "pos",
        &own("pos").ok_or_else(|| el.err("an <inertial> needs a `pos`"))?,
    )?);
    let inertia = match (own("diaginertia"), own("fullinertia")) {
        (Some(d), None) => {
            let rot = compiler.orientation(el, &own)?;
            rot * Matrix3::from_diagonal(&Vector3::from(fixed::<3>(el, "diaginertia", &d)?)) * rot.transpose()
        }
        (None, Some(f)) => {
            if ["quat", "axisangle", "euler", "xyaxes", "zaxis"].iter().any(|a| el.own(a).is_some()) {
                return Err(el.err("`fullinertia` cannot be combined with an orientation"));
            }
            let [ixx, iyy, izz, ixy, ixz, iyz] = fixed::<6>(el, "fullinertia", &f)?;
            Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
        }
        _ => return Err(el.err("an <inertial> needs exactly one of `diaginertia` and `fullinertia`")),
    };
    if mass < 0.0 {
        return Err(el.err(format!("negative mass {mass}")));
    }
    check_inertia(&inertia, mass, &pos).map_err(|why| el.err(why))?;
    Ok(MassProperties { mass, com: pos, inertia: symmetric(&inertia) })
}
