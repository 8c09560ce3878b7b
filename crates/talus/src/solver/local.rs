//! The local problem of the NLGS: one contact solved with the others frozen (`model.md`
//! section 4).
//!
//! For round bodies the diagonal Delassus block `W_aa = H_a^T M^-1 H_a` of a contact is
//! diagonal in (n, t), with `W_nn = 1/m_i + 1/m_j` and `W_tt = W_nn + r_i^2/J_i + r_j^2/J_j`.
//! With the other contacts frozen, the relative velocity at the end of the step is
//! `u^+ = u + W_aa (r^+ - r)`, and the local problem has the closed-form solution
//!
//! ```text
//! normal:     g + dt u_n^+ >= 0,  r_n^+ - r_c >= 0,  complementary
//!             => r_n^+ = max(r_c, r_n - (u_n + g / dt) / W_nn)   (g / dt: `Contact::bias`)
//! tangential: |r_t^+| <= mu (r_n^+ - r_c), sticking when u_t^+ = 0, else sliding against u_t^+
//!             => r_t^+ = proj_{|.| <= mu (r_n^+ - r_c)} (r_t - u_t / W_tt)
//! ```
//!
//! With rolling resistance (`mu_r > 0`, `model.md` section 3), the rolling impulse-moment
//! `m_r` follows, with the relative angular velocity `w = w_j - w_i` the normal and tangential
//! parts leave (in 3D its part perpendicular to `n`: twisting is free) and
//! `W_rr = 1/J_i + 1/J_j`:
//!
//! ```text
//! rolling:    m_r^+ = proj_{|.| <= mu_r r_eff (r_n^+ - r_c)} (m_r - w / W_rr)
//! ```
//!
//! Each update applies the impulse change to both bodies at once (walls have zero inverse
//! mass, so they need no branch).

use super::{BodyVelocity, Contact, SolverBodies};
use crate::math::{AngVector, Vector, ang_norm2, cross, rolling_part};

/// The velocities of a contact's bodies `i` and `j`, with their inverse masses and inertias:
/// what one update reads and changes.
pub(super) struct Ends {
    pub(super) vel: [BodyVelocity; 2],
    inv_mass: [f64; 2],
    inv_inertia: [f64; 2],
}

impl Ends {
    /// The ends of `c`, their velocities read with `vel`.
    #[inline(always)]
    pub(super) fn load(c: &Contact, vel: impl Fn(usize) -> BodyVelocity) -> Self {
        Ends {
            vel: [vel(c.i as usize), vel(c.j as usize)],
            inv_mass: c.inv_mass,
            inv_inertia: c.inv_inertia,
        }
    }

    /// Writes the velocities of the grain ends of `c` back with `set` (a wall's is unchanged).
    #[inline(always)]
    pub(super) fn store(
        &self,
        c: &Contact,
        grains: usize,
        mut set: impl FnMut(usize, BodyVelocity),
    ) {
        for (b, v) in [c.i, c.j].into_iter().zip(self.vel) {
            if (b as usize) < grains {
                set(b as usize, v);
            }
        }
    }

    /// Applies the impulse `p` to body `j` and its opposite to body `i`.
    #[inline(always)]
    pub(super) fn push(&mut self, c: &Contact, p: Vector) {
        let [bi, bj] = &mut self.vel;
        let ([mi, mj], [ji, jj]) = (self.inv_mass, self.inv_inertia);
        bj.v += mj * p;
        bj.w += jj * cross(c.a_j, p);
        bi.v -= mi * p;
        bi.w -= ji * cross(c.a_i, p);
    }

    /// Applies the impulse-moment `m` to body `j` and its opposite to body `i`.
    #[inline(always)]
    pub(super) fn push_moment(&mut self, m: AngVector) {
        let [bi, bj] = &mut self.vel;
        bj.w += self.inv_inertia[1] * m;
        bi.w -= self.inv_inertia[0] * m;
    }
}

