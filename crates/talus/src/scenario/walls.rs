//! The walls of a scenario: their shapes, motions and rough floors, checked.

use super::grains::Placed;
use super::*;
use crate::app::{App, GrainSpec};
use crate::components::Fixed;
use crate::components::{Motion, MotionPiece};
use crate::geometry::WallShape;
use crate::math::{DIM, IDENTITY, Pose, UP, Vector, ang_norm2, parry, pose};
use crate::scenes::{Region, lattice_sites, rough_layer};

impl Scenario {
    pub(super) fn spawn_wall(
        &self,
        app: &mut App,
        k: usize,
        wall: &WallSpec,
    ) -> Result<(), ScenarioError> {
        use parry::shape::SharedShape;
        let key = format!("wall[{k}].shape");
        let (shape, position) = match &wall.shape {
            ShapeSpec::Plane(PlaneShape { point, normal }) => {
                let n = self.finite(&format!("{key}.normal"), *normal)?;
                if n.length() == 0.0 {
                    return Err(self.error(format!("{key}.normal"), "must not be zero"));
                }
                (
                    SharedShape::halfspace(n.normalize()).into(),
                    self.finite(&format!("{key}.point"), *point)?,
                )
            }
            ShapeSpec::Segment(SegmentShape { a, b }) => {
                let (a, b) = (
                    self.finite(&format!("{key}.a"), *a)?,
                    self.finite(&format!("{key}.b"), *b)?,
                );
                if a == b {
                    return Err(self.error(format!("{key}.b"), "the segment's two ends coincide"));
                }
                (SharedShape::segment(a, b).into(), Vector::ZERO)
            }
            ShapeSpec::Box(BoxShape {
                center,
                half_extents,
            }) => {
                let h = *half_extents;
                for d in 0..DIM {
                    self.positive(&format!("{key}.half_extents"), h[d])?;
                }
                (cuboid(h), self.finite(&format!("{key}.center"), *center)?)
            }
            ShapeSpec::Cylinder(CylinderShape {
                center,
                radius,
                height,
            }) => {
                self.positive(&format!("{key}.radius"), *radius)?;
                self.positive(&format!("{key}.height"), *height)?;
                (
                    WallShape::Enclosure {
                        radius: *radius,
                        half_height: 0.5 * height,
                    },
                    self.finite(&format!("{key}.center"), *center)?,
                )
            }
            ShapeSpec::Mesh(MeshShape { vertices, indices }) => {
                for (v, x) in vertices.iter().enumerate() {
                    self.finite(&format!("{key}.vertices[{v}]"), *x)?;
                }
                (self.mesh(&key, vertices, indices)?, Vector::ZERO)
            }
        };
        let material = self.material(
            &format!("wall[{k}].material"),
            &app.resources.materials,
            &wall.material,
        )?;
        let entity = app.spawn_wall(shape, material, position, IDENTITY);
        if let Some(motion) = self.motion(k, wall)? {
            app.world
                .insert_one(entity, motion)
                .expect("the wall was just spawned");
        }
        Ok(())
    }

