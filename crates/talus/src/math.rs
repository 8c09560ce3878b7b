//! The only place where the dimension is chosen.
//!
//! Everything else in the engine is written once against these aliases; the two thin packages
//! `talus2d` and `talus3d` compile this source with the feature `dim2` or `dim3`.

#[cfg(feature = "dim2")]
pub use parry2d_f64 as parry;
#[cfg(feature = "dim3")]
pub use parry3d_f64 as parry;

pub use parry::math::Pose;

/// Number of space dimensions of this build.
#[cfg(feature = "dim2")]
pub const DIM: usize = 2;
/// Number of space dimensions of this build.
#[cfg(feature = "dim3")]
pub const DIM: usize = 3;

/// A point or a vector in space (2D: x horizontal, y up; 3D: z up).
#[cfg(feature = "dim2")]
pub type Vector = glam::DVec2;
/// A point or a vector in space (2D: x horizontal, y up; 3D: z up).
#[cfg(feature = "dim3")]
pub type Vector = glam::DVec3;

/// An angular velocity or a torque (a scalar about the out-of-plane axis in 2D).
#[cfg(feature = "dim2")]
pub type AngVector = f64;
/// An angular velocity or a torque.
#[cfg(feature = "dim3")]
pub type AngVector = glam::DVec3;

/// An orientation (an angle in 2D, a unit quaternion in 3D).
#[cfg(feature = "dim2")]
pub type Rotation = f64;
/// An orientation (an angle in 2D, a unit quaternion in 3D).
#[cfg(feature = "dim3")]
pub type Rotation = glam::DQuat;

/// The unit vector pointing up (against gravity in the presets).
#[cfg(feature = "dim2")]
pub const UP: Vector = Vector::Y;
/// The unit vector pointing up (against gravity in the presets).
#[cfg(feature = "dim3")]
pub const UP: Vector = Vector::Z;

/// The identity orientation.
#[cfg(feature = "dim2")]
pub const IDENTITY: Rotation = 0.0;
/// The identity orientation.
#[cfg(feature = "dim3")]
pub const IDENTITY: Rotation = glam::DQuat::IDENTITY;

/// A zero angular vector.
#[cfg(feature = "dim2")]
pub const ANG_ZERO: AngVector = 0.0;
/// A zero angular vector.
#[cfg(feature = "dim3")]
pub const ANG_ZERO: AngVector = glam::DVec3::ZERO;

/// `a x b`: the torque of the force `b` applied at the lever arm `a`.
#[cfg(feature = "dim2")]
#[inline(always)]
pub fn cross(a: Vector, b: Vector) -> AngVector {
    a.perp_dot(b)
}
/// `a x b`: the torque of the force `b` applied at the lever arm `a`.
#[cfg(feature = "dim3")]
#[inline(always)]
pub fn cross(a: Vector, b: Vector) -> AngVector {
    a.cross(b)
}

/// `w x a`: the velocity of the point at lever arm `a` of a body spinning at `w`.
#[cfg(feature = "dim2")]
#[inline(always)]
pub fn spin(w: AngVector, a: Vector) -> Vector {
    w * a.perp()
}
/// `w x a`: the velocity of the point at lever arm `a` of a body spinning at `w`.
#[cfg(feature = "dim3")]
#[inline(always)]
pub fn spin(w: AngVector, a: Vector) -> Vector {
    w.cross(a)
}

/// `|w|^2` of an angular vector.
#[cfg(feature = "dim2")]
#[inline(always)]
pub fn ang_norm2(w: AngVector) -> f64 {
    w * w
}
/// `|w|^2` of an angular vector.
#[cfg(feature = "dim3")]
#[inline(always)]
pub fn ang_norm2(w: AngVector) -> f64 {
    w.length_squared()
}

/// The part of the relative angular velocity `w` that rolls on a contact of normal `n`: all
/// of it in 2D (the spin is normal to the plane), the part perpendicular to `n` in 3D (the
/// twist about `n` is not rolling).
#[cfg(feature = "dim2")]
#[inline(always)]
pub fn rolling_part(w: AngVector, _n: Vector) -> AngVector {
    w
}
/// The part of the relative angular velocity `w` that rolls on a contact of normal `n`: all
/// of it in 2D (the spin is normal to the plane), the part perpendicular to `n` in 3D (the
/// twist about `n` is not rolling).
#[cfg(feature = "dim3")]
#[inline(always)]
pub fn rolling_part(w: AngVector, n: Vector) -> AngVector {
    w - w.dot(n) * n
}