/// One [`update`] on the bodies' own arrays, for the sweeps on one thread.
pub(super) fn update_in(bodies: &mut SolverBodies, c: &mut Contact) -> (f64, f64) {
    let mut ends = Ends::load(c, |b| bodies.vel[b]);
    let changes = update(&mut ends, c);
    ends.store(c, bodies.grains, |b, v| bodies.vel[b] = v);
    changes
}

/// The local Signorini–Coulomb update of one contact, then its rolling resistance if any;
/// returns the squared changes of the impulse (as [`Contact::impulse_norm2`] counts it) and
/// of the contact's own relative velocity `W_aa dr` (the rolling part as `r_eff W_rr dm_r`).
#[inline(always)]
pub(super) fn update(ends: &mut Ends, c: &mut Contact) -> (f64, f64) {
    let u = c.relative_velocity_of(ends.vel);
    let u_n = u.dot(c.n);
    let u_t = u - u_n * c.n;
    let old = c.impulse;
    // r_n^+ = max(r_c, r_n - (u_n + g/dt) / W_nn)
    let r_n = (old.r_n - (u_n + c.bias) * c.inv_w_nn).max(c.r_c);
    // r_t^+ = proj_{|.| <= mu (r_n - r_c)} (r_t - u_t / W_tt)
    let trial = old.r_t - u_t * c.inv_w_tt;
    let r_t = project(trial, trial.length_squared(), c.mu * (r_n - c.r_c));
    c.impulse.r_n = r_n;
    c.impulse.r_t = r_t;
    let (dr_n, dr_t) = (r_n - old.r_n, r_t - old.r_t);
    let dp = dr_n * c.n + dr_t;
    ends.push(c, dp);
    let mut du2 = (dr_n / c.inv_w_nn).powi(2) + dr_t.length_squared() / (c.inv_w_tt * c.inv_w_tt);
    let mut dr2 = dp.length_squared();
    if c.mu_r_eff > 0.0 {
        // m_r^+ = proj_{|.| <= mu_r r_eff (r_n - r_c)} (m_r - w / W_rr), with the angular
        // velocities the push above left: a Gauss–Seidel step within the contact
        let [b_i, b_j] = ends.vel;
        let trial = old.m_r - rolling_part(b_j.w - b_i.w, c.n) * c.inv_w_rr;
        let m_r = project(trial, ang_norm2(trial), c.mu_r_eff * (r_n - c.r_c));
        let dm = m_r - old.m_r;
        c.impulse.m_r = m_r;
        ends.push_moment(dm);
        let dm2 = ang_norm2(dm);
        dr2 += dm2 / (c.r_eff * c.r_eff);
        du2 += dm2 * (c.r_eff / c.inv_w_rr).powi(2);
    }
    (dr2, du2)
}

/// `trial`, of squared length `length2`, projected on the ball of radius `bound` (>= 0); the
/// square root is taken only when it slides with a bound, which most contacts of a resting
/// pile do not, and a frictionless one (the push-out's, a bridge that opens) never needs.
#[inline(always)]
fn project<T: std::ops::Mul<f64, Output = T>>(trial: T, length2: f64, bound: f64) -> T {
    if length2 > bound * bound {
        if bound == 0.0 {
            // what `slide` gives, zero with the trial's signs, to the bit
            trial * 0.0
        } else {
            slide(trial, length2, bound)
        }
    } else {
        trial
    }
}

/// [`project`]'s sliding case, out of line: a branch the processor predicts, where the
/// compiler would otherwise take the square root and the division on every update.
#[cold]
#[inline(never)]
fn slide<T: std::ops::Mul<f64, Output = T>>(trial: T, length2: f64, bound: f64) -> T {
    trial * (bound / length2.sqrt())
}

