//! A contact of the step, prepared for the NLGS: geometry, Delassus diagonal and impulses.

use super::BodyVelocity;
use crate::math::{AngVector, Vector, ang_norm2, spin};
use rustc_hash::FxHashMap;

/// Normal and tangential impulses (N s) and rolling impulse-moment (N m s) of a contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Impulse {
    /// Normal impulse, positive when pushing the bodies apart.
    pub r_n: f64,
    /// Tangential impulse (a vector in the tangent plane; in 2D along `perp(n)`).
    pub r_t: Vector,
    /// Rolling impulse-moment on `j` (its opposite on `i`), perpendicular to `n` in 3D; zero
    /// without rolling resistance.
    pub m_r: AngVector,
}

impl std::ops::Add for Impulse {
    type Output = Impulse;
    fn add(self, other: Impulse) -> Impulse {
        Impulse {
            r_n: self.r_n + other.r_n,
            r_t: self.r_t + other.r_t,
            m_r: self.m_r + other.m_r,
        }
    }
}

impl std::ops::Sub for Impulse {
    type Output = Impulse;
    fn sub(self, other: Impulse) -> Impulse {
        Impulse {
            r_n: self.r_n - other.r_n,
            r_t: self.r_t - other.r_t,
            m_r: self.m_r - other.m_r,
        }
    }
}

impl std::ops::Mul<Impulse> for f64 {
    type Output = Impulse;
    fn mul(self, p: Impulse) -> Impulse {
        Impulse {
            r_n: self * p.r_n,
            r_t: self * p.r_t,
            m_r: self * p.m_r,
        }
    }
}

/// Impulses of the previous step by [`ContactKey`], to warm-start the next one.
pub type WarmStart = FxHashMap<ContactKey, Impulse>;

/// What a contact is, from step to step: its pair of bodies ([`pair_key`]) and, against a wall
/// made of parts, the part (its feature; 0 otherwise).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
)]
pub struct ContactKey {
    /// The pair of bodies.
    pub pair: u64,
    /// The wall's part.
    pub feature: u32,
}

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
    /// Inverse masses of `i` and `j` (1/kg; zero for a wall), copied here so that an update
    /// reads nothing of the bodies but their velocities.
    pub inv_mass: [f64; 2],
    /// Inverse moments of inertia of `i` and `j` (1/(kg m^2); zero for a wall or a locked
    /// grain).
    pub inv_inertia: [f64; 2],
    /// `1 / W_nn`: the normal impulse that changes the normal relative velocity by 1 m/s.
    pub inv_w_nn: f64,
    /// `1 / W_tt`: the same for the tangential velocity.
    pub inv_w_tt: f64,
    /// Coulomb coefficient.
    pub mu: f64,
    /// Cohesive impulse (N s, <= 0): the capillary attraction over the step, 0 when dry.
    pub r_c: f64,
    /// `mu_r r_eff` (m): the rolling moment is bounded by this times `r_n - r_c`. Zero
    /// without rolling resistance, or when neither body can turn; the solver then skips the
    /// rolling part.
    pub mu_r_eff: f64,
    /// The effective rolling radius (m): `r_i r_j / (r_i + r_j)` for two grains, the grain's
    /// radius against a wall.
    pub r_eff: f64,
    /// `1 / W_rr = 1 / (1/J_i + 1/J_j)`: the impulse-moment that changes the relative angular
    /// velocity by 1 rad/s (0 when neither body can turn).
    pub inv_w_rr: f64,
    /// The impulse: warm start, then the solver's iterate.
    pub impulse: Impulse,
    /// Warm-start key of the contact.
    pub key: ContactKey,
}

impl Contact {
    /// The relative velocity of `j` with respect to `i` at the contact point (m/s):
    /// `u = (v_j + w_j x a_j) - (v_i + w_i x a_i)`.
    #[inline(always)]
    pub fn relative_velocity(&self, vel: &[BodyVelocity]) -> Vector {
        self.relative_velocity_of([vel[self.i as usize], vel[self.j as usize]])
    }

    /// [`Contact::relative_velocity`] from the velocities of `i` and `j`.
    #[inline(always)]
    pub fn relative_velocity_of(&self, [bi, bj]: [BodyVelocity; 2]) -> Vector {
        (bj.v + spin(bj.w, self.a_j)) - (bi.v + spin(bi.w, self.a_i))
    }

    /// The squared size of the impulse (N^2 s^2), for the solver's residual: the rolling
    /// moment counts as the impulse `m_r / r_eff`, the one that makes it at the contact's
    /// rolling radius.
    #[inline(always)]
    pub fn impulse_norm2(&self) -> f64 {
        let Impulse { r_n, r_t, m_r } = self.impulse;
        let r2 = r_n * r_n + r_t.length_squared();
        if self.mu_r_eff > 0.0 {
            r2 + ang_norm2(m_r) / (self.r_eff * self.r_eff)
        } else {
            r2
        }
    }
}
