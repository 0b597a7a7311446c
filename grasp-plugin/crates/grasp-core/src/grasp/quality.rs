//! Grasp-quality from contact wrenches: force closure and a Ferrari–Canny style ε-quality.
//!
//! Each contact contributes the wrenches `[f; (c − com) × f / ρ]` of a friction cone discretised
//! into `edges` unit forces (Coulomb friction `μ`), plus two torsional wrenches `[0; ±γ n]` of a
//! soft finger (torsional friction `γ`, in metres: the torque per unit normal force). Without the
//! torsional part no two-contact grasp is in force closure (nothing resists spinning about the
//! line through the contacts), and every parallel-jaw grasp would score zero. `ρ` is a
//! characteristic length of the object so that torques and forces are commensurate.
//!
//! ε is the radius of the largest ball about the origin inside the convex hull of all the
//! wrenches: the smallest support value `max_i ⟨w_i, u⟩` over unit directions `u`. It is
//! estimated by minimising over a fixed set of directions (the 12 signed axes plus quasi-random
//! ones), which gives an upper bound that tightens as directions are added; ε ≤ 0 means no force
//! closure and is reported as 0.

use nalgebra::{Point3, Vector3, Vector6};

/// One point contact: position and the outward surface normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point (object frame or world, consistently with `com`).
    pub point: Point3<f64>,
    /// Outward unit surface normal at the contact.
    pub normal: Vector3<f64>,
}

/// Parameters of the contact model and of the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityModel {
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Torsional friction γ (m): torque about the normal per unit normal force.
    pub torsional_friction: f64,
    /// Edges of the discretised friction cone.
    pub cone_edges: usize,
    /// Number of search directions on the unit sphere of wrench space.
    pub directions: usize,
}

impl Default for QualityModel {
    /// μ = 0.5 (the data pipeline's default), γ = 5 mm (a finger pad of about 1 cm radius at
    /// μ = 0.5), 8 cone edges, 2,000 directions.
    fn default() -> Self {
        QualityModel {
            friction: 0.5,
            torsional_friction: 0.005,
            cone_edges: 8,
            directions: 2000,
        }
    }
}

/// Every wrench a set of contacts can apply with unit normal force, torques divided by `rho`.
pub fn contact_wrenches(
    contacts: &[Contact],
    com: &Point3<f64>,
    rho: f64,
    model: &QualityModel,
) -> Vec<Vector6<f64>> {
    let mut out = Vec::with_capacity(contacts.len() * (model.cone_edges + 2));
    for c in contacts {
        let inward = -c.normal.normalize();
        let (t1, t2) = tangent_basis(&inward);
        let lever = c.point - com;
        for k in 0..model.cone_edges {
            let phi = 2.0 * std::f64::consts::PI * k as f64 / model.cone_edges as f64;
            let f = inward + model.friction * (phi.cos() * t1 + phi.sin() * t2);
            let tau = lever.cross(&f) / rho;
            out.push(Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z));
        }
        for s in [1.0, -1.0] {
            let tau = inward * (s * model.torsional_friction / rho);
            out.push(Vector6::new(0.0, 0.0, 0.0, tau.x, tau.y, tau.z));
        }
    }
    out
}

/// The ε-quality of the wrench set (0 when it is not in force closure).
pub fn epsilon_quality(wrenches: &[Vector6<f64>], model: &QualityModel) -> f64 {
    if wrenches.is_empty() {
        return 0.0;
    }
    let support = |u: &Vector6<f64>| {
        wrenches
            .iter()
            .map(|w| w.dot(u))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut best = f64::INFINITY;
    for axis in 0..6 {
        for s in [1.0, -1.0] {
            let mut u = Vector6::zeros();
            u[axis] = s;
            best = best.min(support(&u));
        }
    }
    for k in 0..model.directions {
        best = best.min(support(&direction(k)));
        if best <= 0.0 {
            return 0.0;
        }
    }
    best.max(0.0)
}

/// ε-quality of a grasp given by its contacts (see the module doc).
pub fn grasp_quality(
    contacts: &[Contact],
    com: &Point3<f64>,
    rho: f64,
    model: &QualityModel,
) -> f64 {
    epsilon_quality(&contact_wrenches(contacts, com, rho, model), model)
}

/// Two unit vectors completing `n` to an orthonormal basis.
fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n.cross(&helper).normalize();
    (t1, n.cross(&t1))
}