/// The orientation after turning at angular velocity `w` for a time `dt`.
#[cfg(feature = "dim2")]
pub fn rotate(q: Rotation, w: AngVector, dt: f64) -> Rotation {
    (q + w * dt).rem_euclid(std::f64::consts::TAU)
}
/// The orientation after turning at angular velocity `w` for a time `dt`.
#[cfg(feature = "dim3")]
pub fn rotate(q: Rotation, w: AngVector, dt: f64) -> Rotation {
    let angle = w.length() * dt;
    if angle == 0.0 {
        return q;
    }
    (glam::DQuat::from_axis_angle(w.normalize(), angle) * q).normalize()
}

/// The parry pose of a wall at `translation` with orientation `q`.
#[cfg(feature = "dim2")]
pub fn pose(translation: Vector, q: Rotation) -> Pose {
    Pose::new(translation, q)
}
/// The parry pose of a wall at `translation` with orientation `q`.
#[cfg(feature = "dim3")]
pub fn pose(translation: Vector, q: Rotation) -> Pose {
    Pose::from_parts(translation, q)
}

/// The height coordinate of a point (y in 2D, z in 3D).
#[inline(always)]
pub fn height(x: Vector) -> f64 {
    x.dot(UP)
}

/// The horizontal distance of a point from the vertical axis through the origin, signed by
/// the side in 2D (x) and unsigned in 3D.
#[cfg(feature = "dim2")]
pub fn radial(x: Vector) -> f64 {
    x.x
}
/// The horizontal distance of a point from the vertical axis through the origin, signed by
/// the side in 2D (x) and unsigned in 3D.
#[cfg(feature = "dim3")]
pub fn radial(x: Vector) -> f64 {
    x.truncate().length()
}

/// The volume (3D) or area (2D) of a grain of radius `r`: what a packing fraction counts.
#[cfg(feature = "dim2")]
pub fn grain_measure(r: f64) -> f64 {
    std::f64::consts::PI * r * r
}
/// The volume (3D) or area (2D) of a grain of radius `r`: what a packing fraction counts.
#[cfg(feature = "dim3")]
pub fn grain_measure(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// Unit horizontal directions around the vertical axis: the two sides (-x, +x) in 2D, 24
/// azimuths in 3D. A horizontal circle of radius `r` is `r` times these.
#[cfg(feature = "dim2")]
pub fn horizontal_ring() -> Vec<Vector> {
    vec![-Vector::X, Vector::X]
}
/// Unit horizontal directions around the vertical axis: the two sides (-x, +x) in 2D, 24
/// azimuths in 3D. A horizontal circle of radius `r` is `r` times these.
#[cfg(feature = "dim3")]
pub fn horizontal_ring() -> Vec<Vector> {
    (0..24)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 24.0;
            Vector::new(a.cos(), a.sin(), 0.0)
        })
        .collect()
}

/// A vector as three coordinates (z = 0 in 2D), for dimension-free consumers.
pub fn to_xyz(v: Vector) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    xyz[..DIM].copy_from_slice(&v.to_array());
    xyz
}

/// A reproducible sequence of numbers uniform in [0, 1) from `seed`, for the unit tests'
/// random scenes (a linear congruential generator: no dependency, the same on every machine).
#[cfg(test)]
pub(crate) fn uniform_sequence(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// "N components", N the build's dimension.
pub(crate) const COMPONENTS: &str = if DIM == 2 {
    "2 components"
} else {
    "3 components"
};

/// A vector of exactly [`DIM`] components (glam's own reader ignores any beyond them).
pub(crate) fn vector<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vector, D::Error> {
    let v = <Vec<f64> as serde::Deserialize>::deserialize(d)?;
    if v.len() != DIM {
        return Err(serde::de::Error::invalid_length(v.len(), &COMPONENTS));
    }
    Ok(Vector::from_slice(&v))
}
