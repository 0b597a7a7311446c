//! The world-frame geometric Jacobian of a tool frame.
//!
//! Column `i` is `[v_i; ω_i]` (linear first, then angular), both expressed in the frame the
//! caller passes as `base` (world coordinates when `base` is the robot's base pose): `ω_i` is the
//! world angular velocity produced by a unit rate of variable `i` and `v_i` the velocity of the
//! *tool origin* (not of the world origin as in the Lynch–Park "spatial" Jacobian). That is the
//! linearisation of the paper's Eq. (10) residual `e(q) = [t_c − t(q); Log(R_c R(q)ᵀ)]`:
//! `e(q + δ) ≈ e(q) − J δ` for small `e`, because `Ṙ Rᵀ = [ω]×` is a left (world-frame) increment.
//!
//! Revolute joint with world axis `z` through point `p`: `[z × (t − p); z]`.
//! Prismatic joint: `[z; 0]`. Mimic joints add `multiplier ·` their column to their driver's.

use nalgebra::{Isometry3, Matrix6xX, Vector6};

use super::RobotError;
use super::chain::{Chain, JointKind};
use super::fk::{joint_value, step};
use super::frame::Frame;

impl Chain {
    /// FK + Jacobian without checks; `q.len() == dof()` and `jac.len() == dof()` required.
    ///
    /// Each column is accumulated as `m·(p × z)` while walking the chain (the tool position is not
    /// known yet) and completed with `+ ω × t` at the end, since `z × (t − p) = z × t + p × z` and
    /// the angular part already holds `Σ m·z`. This needs no per-joint scratch storage.
    #[inline]
    pub(crate) fn fk_jacobian_unchecked(
        &self,
        base: &Frame,
        q: &[f64],
        tool: &Frame,
        jac: &mut [Vector6<f64>],
    ) -> Frame {
        for c in jac.iter_mut() {
            *c = Vector6::zeros();
        }
        let mut cur = *base;
        for j in &self.joints {
            let (next, p, z) = step(&cur, j, joint_value(j, q));
            let m = j.multiplier;
            let col = &mut jac[j.variable];
            match j.kind {
                JointKind::Prismatic => {
                    col[0] += m * z.x;
                    col[1] += m * z.y;
                    col[2] += m * z.z;
                }
                _ => {
                    let pz = p.cross(&z);
                    col[0] += m * pz.x;
                    col[1] += m * pz.y;
                    col[2] += m * pz.z;
                    col[3] += m * z.x;
                    col[4] += m * z.y;
                    col[5] += m * z.z;
                }
            }
            cur = next;
        }
        let t = cur.mul(&self.tip_offset).mul(tool);
        for c in jac.iter_mut() {
            let w = nalgebra::Vector3::new(c[3], c[4], c[5]);
            let wt = w.cross(&t.pos);
            c[0] += wt.x;
            c[1] += wt.y;
            c[2] += wt.z;
        }
        t
    }

    /// Tool frame and its Jacobian columns (see module docs) written into `jac`
    /// (length [`Chain::dof`]). Allocation-free.
    pub fn fk_jacobian_into(
        &self,
        base: &Frame,
        q: &[f64],
        tool: &Frame,
        jac: &mut [Vector6<f64>],
    ) -> Result<Frame, RobotError> {
        self.check_q(q)?;
        if jac.len() != self.dof() {
            return Err(RobotError::InvalidConfig {
                what: "jacobian buffer",
                message: format!("length {} != dof {}", jac.len(), self.dof()),
            });
        }
        Ok(self.fk_jacobian_unchecked(base, q, tool, jac))
    }

    /// The 6×n Jacobian `[linear; angular]` of the tip link (times `tool`) in the frame of `base`.
    pub fn jacobian(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
        tool: &Isometry3<f64>,
    ) -> Result<Matrix6xX<f64>, RobotError> {
        let mut cols = vec![Vector6::zeros(); self.dof()];
        self.fk_jacobian_into(
            &Frame::from_isometry(base),
            q,
            &Frame::from_isometry(tool),
            &mut cols,
        )?;
        Ok(Matrix6xX::from_columns(&cols))
    }
}