#[cfg(test)]
mod tests {
    //! The closed forms of the module header on one contact between two grains of mass `M`,
    //! moment of inertia `J` and radius `R`, side by side along the first axis (`n = x`), the
    //! second grain `j` on the right.
    use super::*;
    use crate::math::ANG_ZERO;
    use crate::solver::{ContactKey, Impulse};

    const M: f64 = 2.0;
    const J: f64 = 0.5;
    const R: f64 = 0.1;

    /// Exact to a few roundings of values of order one.
    const EPS: f64 = 1e-12;

    /// The contact of the pair, with Coulomb coefficient `mu`, cohesive impulse `r_c`,
    /// rolling coefficient `mu_r` and velocity bias `bias`.
    fn pair(mu: f64, r_c: f64, mu_r: f64, bias: f64) -> Contact {
        let n = Vector::X;
        let w_nn = 2.0 / M;
        let r_eff = R / 2.0;
        Contact {
            i: 0,
            j: 1,
            n,
            a_i: R * n,
            a_j: -R * n,
            gap: 0.0,
            bias,
            inv_mass: [1.0 / M; 2],
            inv_inertia: [1.0 / J; 2],
            inv_w_nn: 1.0 / w_nn,
            inv_w_tt: 1.0 / (w_nn + 2.0 * R * R / J),
            mu,
            r_c,
            mu_r_eff: mu_r * r_eff,
            r_eff,
            inv_w_rr: if mu_r > 0.0 { J / 2.0 } else { 0.0 },
            impulse: Impulse::default(),
            key: ContactKey::default(),
        }
    }

    /// A tangent direction of the contact (along the second axis).
    fn tangent() -> Vector {
        Vector::from_array(std::array::from_fn(|d| f64::from(d == 1)))
    }

    /// The spin about the third axis (the plane's normal in 2D).
    fn spin_z(w: f64) -> AngVector {
        #[cfg(feature = "dim2")]
        return w;
        #[cfg(feature = "dim3")]
        return AngVector::new(0.0, 0.0, w);
    }

    /// One update of contact `c` from the grains' velocities `vel`: the velocities after it.
    fn solve(c: &mut Contact, vel: [BodyVelocity; 2]) -> [BodyVelocity; 2] {
        let mut ends = Ends::load(c, |b| vel[b]);
        update(&mut ends, c);
        ends.vel
    }

    /// Grain `j` moving at `v` relative to grain `i` at rest, neither spinning.
    fn moving(v: Vector) -> [BodyVelocity; 2] {
        let still = BodyVelocity::default();
        [still, BodyVelocity { v, w: ANG_ZERO }]
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= EPS * (1.0 + b.abs())
    }

    #[test]
    fn an_approaching_pair_stops_on_signorini_and_sticks() {
        // j comes at i at 1 m/s, slipping sideways at 0.1 m/s: well inside the cone
        let mut c = pair(0.5, 0.0, 0.0, 0.0);
        let after = solve(&mut c, moving(-Vector::X + 0.1 * tangent()));
        let u = c.relative_velocity_of(after);
        assert!(u.length() <= EPS, "u = {u:?}");
        // r_n = -u_n / W_nn, r_t = -u_t / W_tt
        assert!(close(c.impulse.r_n, 1.0 * c.inv_w_nn));
        assert!(close(c.impulse.r_t.dot(tangent()), -0.1 * c.inv_w_tt));
        assert!(c.impulse.r_t.length() < c.mu * c.impulse.r_n);
        // the impulses are equal and opposite: the momentum is unchanged
        let momentum = M * (after[0].v + after[1].v);
        assert!((momentum - M * (-Vector::X + 0.1 * tangent())).length() <= EPS);
    }

