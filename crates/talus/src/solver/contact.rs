//! A contact of the step, prepared for the NLGS: geometry, Delassus diagonal and impulses.

use super::BodyVelocity;
use crate::math::{Vector, spin};
use rustc_hash::FxHashMap;

/// Normal and tangential impulses of a contact (N s).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Impulse {
    /// Normal impulse, positive when pushing the bodies apart.
    pub r_n: f64,
    /// Tangential impulse (a vector in the tangent plane; in 2D along `perp(n)`).
    pub r_t: Vector,
}

/// Impulses of the previous step by [`pair_key`], to warm-start the next one.
pub type WarmStart = FxHashMap<u64, Impulse>;

/// The key of the pair of bodies with ids `a` and `b`, independent of their order.
#[inline]
pub fn pair_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
}

/// One contact between bodies `i` and `j` (body `i` is the wall for a grain–wall contact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Unit normal from `i` to `j`.
    pub n: Vector,
    /// Lever arm from the centre of `i` to the contact point (m).
    pub a_i: Vector,
    /// Lever arm from the centre of `j` to the contact point (m).
    pub a_j: Vector,
    /// Gap at the predicted configuration (m, negative = overlap).
    pub gap: f64,
    /// The velocity bias of Signorini, `u_n^+ + bias >= 0` (m/s): `max(g, 0) / dt` in the
    /// velocity problem, the bounded overlap over `dt` in the push-out.
    pub bias: f64,
    /// `1 / W_nn`: the normal impulse that changes the normal relative velocity by 1 m/s.
    pub inv_w_nn: f64,
    /// `1 / W_tt`: the same for the tangential velocity.
    pub inv_w_tt: f64,
    /// Coulomb coefficient.
    pub mu: f64,
    /// Cohesive impulse (N s, <= 0): the capillary attraction over the step, 0 when dry.
    pub r_c: f64,
    /// The impulse: warm start, then the solver's iterate.
    pub impulse: Impulse,
    /// Warm-start key of the pair.
    pub key: u64,
}

impl Contact {
    /// The relative velocity of `j` with respect to `i` at the contact point (m/s):
    /// `u = (v_j + w_j x a_j) - (v_i + w_i x a_i)`.
    #[inline(always)]
    pub fn relative_velocity(&self, vel: &[BodyVelocity]) -> Vector {
        let (bi, bj) = (vel[self.i as usize], vel[self.j as usize]);
        (bj.v + spin(bj.w, self.a_j)) - (bi.v + spin(bi.w, self.a_i))
    }
}
