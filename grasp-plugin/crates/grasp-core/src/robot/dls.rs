//! The damped least-squares step of paper Eq. 10, `Δq = Jᵀ (J Jᵀ + η² I)⁻¹ e`, with the 6-vector
//! pose residual `e = [t_c − t; Log(R_c Rᵀ)]` it drives to zero. Written once, here: the IK
//! solver ([`super::ik`]) iterates it (with adaptive damping and joints frozen at their limits,
//! [`solve_columns`]); the local refinement of Sec. IV-B takes one step of it
//! ([`damped_jacobian_step`]) and gradient guidance linearises IK with its matrix
//! ([`damped_normal`]).
//!
//! May depend on the robot's kinematics ([`super::Robot`], [`super::frame`]) only.

use nalgebra::{Cholesky, Isometry3, Matrix6, Matrix6xX, U6, Vector3, Vector6};

use super::Robot;
use super::frame::{Frame, so3_log};

/// The residual `[t_c − t; Log(R_c Rᵀ)]` of a tool frame against a target frame, with its
/// translation and rotation norms (m, rad).
#[inline(always)]
pub fn frame_residual(target: &Frame, tool: &Frame) -> (Vector6<f64>, f64, f64) {
    let dp = target.pos - tool.pos;
    let dr: Vector3<f64> = so3_log(&(target.rot * tool.rot.transpose()));
    (
        Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z),
        dp.norm(),
        dr.norm(),
    )
}

/// [`frame_residual`]'s 6-vector for two isometries.
pub fn pose_residual(target: &Isometry3<f64>, tool: &Isometry3<f64>) -> Vector6<f64> {
    frame_residual(&Frame::from_isometry(target), &Frame::from_isometry(tool)).0
}

/// The damped normal matrix `J Jᵀ + η² I` of a 6 × n tool Jacobian, Cholesky-factored; `None`
/// when it is not positive definite (only possible for `η = 0` at a singularity, or NaN).
pub fn damped_normal(j: &Matrix6xX<f64>, damping: f64) -> Option<Cholesky<f64, U6>> {
    let a: Matrix6<f64> = j * j.transpose() + Matrix6::identity() * (damping * damping);
    a.cholesky()
}

/// One damped-Jacobian update from `q` towards the tool pose `target` (a robot at `base`),
/// clamped to the joint limits. `None` if the kinematics reject `q` or the 6×6 system is not
/// solvable.
pub fn damped_jacobian_step(
    robot: &Robot,
    base: &Isometry3<f64>,
    q: &[f64],
    target: &Isometry3<f64>,
    damping: f64,
) -> Option<Vec<f64>> {
    let (tool, j) = robot.fk_tool_jacobian(base, q).ok()?;
    let e = pose_residual(target, &tool);
    let y = damped_normal(&j, damping)?.solve(&e);
    let dq = j.transpose() * y;
    let mut out: Vec<f64> = q.iter().zip(dq.iter()).map(|(a, b)| a + b).collect();
    if !out.iter().all(|v| v.is_finite()) {
        return None;
    }
    robot.chain().clamp(&mut out);
    Some(out)
}

/// The IK solver's form of the same solve, on the Jacobian's columns: `(Σ_{active i} J_i J_iᵀ +
/// λ I) y = e` by Cholesky on the stack, so that columns of joints frozen at a limit drop out
/// and `λ` can adapt. The caller forms `Δq_i = J_iᵀ y`.
#[inline]
pub fn solve_columns(
    jac: &[Vector6<f64>],
    e: &Vector6<f64>,
    lambda: f64,
    active: impl Fn(usize) -> bool,
) -> Option<Vector6<f64>> {
    let mut a = Matrix6::from_diagonal_element(lambda);
    for (i, c) in jac.iter().enumerate() {
        if active(i) {
            a.ger(1.0, c, c, 1.0);
        }
    }
    a.cholesky().map(|ch| ch.solve(e))
}