    /// The fixed grains of wall `k`'s `rough_floor`, if it has one, checked against the walls
    /// and added to `placed`.
    pub(super) fn spawn_rough_floor(
        &self,
        app: &mut App,
        placed: &mut Placed,
        k: usize,
        wall: &WallSpec,
    ) -> Result<(), ScenarioError> {
        let Some(rough) = &wall.rough_floor else {
            return Ok(());
        };
        let key = format!("wall[{k}].rough_floor");
        let ShapeSpec::Box(BoxShape {
            center,
            half_extents,
        }) = &wall.shape
        else {
            return Err(self.error(key, "a rough floor lines the top face of a `box` wall"));
        };
        self.radius_range(&key, &rough.radius)?;
        let [r_min, r_max] = rough.radius;
        let (mut min, max) = (*center - *half_extents, *center + *half_extents);
        min[DIM - 1] = max[DIM - 1];
        // the top face: a lattice of one layer, counted before it is laid out
        if lattice_sites(Region { min, max }, 2.0 * r_max) > MAX_GRAINS as f64 {
            return Err(self.error(
                format!("{key}.radius"),
                format!("more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
            ));
        }
        let seed = rough.seed.unwrap_or(self.seed);
        let material = self.material(
            &format!("wall[{k}].material"),
            &app.resources.materials,
            &wall.material,
        )?;
        let layer = rough_layer(min, max, r_min, r_max, seed);
        if layer.is_empty() {
            return Err(self.error(format!("{key}.radius"), "the face is narrower than a grain"));
        }
        for (g, (position, radius)) in layer.into_iter().enumerate() {
            self.check_walls(app, &key, position, radius)?;
            if let Some(other) = placed.overlapping(position, radius) {
                let at = format!("the grain at {position} (radius {radius}) overlaps {other}");
                return Err(self.error(key, at));
            }
            placed.add(position, radius, format!("{key}'s grain {g}"));
            let grain = app.spawn_grain(GrainSpec {
                position,
                radius,
                material,
                velocity: Vector::ZERO,
            });
            app.world.insert_one(grain, Fixed).expect("a live grain");
        }
        Ok(())
    }

    /// The motion of wall `k`, checked: its `lift` or its `motion` (not both), and its
    /// `remove_at`; `None` for a fixed wall.
    fn motion(&self, k: usize, wall: &WallSpec) -> Result<Option<Motion>, ScenarioError> {
        let key = format!("wall[{k}]");
        let mut motion = match (&wall.lift, &wall.motion) {
            (Some(_), Some(_)) => {
                return Err(self.error(
                    format!("{key}.motion"),
                    "give `lift` (a constant lift) or `motion`, not both",
                ));
            }
            (Some(lift), None) => {
                let velocity = self.speed(&format!("{key}.lift.velocity"), lift.velocity)?;
                self.non_negative(&format!("{key}.lift.start"), lift.start)?;
                Motion::lift(velocity, lift.start)
            }
            (None, Some(pieces)) => Motion {
                pieces: self.programme(&key, pieces)?,
                remove_at: None,
                remove_when_clear: false,
            },
            (None, None) if wall.remove_at.is_some() => Motion {
                pieces: Vec::new(),
                remove_at: None,
                remove_when_clear: false,
            },
            (None, None) => return Ok(None),
        };
        if let Some(at) = wall.remove_at {
            self.non_negative(&format!("{key}.remove_at"), at)?;
            motion.remove_at = Some(at);
        }
        Ok(Some(motion))
    }

    /// The pieces of the `motion` of the wall or grain set at `key`, checked: in time order,
    /// apart, each ending after it starts, only the last without an end.
    pub(super) fn programme(
        &self,
        key: &str,
        pieces: &[MotionSpec],
    ) -> Result<Vec<MotionPiece>, ScenarioError> {
        let mut checked: Vec<MotionPiece> = Vec::with_capacity(pieces.len());
        for (p, piece) in pieces.iter().enumerate() {
            let at = format!("{key}.motion[{p}]");
            self.non_negative(&format!("{at}.start"), piece.start)?;
            if let Some(before) = checked.last()
                && piece.start < before.end
            {
                let end = before.end;
                return Err(self.error(
                    format!("{at}.start"),
                    format!(
                        "{} s is before the end of the piece before it ({end} s): \
                         pieces come in time order, apart",
                        piece.start
                    ),
                ));
            }
            let end = piece.end.unwrap_or(f64::INFINITY);
            if end.is_nan() || end <= piece.start {
                return Err(self.error(
                    format!("{at}.end"),
                    format!("must be after its start ({} s), not {end}", piece.start),
                ));
            }
            let spin = piece.angular_velocity;
            if !ang_norm2(spin).is_finite() {
                return Err(self.error(format!("{at}.angular_velocity"), "must be finite"));
            }
            checked.push(MotionPiece {
                start: piece.start,
                end,
                velocity: self.speed(&format!("{at}.velocity"), piece.velocity)?,
                angular_velocity: spin,
            });
        }
        Ok(checked)
    }

    fn mesh(
        &self,
        key: &str,
        vertices: &[Vector],
        indices: &[Vec<u32>],
    ) -> Result<WallShape, ScenarioError> {
        if indices.is_empty() {
            let simplex = if DIM == 2 { "segment" } else { "triangle" };
            return Err(self.error(
                format!("{key}.indices"),
                format!("a mesh needs at least one {simplex}"),
            ));
        }
        let mut simplices = Vec::with_capacity(indices.len());
        for (k, s) in indices.iter().enumerate() {
            let simplex: [u32; DIM] = s.as_slice().try_into().map_err(|_| {
                self.error(
                    format!("{key}.indices[{k}]"),
                    format!("needs {DIM} vertex indices, not {}", s.len()),
                )
            })?;
            if let Some(&bad) = simplex.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(self.error(
                    format!("{key}.indices[{k}]"),
                    format!("vertex {bad} does not exist"),
                ));
            }
            simplices.push(simplex);
        }
        mesh_shape(vertices.to_vec(), simplices).map_err(|m| self.error(key, m))
    }

