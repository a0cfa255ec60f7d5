//! Rigid placements and inertias in `f64`: URDF poses (`xyz`, `rpy` with
//! R = Rz(yaw)·Ry(pitch)·Rx(roll)), their composition, and the mass properties of links merged
//! through fixed joints.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// A rigid placement `x ↦ R x + d` of a child frame in its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pose {
    pub r: Matrix3<f64>,
    pub d: Vector3<f64>,
}

impl Pose {
    pub fn identity() -> Pose {
        Pose { r: Matrix3::identity(), d: Vector3::zeros() }
    }

    /// The pose of a URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose { r: rpy_matrix(rpy), d: Vector3::from(xyz) }
    }

    /// The inverse placement: the parent frame seen from this one.
    pub fn inverse(&self) -> Pose {
        let rt = self.r.transpose();
        Pose { r: rt, d: -(rt * self.d) }
    }

    /// `self · o`: `o` given in this frame, seen in the parent frame.
    pub fn compose(&self, o: &Pose) -> Pose {
        Pose { r: self.r * o.r, d: self.r * o.d + self.d }
    }
}

/// URDF's `rpy`: fixed-axis roll about x, then pitch about y, then yaw about z,
/// R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub(crate) fn rpy_matrix([roll, pitch, yaw]: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// Mass, centre of mass and inertia about the centre of mass, in one frame's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MassProperties {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    pub fn zero() -> MassProperties {
        MassProperties { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// The same body seen from the parent frame of `pose`: com `R c + d`, inertia `R I Rᵀ`.
    pub fn placed(&self, pose: &Pose) -> MassProperties {
        MassProperties {
            mass: self.mass,
            com: pose.r * self.com + pose.d,
            inertia: symmetric(&(pose.r * self.inertia * pose.r.transpose())),
        }
    }

    /// The rigid union of bodies given in one frame: total mass, common centre of mass, and
    /// the inertia about it by the parallel-axis theorem. Massless parts add only their
    /// inertia (and a massless union has its com at the origin).
    pub fn combine(parts: &[MassProperties]) -> MassProperties {
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        let com = if mass > 0.0 {
            parts.iter().fold(Vector3::zeros(), |acc, p| acc + p.com * p.mass) / mass
        } else {
            Vector3::zeros()
        };
        let inertia = parts.iter().fold(Matrix3::zeros(), |acc, p| {
            let r = p.com - com;
            acc + p.inertia + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * p.mass
        });
        MassProperties { mass, com, inertia: symmetric(&inertia) }
    }
}

/// `(A + Aᵀ)/2`, so that rounding leaves no asymmetry for the body builder to refuse (halved
/// before the sum, so that entries near the largest float do not overflow).
pub(crate) fn symmetric(a: &Matrix3<f64>) -> Matrix3<f64> {
    a * 0.5 + a.transpose() * 0.5
}

/// Entries above this are refused: the dynamics multiply them with squared lengths and
/// velocities, which would overflow.
const LARGEST_INERTIA: f64 = 1e150;

/// Checks an inertia (6 numbers `ixx ixy ixz iyy iyz izz`, in that order in messages) of a
/// body of mass `mass` whose centre of mass is at `com` from its frame: finite and not too
/// large, and positive semi-definite up to rounding, judged against the body's own scale (the
/// largest principal moment, or m·(|c|² + (1 mm)²) when that is larger), so that a zero inertia
/// with a rounding residue (1e-35) passes. The error is the reason, for the reader's message.
pub(crate) fn check_inertia(i: &Matrix3<f64>, mass: f64, com: &Vector3<f64>) -> Result<(), String> {
    let e = [i[(0, 0)], i[(0, 1)], i[(0, 2)], i[(1, 1)], i[(1, 2)], i[(2, 2)]];
    if e.iter().any(|x| !x.is_finite() || x.abs() > LARGEST_INERTIA) {
        return Err(format!(
            "the inertia {e:?} (ixx ixy ixz iyy iyz izz) overflows: entries must be finite and at most {LARGEST_INERTIA:e}"
        ));
    }
    let eig = SymmetricEigen::new(symmetric(i)).eigenvalues;
    let largest = eig.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let scale = largest.max(mass.abs() * (com.norm_squared() + 1e-6));
    if eig.iter().all(|&x| x >= -1e-9 * scale) {
        Ok(())
    } else {
        Err(format!("the inertia {e:?} (ixx ixy ixz iyy iyz izz) is not positive semi-definite"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_is_yaw_pitch_roll_about_fixed_axes() {
        // Roll by 90°: y goes to z.
        let r = rpy_matrix([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        assert!((r * Vector3::y() - Vector3::z()).norm() < 1e-15);
        // Yaw after pitch: R = Rz Ry.
        let (p, y) = (0.3, -0.7);
        let r = rpy_matrix([0.0, p, y]);
        let expect = rpy_matrix([0.0, 0.0, y]) * rpy_matrix([0.0, p, 0.0]);
        assert!((r - expect).norm() < 1e-15);
    }

    #[test]
    fn combining_two_point_masses_gives_the_parallel_axis_inertia() {
        let a = MassProperties { mass: 1.0, com: Vector3::new(1.0, 0.0, 0.0), inertia: Matrix3::zeros() };
        let b = MassProperties { mass: 1.0, com: Vector3::new(-1.0, 0.0, 0.0), inertia: Matrix3::zeros() };
        let c = MassProperties::combine(&[a, b]);
        assert_eq!(c.mass, 2.0);
        assert_eq!(c.com, Vector3::zeros());
        assert_eq!(c.inertia, Matrix3::from_diagonal(&Vector3::new(0.0, 2.0, 2.0)));
        let none = MassProperties::combine(&[MassProperties::zero(), MassProperties::zero()]);
        assert_eq!(none, MassProperties::zero());
    }

    #[test]
    fn indefinite_inertia_is_refused() {
        let c = Vector3::new(0.1, 0.0, 0.0);
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 0.0)), 1.0, &c).is_ok());
        let bad = check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, -2.0, 3.0)), 1.0, &c);
        assert!(bad.unwrap_err().contains("not positive semi-definite"));
    }

    #[test]
    fn a_rounding_residue_on_a_zero_inertia_passes_and_overflow_is_named() {
        // iCub's head: ixz = 2.4e-35, every other entry zero, mass 1.34 kg at 0.11 m.
        let mut i = Matrix3::zeros();
        i[(0, 2)] = 2.40741e-35;
        i[(2, 0)] = 2.40741e-35;
        assert!(check_inertia(&i, 1.33687, &Vector3::new(0.0185, -0.1108, 0.0)).is_ok());
        // A real indefinite inertia of the body's own size is still refused.
        i[(0, 2)] = 1e-3;
        i[(2, 0)] = 1e-3;
        assert!(check_inertia(&i, 1.33687, &Vector3::new(0.0185, -0.1108, 0.0)).is_err());
        let huge = Matrix3::from_diagonal(&Vector3::new(1e308, 1e308, 1e308));
        assert!(check_inertia(&huge, 1.0, &Vector3::zeros()).unwrap_err().contains("overflows"));
        assert!(symmetric(&huge).iter().all(|x| x.is_finite()));
    }
}
