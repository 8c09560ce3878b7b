//! Signed distance from a grain to a wall, and to each part of a wall made of parts.

use crate::math::{DIM, Pose, UP, Vector, horizontal_ring, parry};
use parry::bounding_volume::Aabb;
use parry::query::PointProjection;
use parry::shape::{CompositeShape, FeatureId, SharedShape};

/// The geometry of a wall, in the wall's frame.
#[derive(Clone)]
pub enum WallShape {
    /// Any parry shape (half-space, segment, polyline, cuboid, triangle mesh, ...). Grains
    /// stay outside it.
    Shape(SharedShape),
    /// The inner surface of a vertical enclosure of axis through the wall's origin: a
    /// cylinder of `radius` in 3D, the two walls `x = -radius` and `x = radius` in 2D (the
    /// vertical cut of the cylinder). It spans heights `[-half_height, half_height]` and has
    /// no thickness: grains stay on the side their centre is on, inside or, having gone out
    /// under the lifted enclosure, outside; a grain below or above it touches its rim, so that
    /// no grain under the lifted enclosure is carried up into it.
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
            } => write!(
                f,
                "Enclosure {{ radius: {radius}, half_height: {half_height} }}"
            ),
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

/// The signed distance to `center` from `projection`, its nearest point on a wall, and the
/// unit normal from the wall to it; `None` where the point is on the surface.
fn projected(projection: PointProjection, center: Vector) -> Option<(f64, Vector)> {
    let offset = center - projection.point;
    let d = offset.length();
    if d == 0.0 {
        None
    } else if projection.is_inside {
        Some((-d, -offset / d))
    } else {
        Some((d, offset / d))
    }
}

impl WallContact {
    /// The contact of a grain of `radius` centred at `center`, at the signed `distance` from
    /// the wall along the wall's `normal`.
    fn of(center: Vector, radius: f64, (distance, normal): (f64, Vector)) -> WallContact {
        WallContact {
            gap: distance - radius,
            normal,
            point: center - radius * normal,
        }
    }
}

/// The contact between part `feature` of `parts` at `pose` and a grain of `radius` centred
/// at `center`, and whether it is on the part's boundary (a vertex, or in 3D an edge: where
/// the part may meet another).
fn part_contact(
    parts: &(dyn CompositeShape + Sync),
    pose: &Pose,
    feature: u32,
    center: Vector,
    radius: f64,
) -> Option<(WallContact, bool)> {
    let mut found = None;
    parts.map_part_at(feature, &mut |part_pose, part, _| {
        let at = part_pose.map_or(*pose, |p| *pose * *p);
        let (projection, on) = part.project_point_and_get_feature(&at, center);
        let boundary = match on {
            FeatureId::Face(_) | FeatureId::Unknown => false,
            _ => DIM == 2 || part.as_segment().is_none() || matches!(on, FeatureId::Vertex(_)),
        };
        found =
            projected(projection, center).map(|d| (WallContact::of(center, radius, d), boundary));
    });
    found
}

impl WallShape {
    /// The wall's parts, where it is made of parts (the segments of a polyline, the triangles
    /// of a mesh, the shapes of a compound): each is a contact feature of its own.
    fn parts(&self) -> Option<&(dyn CompositeShape + Sync)> {
        match self {
            WallShape::Shape(shape) => shape.as_composite_shape(),
            WallShape::Enclosure { .. } => None,
        }
    }

    /// The contacts between this wall at `pose` and a grain of `radius` centred at `center`
    /// whose gap is at most `reach` (m), each with its feature, the nearest first: where the
    /// wall is made of parts, one for each part the grain is near, but none on a part's
    /// boundary (a vertex, or in 3D an edge) where another part is at least as near on the
    /// same side of the grain (normals less than 90° apart): the grain touches the other part
    /// there, so two parts that meet it at a shared vertex give one contact, and a grain over
    /// a flat joint one contact, not a second one with the joint's vertex that would throw it
    /// up; else the one of [`WallShape::contact`], feature 0.
    pub fn contacts(
        &self,
        pose: &Pose,
        center: Vector,
        radius: f64,
        reach: f64,
    ) -> Vec<(u32, WallContact)> {
        let Some(parts) = self.parts() else {
            return self
                .contact(pose, center, radius)
                .filter(|c| c.gap <= reach)
                .map(|c| (0, c))
                .into_iter()
                .collect();
        };
        let local = pose.inverse_transform_point(center);
        let half = Vector::splat(radius + reach.max(0.0));
        let near = Aabb::new(local - half, local + half);
        let mut near: Vec<(u32, WallContact, bool)> = parts
            .bvh()
            .intersect_aabb(&near)
            .filter_map(|feature| {
                let (c, boundary) = part_contact(parts, pose, feature, center, radius)?;
                (c.gap <= reach).then_some((feature, c, boundary))
            })
            .collect();
        near.sort_by(|a, b| a.1.gap.total_cmp(&b.1.gap).then(a.0.cmp(&b.0)));
        let mut found: Vec<(u32, WallContact)> = Vec::with_capacity(near.len());
        for (feature, c, boundary) in near {
            // `found` holds the nearer ones
            let behind =
                |f: &(u32, WallContact)| f.1.gap <= c.gap && f.1.normal.dot(c.normal) > 0.0;
            if !(boundary && found.iter().any(behind)) {
                found.push((feature, c));
            }
        }
        found
    }