    /// Refuses a grain that overlaps a wall at start.
    pub(super) fn check_walls(
        &self,
        app: &App,
        key: &str,
        x: Vector,
        r: f64,
    ) -> Result<(), ScenarioError> {
        let mut walls = app
            .world
            .query::<(&crate::Wall, &crate::Position, &crate::Orientation)>();
        for (wall, p, q) in walls.iter() {
            let at = pose(p.0, q.0);
            let gap = match wall.shape.contact(&at, x, r) {
                Some(c) => c.gap,
                None => gap_without_normal(&wall.shape, &at, x, r),
            };
            if gap < -START_OVERLAP_TOLERANCE * r {
                return Err(self.error(
                    key,
                    format!(
                        "the grain at {x} (radius {r}) overlaps a wall by {:e} m",
                        -gap
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The gap (m) between `shape` at `at` and a grain of radius `r` centred at `x` for which
/// [`WallShape::contact`] finds no normal: a centre on the wall's surface, the grain half in
/// the wall (a listed grain at the floor's height), or on an enclosure's axis.
fn gap_without_normal(shape: &WallShape, at: &Pose, x: Vector, r: f64) -> f64 {
    match shape {
        WallShape::Enclosure {
            radius,
            half_height,
        } => {
            let local = at.inverse_transform_point(x);
            let along = local.dot(UP);
            if (local - along * UP).length() > 0.0 {
                // off the axis: on the rim
                return -r;
            }
            // on the axis: as far from the wall as its radius, or from its rim beyond it
            radius.hypot((along.abs() - half_height).max(0.0)) - r
        }
        WallShape::Shape(_) => -r,
    }
}

impl From<parry::shape::SharedShape> for WallShape {
    fn from(shape: parry::shape::SharedShape) -> Self {
        WallShape::Shape(shape)
    }
}

#[cfg(feature = "dim2")]
fn cuboid(h: Vector) -> WallShape {
    parry::shape::SharedShape::cuboid(h.x, h.y).into()
}
#[cfg(feature = "dim3")]
fn cuboid(h: Vector) -> WallShape {
    parry::shape::SharedShape::cuboid(h.x, h.y, h.z).into()
}

#[cfg(feature = "dim2")]
fn mesh_shape(vertices: Vec<Vector>, segments: Vec<[u32; 2]>) -> Result<WallShape, String> {
    Ok(parry::shape::SharedShape::polyline(vertices, Some(segments)).into())
}
#[cfg(feature = "dim3")]
fn mesh_shape(vertices: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Result<WallShape, String> {
    parry::shape::SharedShape::trimesh(vertices, triangles)
        .map(WallShape::from)
        .map_err(|e| format!("not a valid triangle mesh: {e:?}"))
}
