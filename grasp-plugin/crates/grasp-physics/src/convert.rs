//! nalgebra (public API) ↔ glam (rapier 0.36 API) conversions, in one place.

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};

/// nalgebra vector → rapier vector.
pub(crate) fn vec_to(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// nalgebra point → rapier vector.
pub(crate) fn point_to(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// rapier vector → nalgebra vector.
pub(crate) fn vec_from(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra isometry → rapier pose.
pub(crate) fn pose_to(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        vec_to(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// Whether every component of an isometry is finite (a NaN rotation would poison the solver).
pub(crate) fn iso_is_finite(iso: &Isometry3<f64>) -> bool {
    iso.translation.vector.iter().all(|x| x.is_finite())
        && iso.rotation.coords.iter().all(|x| x.is_finite())
}