/// The `k`-th quasi-random unit direction in R⁶: a Halton point mapped through the inverse
/// normal CDF's cheap stand-in (Box–Muller on pairs), then normalised. Deterministic, so the
/// estimate is the same on every call.
fn direction(k: usize) -> Vector6<f64> {
    const PRIMES: [usize; 6] = [2, 3, 5, 7, 11, 13];
    let h: Vec<f64> = PRIMES.iter().map(|&p| halton(k + 1, p)).collect();
    let mut v = Vector6::zeros();
    for pair in 0..3 {
        let (u1, u2) = (h[2 * pair].max(1e-12), h[2 * pair + 1]);
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        v[2 * pair] = r * a.cos();
        v[2 * pair + 1] = r * a.sin();
    }
    v.normalize()
}

fn halton(mut i: usize, base: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pinch(half_width: f64, normal_tilt: f64) -> [Contact; 2] {
        // Two contacts on ±x; the normals can be tilted away from the closing line.
        let n1 = Vector3::new(-normal_tilt.cos(), normal_tilt.sin(), 0.0);
        let n2 = Vector3::new(normal_tilt.cos(), normal_tilt.sin(), 0.0);
        [
            Contact {
                point: Point3::new(-half_width, 0.0, 0.0),
                normal: n1,
            },
            Contact {
                point: Point3::new(half_width, 0.0, 0.0),
                normal: n2,
            },
        ]
    }

    #[test]
    fn an_opposed_pinch_is_in_force_closure() {
        let q = grasp_quality(
            &pinch(0.03, 0.0),
            &Point3::origin(),
            0.05,
            &QualityModel::default(),
        );
        assert!(q > 0.01, "ε = {q}");
    }

    #[test]
    fn quality_falls_as_the_contacts_leave_the_friction_cone() {
        let m = QualityModel::default();
        let q0 = grasp_quality(&pinch(0.03, 0.0), &Point3::origin(), 0.05, &m);
        let q1 = grasp_quality(&pinch(0.03, 0.3), &Point3::origin(), 0.05, &m);
        // atan(0.5) ≈ 0.46 rad: tilting the normals beyond it loses closure along y.
        let q2 = grasp_quality(&pinch(0.03, 0.6), &Point3::origin(), 0.05, &m);
        assert!(q0 > q1 && q1 > 0.0, "{q0} {q1}");
        assert_eq!(q2, 0.0);
    }

    #[test]
    fn without_torsional_friction_two_contacts_never_close() {
        let m = QualityModel {
            torsional_friction: 0.0,
            ..QualityModel::default()
        };
        assert_eq!(
            grasp_quality(&pinch(0.03, 0.0), &Point3::origin(), 0.05, &m),
            0.0
        );
    }

    #[test]
    fn a_single_contact_or_none_is_not_force_closure() {
        let m = QualityModel::default();
        assert_eq!(
            grasp_quality(&pinch(0.03, 0.0)[..1], &Point3::origin(), 0.05, &m),
            0.0
        );
        assert_eq!(grasp_quality(&[], &Point3::origin(), 0.05, &m), 0.0);
    }

    #[test]
    fn four_contacts_of_two_grippers_beat_one_pair() {
        let m = QualityModel::default();
        let mut four = pinch(0.03, 0.0).to_vec();
        four.extend(pinch(0.03, 0.0).map(|c| Contact {
            point: c.point + Vector3::new(0.0, 0.0, 0.2),
            ..c
        }));
        let com = Point3::new(0.0, 0.0, 0.1);
        assert!(
            grasp_quality(&four, &com, 0.1, &m) > grasp_quality(&pinch(0.03, 0.0), &com, 0.1, &m)
        );
    }

    #[test]
    fn directions_are_unit_and_spread() {
        let mut mean = Vector6::zeros();
        for k in 0..2000 {
            let d = direction(k);
            assert!((d.norm() - 1.0).abs() < 1e-12);
            mean += d;
        }
        assert!((mean / 2000.0).norm() < 0.05);
    }
}