    #[test]
    fn a_fast_slip_slides_on_the_cone_against_it() {
        let mut c = pair(0.3, 0.0, 0.0, 0.0);
        let after = solve(&mut c, moving(-Vector::X + 5.0 * tangent()));
        let u = c.relative_velocity_of(after);
        // Signorini holds exactly, Coulomb on the cone's boundary, opposing the slip
        assert!(u.dot(Vector::X).abs() <= EPS);
        assert!(close(c.impulse.r_n, c.inv_w_nn));
        assert!(close(c.impulse.r_t.length(), 0.3 * c.impulse.r_n));
        assert!(c.impulse.r_t.dot(tangent()) < 0.0);
        assert!(u.dot(tangent()) > 0.0, "still slipping the same way");
        // the tangential impulse turns both grains the same way (the contact point drags them)
        assert!(after[0].w == after[1].w);
    }

    #[test]
    fn an_opening_pair_gets_no_impulse() {
        let mut c = pair(0.5, 0.0, 0.3, 0.0);
        let before = moving(Vector::X + tangent());
        let after = solve(&mut c, before);
        assert_eq!(c.impulse, Impulse::default());
        assert_eq!(after, before);
    }

    #[test]
    fn a_gap_the_pair_closes_within_the_step_is_closed_exactly() {
        // a gap of 1 mm over a step of 1 ms: bias 1 m/s; j comes at 3 m/s
        let mut c = pair(0.5, 0.0, 0.0, 1.0);
        let after = solve(&mut c, moving(-3.0 * Vector::X));
        let u_n = c.relative_velocity_of(after).dot(Vector::X);
        assert!(close(u_n, -1.0), "u_n = {u_n}");
        assert!(close(c.impulse.r_n, 2.0 * c.inv_w_nn));
    }

    #[test]
    fn a_bridged_pair_that_opens_takes_exactly_the_cohesive_impulse_and_no_friction() {
        // r_c < 0: the bridge pulls the separating pair back, with a zero Coulomb bound
        let r_c = -0.01;
        let mut c = pair(0.5, r_c, 0.0, 0.0);
        let after = solve(&mut c, moving(Vector::X + tangent()));
        assert_eq!(c.impulse.r_n, r_c);
        assert_eq!(c.impulse.r_t, Vector::ZERO);
        let u_n = c.relative_velocity_of(after).dot(Vector::X);
        assert!(close(u_n, 1.0 + r_c / c.inv_w_nn));
    }

    #[test]
    fn a_cohesive_pair_in_compression_bounds_friction_by_the_effective_normal_impulse() {
        let r_c = -0.1;
        let mut c = pair(0.4, r_c, 0.0, 0.0);
        solve(&mut c, moving(-Vector::X + 5.0 * tangent()));
        // Signorini with cohesion: r_n - r_c = -u_n / W_nn - r_c; the cone is mu (r_n - r_c)
        assert!(close(c.impulse.r_n, c.inv_w_nn));
        assert!(close(c.impulse.r_t.length(), 0.4 * (c.impulse.r_n - r_c)));
    }

    #[test]
    fn rolling_resistance_stops_a_slow_roll_and_bounds_a_fast_one() {
        // the pair pressed together (r_n from u_n = -1 m/s), j rolling on i
        let roll = |w: f64| {
            let mut c = pair(0.5, 0.0, 0.2, 0.0);
            let mut vel = moving(-Vector::X);
            vel[1].w = spin_z(w);
            let after = solve(&mut c, vel);
            (c, after)
        };
        let (slow, after) = roll(1e-3);
        let bound = slow.mu_r_eff * slow.impulse.r_n;
        assert!(ang_norm2(slow.impulse.m_r).sqrt() < bound);
        // stopped: no relative rolling left
        let w = rolling_part(after[1].w - after[0].w, Vector::X);
        assert!(ang_norm2(w).sqrt() <= EPS, "w = {w:?}");
        let (fast, after) = roll(1e3);
        assert!(close(
            ang_norm2(fast.impulse.m_r).sqrt(),
            fast.mu_r_eff * fast.impulse.r_n
        ));
        let w = rolling_part(after[1].w - after[0].w, Vector::X);
        assert!(ang_norm2(w).sqrt() > 900.0, "still rolling: {w:?}");
    }
}