    /// The corners `(lo, hi)` of the box that bounds the wall at `pose`, or `None` for an
    /// unbounded wall (a half-space).
    pub fn bounds(&self, pose: &Pose) -> Option<(Vector, Vector)> {
        let (lo, hi) = match self {
            WallShape::Shape(shape) => {
                let aabb = shape.compute_aabb(pose);
                (aabb.mins, aabb.maxs)
            }
            WallShape::Enclosure {
                radius,
                half_height,
            } => {
                // the corners of its local box, carried by the pose
                let half = Vector::splat(*radius) + (half_height - radius) * UP;
                let corners = (0..1usize << DIM).map(|bits| {
                    let corner = Vector::from_array(std::array::from_fn(|d| {
                        if bits >> d & 1 == 1 {
                            half[d]
                        } else {
                            -half[d]
                        }
                    }));
                    pose.transform_point(corner)
                });
                corners.fold(
                    (
                        Vector::splat(f64::INFINITY),
                        Vector::splat(f64::NEG_INFINITY),
                    ),
                    |(lo, hi), p| (lo.min(p), hi.max(p)),
                )
            }
        };
        let finite = (hi - lo).is_finite() && (hi - lo).max_element() < 1e6;
        finite.then_some((lo, hi))
    }

    /// The contact between feature `feature` of this wall at `pose` (a part, or the whole wall
    /// for feature 0 of a wall not made of parts) and a grain of `radius` centred at
    /// `center`; `None` where the grain's centre is beyond its extent, or there is no such
    /// feature.
    pub fn feature_contact(
        &self,
        pose: &Pose,
        feature: u32,
        center: Vector,
        radius: f64,
    ) -> Option<WallContact> {
        match self.parts() {
            Some(parts) => part_contact(parts, pose, feature, center, radius).map(|c| c.0),
            None => (feature == 0).then(|| self.contact(pose, center, radius))?,
        }
    }

