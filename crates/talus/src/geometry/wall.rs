//! Signed distance from a grain to a wall.

use crate::math::{Pose, UP, Vector, parry};
use parry::shape::SharedShape;

/// The geometry of a wall, in the wall's frame.
#[derive(Clone)]
pub enum WallShape {
    /// Any parry shape (half-space, segment, polyline, cuboid, triangle mesh, ...). Grains
    /// stay outside it.
    Shape(SharedShape),
    /// The inner surface of a vertical enclosure of axis through the wall's origin: a
    /// cylinder of `radius` in 3D, the two walls `x = -radius` and `x = radius` in 2D (the
    /// vertical cut of the cylinder). It spans heights `[-half_height, half_height]`. Grains
    /// stay inside it.
    Enclosure {
        /// Inner radius (m).
        radius: f64,
        /// Half of the height (m).
        half_height: f64,
    },
}

impl std::fmt::Debug for WallShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WallShape::Shape(s) => write!(f, "Shape({:?})", s.shape_type()),
            WallShape::Enclosure {
                radius,
                half_height,
            } => write!(f, "Enclosure {{ radius: {radius}, half_height: {half_height} }}"),
        }
    }
}

/// A grain–wall contact: gap, normal from the wall to the grain, and the contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Signed distance between the wall and the grain's surface (m, negative = overlap).
    pub gap: f64,
    /// Unit normal pointing from the wall to the grain's centre.
    pub normal: Vector,
    /// The contact point on the grain's surface (m).
    pub point: Vector,
}

impl WallShape {
    /// The contact between this wall at `pose` and a grain of `radius` centred at `center`,
    /// or `None` where the grain's centre is beyond the wall's extent.
    pub fn contact(&self, pose: &Pose, center: Vector, radius: f64) -> Option<WallContact> {
        let (distance, normal) = match self {
            WallShape::Shape(shape) => {
                let projection = shape.project_point(pose, center, false);
                let offset = center - projection.point;
                let d = offset.length();
                if d == 0.0 {
                    return None;
                }
                if projection.is_inside {
                    (-d, -offset / d)
                } else {
                    (d, offset / d)
                }
            }
            WallShape::Enclosure {
                radius: inner,
                half_height,
            } => {
                let local = pose.inverse_transform_point(center);
                let along = local.dot(UP);
                let across = local - along * UP;
                let rho = across.length();
                if along.abs() > *half_height || rho == 0.0 {
                    return None;
                }
                (inner - rho, pose.transform_vector(-across / rho))
            }
        };
        Some(WallContact {
            gap: distance - radius,
            normal,
            point: center - radius * normal,
        })
    }

    /// The lowest height reached by the wall at `pose` (m): the edge that a lifted enclosure
    /// must clear.
    pub fn bottom(&self, pose: &Pose) -> f64 {
        match self {
            WallShape::Shape(shape) => shape.compute_aabb(pose).mins.dot(UP),
            WallShape::Enclosure { half_height, .. } => {
                pose.transform_point(-*half_height * UP).dot(UP)
            }
        }
    }
}