    /// The contact between this wall at `pose` and a grain of `radius` centred at `center`,
    /// or `None` where the grain's centre is beyond the wall's extent. A wall made of parts
    /// is taken whole (its nearest point): the solver takes its parts one by one
    /// ([`WallShape::contacts`]).
    pub fn contact(&self, pose: &Pose, center: Vector, radius: f64) -> Option<WallContact> {
        let (distance, normal) = match self {
            WallShape::Shape(shape) => projected(shape.project_point(pose, center, false), center)?,
            WallShape::Enclosure {
                radius: inner,
                half_height,
            } => {
                let local = pose.inverse_transform_point(center);
                let along = local.dot(UP);
                let across = local - along * UP;
                let rho = across.length();
                if rho == 0.0 {
                    return None;
                }
                if along.abs() > *half_height {
                    // below or above the enclosure: the nearest point is on its rim
                    let rim = *inner * across / rho + along.signum() * *half_height * UP;
                    let offset = local - rim;
                    let d = offset.length();
                    if d == 0.0 {
                        return None;
                    }
                    (d, pose.transform_vector(offset / d))
                } else {
                    // the normal points to the side of the grain's centre
                    let side = if rho > *inner { 1.0 } else { -1.0 };
                    (
                        (inner - rho).abs(),
                        pose.transform_vector(side * across / rho),
                    )
                }
            }
        };
        Some(WallContact::of(center, radius, (distance, normal)))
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

    /// Line segments that draw the wall at `pose`, unbounded walls cut `reach` (m) from
    /// their origin.
    pub fn outline(&self, pose: &Pose, reach: f64) -> Vec<[Vector; 2]> {
        match self {
            WallShape::Enclosure {
                radius,
                half_height,
            } => {
                let ring: Vec<Vector> = horizontal_ring().iter().map(|&d| *radius * d).collect();
                let at = |p: Vector, h: f64| pose.transform_point(p + h * UP);
                let mut lines: Vec<[Vector; 2]> = ring
                    .iter()
                    .map(|&p| [at(p, -half_height), at(p, *half_height)])
                    .collect();
                if DIM == 3 {
                    for (k, &p) in ring.iter().enumerate() {
                        let q = ring[(k + 1) % ring.len()];
                        for h in [-half_height, *half_height] {
                            lines.push([at(p, h), at(q, h)]);
                        }
                    }
                }
                lines
            }
            WallShape::Shape(shape) => {
                if let Some(plane) = shape.as_halfspace() {
                    let n = pose.transform_vector(plane.normal);
                    return horizontal_ring()
                        .iter()
                        .map(|&d| {
                            let t = (d - d.dot(n) * n).normalize_or_zero();
                            [pose.translation + reach * t, pose.translation - reach * t]
                        })
                        .collect();
                }
                if let Some(segment) = shape.as_segment() {
                    return vec![[
                        pose.transform_point(segment.a),
                        pose.transform_point(segment.b),
                    ]];
                }
                // anything else: the edges of its bounding box
                let aabb = shape.compute_aabb(pose);
                let corner = |bits: usize| {
                    Vector::from_array(std::array::from_fn(|d| {
                        if bits >> d & 1 == 1 {
                            aabb.maxs[d]
                        } else {
                            aabb.mins[d]
                        }
                    }))
                };
                (0..1usize << DIM)
                    .flat_map(|a| (0..DIM).map(move |d| (a, a | 1 << d)))
                    .filter(|&(a, b)| a != b)
                    .map(|(a, b)| [corner(a), corner(b)])
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{IDENTITY, pose};

    /// The enclosure of radius 1 spanning heights [-1, 1].
    fn enclosure() -> (WallShape, Pose) {
        let shape = WallShape::Enclosure {
            radius: 1.0,
            half_height: 1.0,
        };
        (shape, pose(Vector::ZERO, IDENTITY))
    }

    /// A point at distance `rho` from the axis, along x, at `height`.
    fn at(rho: f64, height: f64) -> Vector {
        rho * Vector::X + height * UP
    }

    #[test]
    fn a_grain_inside_is_pushed_towards_the_axis() {
        let (shape, pose) = enclosure();
        let c = shape.contact(&pose, at(0.7, 0.5), 0.1).unwrap();
        assert!((c.gap - 0.2).abs() < 1e-15);
        assert_eq!(c.normal, -Vector::X);
        assert!((c.point - at(0.8, 0.5)).length() < 1e-15);
    }

    #[test]
    fn a_grain_outside_is_pushed_away_from_the_axis() {
        let (shape, pose) = enclosure();
        let c = shape.contact(&pose, at(1.05, 0.5), 0.1).unwrap();
        assert!(
            (c.gap + 0.05).abs() < 1e-15,
            "overlaps the wall from outside"
        );
        assert_eq!(c.normal, Vector::X);
        assert!((c.point - at(0.95, 0.5)).length() < 1e-15);
    }

    #[test]
    fn a_grain_below_or_above_the_enclosure_touches_its_rim() {
        let (shape, pose) = enclosure();
        // 0.03 in from the rim and 0.04 below it: 0.05 from it, 0.05 into a grain of 0.1
        let c = shape.contact(&pose, at(0.97, -1.04), 0.1).unwrap();
        assert!((c.gap + 0.05).abs() < 1e-15);
        assert!((c.normal - (-0.6 * Vector::X - 0.8 * UP)).length() < 1e-15);
        assert!((c.point - at(0.97 + 0.06, -1.04 + 0.08)).length() < 1e-15);
        // straight above the rim
        let c = shape.contact(&pose, at(1.0, 1.5), 0.1).unwrap();
        assert!((c.gap - 0.4).abs() < 1e-15);
        assert_eq!(c.normal, UP);
    }

    #[test]
    fn a_part_s_end_that_faces_the_grain_from_the_other_side_keeps_its_contact() {
        use parry::shape::SharedShape;
        let p = |x: f64, up: f64| x * Vector::X + up * UP;
        // a floor, and above the grain a ceiling that ends right over it (its vertex)
        let vertices = vec![p(-1.0, 0.0), p(1.0, 0.0), p(-1.0, 0.2), p(0.0, 0.2)];
        let shape = WallShape::Shape(SharedShape::polyline(vertices, Some(vec![[0, 1], [2, 3]])));
        let identity = pose(Vector::ZERO, IDENTITY);
        let found = shape.contacts(&identity, p(0.0, 0.1), 0.1, 1e-3);
        let normals: Vec<Vector> = found.iter().map(|f| f.1.normal).collect();
        assert_eq!(normals.len(), 2, "{found:?}");
        assert!(
            normals.contains(&UP) && normals.contains(&-UP),
            "{normals:?}"
        );
        // the same ceiling ending beside the grain, over the floor: its end is behind the floor
        let vertices = vec![p(-1.0, 0.0), p(1.0, 0.0), p(-1.0, 0.0), p(-0.05, 0.0)];
        let shape = WallShape::Shape(SharedShape::polyline(vertices, Some(vec![[0, 1], [2, 3]])));
        let found = shape.contacts(&identity, p(0.0, 0.1), 0.1, 2e-2);
        assert_eq!(found.len(), 1, "{found:?}");
    }

    #[test]
    fn the_rim_continues_the_side() {
        let (shape, pose) = enclosure();
        let side = shape.contact(&pose, at(0.9, -1.0), 0.05).unwrap();
        let rim = shape.contact(&pose, at(0.9, -1.0 - 1e-12), 0.05).unwrap();
        assert!((side.gap - rim.gap).abs() < 1e-12);
        assert!((side.normal - rim.normal).length() < 1e-10);
    }
}
