//! The grains of a scenario and the bridges at its start: the fills, checked, and the build.

use super::*;
use crate::app::{App, GrainSpec};
use crate::components::Motion;
use crate::components::{AngularVelocity, BodyId, Bridge, Fixed, Grain, RotationLocked};
use crate::geometry::CellGrid;
use crate::math::{ANG_ZERO, AngVector, DIM, UP, Vector, ang_norm2, height};
use crate::scenes::{Enclosure, Region, deposit, lattice_fill, lattice_sites, random_fill};
use hecs::Entity;

impl Scenario {
    /// The initial angular velocity of grain `g` (of `radius`) of the grain set `set` at
    /// `key`: its list entry's (0 for the other fills), its rim no faster than [`MAX_SPEED`],
    /// and none for a grain whose rotation is locked.
    fn spin(
        &self,
        key: &str,
        set: &GrainSet,
        g: usize,
        radius: f64,
    ) -> Result<AngVector, ScenarioError> {
        let FillSpec::List(list) = &set.fill else {
            return Ok(ANG_ZERO);
        };
        let w = list.grains[g].angular_velocity;
        let at = format!("{key}.fill.grains[{g}].angular_velocity");
        let rim = ang_norm2(w).sqrt() * radius;
        if !rim.is_finite() {
            return Err(self.error(at, "must be finite"));
        }
        if rim > MAX_SPEED {
            return Err(self.error(
                at,
                format!("its rim turns at {rim} m/s, faster than {MAX_SPEED} m/s"),
            ));
        }
        if set.lock_rotation && w != ANG_ZERO {
            return Err(self.error(
                at,
                format!("{key}.lock_rotation is true: a locked grain cannot turn"),
            ));
        }
        Ok(w)
    }

    /// The bottom's centre and the diameter of the `cylinder` wall named `name`, for the fill
    /// at `key`.
    fn enclosure_named(&self, key: &str, name: &str) -> Result<(Vector, f64), ScenarioError> {
        let Some(wall) = self.walls.iter().find(|w| w.name.as_deref() == Some(name)) else {
            let names: Vec<&str> = self
                .walls
                .iter()
                .filter_map(|w| w.name.as_deref())
                .collect();
            return Err(self.error(
                format!("{key}.within"),
                format!("no wall is named {name:?} (named: {names:?})"),
            ));
        };
        match &wall.shape {
            ShapeSpec::Cylinder(c) => Ok((c.center - 0.5 * c.height * UP, 2.0 * c.radius)),
            _ => Err(self.error(
                format!("{key}.within"),
                format!("the wall named {name:?} is not a `cylinder`"),
            )),
        }
    }

    /// Builds the simulation: parameters, materials, walls and grains, every value checked.
    pub fn build(&self) -> Result<App, ScenarioError> {
        self.expectations()?;
        let mut app = App::new(self.params()?, self.materials()?);
        for (k, wall) in self.walls.iter().enumerate() {
            self.spawn_wall(&mut app, k, wall)?;
        }
        if self.grains.is_empty() {
            return Err(self.error("grains", "no grains: add a `[[grains]]` set"));
        }
        let mut placed = Placed::default();
        for (k, wall) in self.walls.iter().enumerate() {
            self.spawn_rough_floor(&mut app, &mut placed, k, wall)?;
        }
        let mut wet: Vec<WetGrain> = Vec::new();
        let mut set_sizes = Vec::with_capacity(self.grains.len());
        // the grains that start outside the domain: how many, and the first's key and name
        let mut outside: (usize, Option<(String, Vector, String)>) = (0, None);
        for (k, set) in self.grains.iter().enumerate() {
            if let Some(gap) = set.form_within {
                self.non_negative(&format!("grains[{k}].form_within"), gap)?;
                if !set.wet {
                    return Err(self.error(
                        format!("grains[{k}].form_within"),
                        format!("grains[{k}].wet is false: only wet grains form bridges"),
                    ));
                }
            }
            let key = format!("grains[{k}]");
            let material = self.material(
                &format!("{key}.material"),
                &app.resources.materials,
                &set.material,
            )?;
            let grains = self.fill(&key, &set.fill)?;
            if let Some(h) = set.glue_below {
                let at = format!("{key}.glue_below");
                if !h.is_finite() {
                    return Err(self.error(at, format!("must be finite, not {h}")));
                }
                if set.fixed || set.motion.is_some() {
                    return Err(self.error(
                        at,
                        "the set is fixed or kinematic as a whole: give `glue_below` alone",
                    ));
                }
            }
            let motion = match &set.motion {
                Some(_) if set.fixed => {
                    return Err(self.error(
                        format!("{key}.motion"),
                        format!(
                            "{key}.fixed is true: give `fixed` (at rest) or `motion`, not both"
                        ),
                    ));
                }
                Some(pieces) => Some(self.programme(&key, pieces)?),
                None => None,
            };
            if set.lock_rotation
                && let Some(turning) = motion
                    .iter()
                    .flatten()
                    .position(|p| p.angular_velocity != ANG_ZERO)
            {
                return Err(self.error(
                    format!("{key}.motion[{turning}].angular_velocity"),
                    format!("{key}.lock_rotation is true: a locked grain cannot turn"),
                ));
            }
            if placed.grains.len() + grains.len() > MAX_GRAINS {
                return Err(self.error(
                    key,
                    format!("more than {MAX_GRAINS} grains in all ({MAX_GRAINS_WHY})"),
                ));
            }
            for (g, &(position, radius, velocity)) in grains.iter().enumerate() {
                self.check_walls(&app, &key, position, radius)?;
                let at = || match set.fill {
                    FillSpec::List(_) => format!("{key}.fill.grains[{g}]"),
                    _ => format!("{key}.fill"),
                };
                if let Some(other) = placed.overlapping(position, radius) {
                    return Err(self.error(
                        at(),
                        format!("the grain at {position} (radius {radius}) overlaps {other}"),
                    ));
                }
                if self.domain.is_some_and(|d| !d.contains(position)) {
                    outside.0 += 1;
                    let name = format!("{key}'s grain {g}");
                    outside.1.get_or_insert_with(|| (at(), position, name));
                }
                placed.add(position, radius, format!("{key}'s grain {g}"));
                let spin = self.spin(&key, set, g, radius)?;
                let spec = GrainSpec {
                    position,
                    radius,
                    material,
                    velocity,
                };
                let grain = app.spawn_grain(spec);
                if set.wet {
                    app.make_wet(grain);
                }
                let components = &mut app.world;
                if set.lock_rotation {
                    components
                        .insert_one(grain, RotationLocked)
                        .expect("a live grain");
                }
                let glued = set.glue_below.is_some_and(|h| height(position) < h);
                if set.fixed || glued || motion.is_some() {
                    if velocity != Vector::ZERO || spin != ANG_ZERO {
                        let why = if set.fixed {
                            format!("{key}.fixed is true: a fixed grain has no velocity")
                        } else if glued {
                            format!("{key}.glue_below fixes it: a fixed grain has no velocity")
                        } else {
                            format!("{key}.motion gives the grains' velocities")
                        };
                        return Err(self.error(format!("{key}.fill.grains[{g}]"), why));
                    }
                    components.insert_one(grain, Fixed).expect("a live grain");
                }
                if let Some(pieces) = &motion {
                    let motion = Motion {
                        pieces: pieces.clone(),
                        remove_at: None,
                        remove_when_clear: false,
                    };
                    components.insert_one(grain, motion).expect("a live grain");
                }
                components
                    .insert_one(grain, AngularVelocity(spin))
                    .expect("a live grain");
                if set.wet {
                    wet.push(WetGrain {
                        entity: grain,
                        position,
                        radius,
                        form_within: set.form_within.unwrap_or(0.0),
                        at: [k, g],
                    });
                }
            }
            set_sizes.push(grains.len());
        }
        self.inside_domain(outside, set_sizes.iter().sum())?;
        self.initial_bridges(&mut app, &wet, &set_sizes)?;
        Ok(app)
    }

    /// Refuses grains that start outside the `[domain]`, which the first step would remove:
    /// `outside` holds how many of the `total` grains of the sets do, and the first's key,
    /// position and name.
    fn inside_domain(
        &self,
        outside: (usize, Option<(String, Vector, String)>),
        total: usize,
    ) -> Result<(), ScenarioError> {
        let (Some(domain), (count, Some((key, x, name)))) = (&self.domain, outside) else {
            return Ok(());
        };
        let axis = (0..DIM)
            .find(|&d| !(domain.min[d]..=domain.max[d]).contains(&x[d]))
            .unwrap_or(0);
        let side = if x[axis] < domain.min[axis] {
            format!("below domain.min[{axis}] = {}", domain.min[axis])
        } else {
            format!("beyond domain.max[{axis}] = {}", domain.max[axis])
        };
        if count == total {
            return Err(self.error(
                "domain",
                format!(
                    "every grain starts outside the domain, so the first step would remove \
                     them all: {name}, at {x}, is {side}"
                ),
            ));
        }
        Err(self.error(
            key,
            format!(
                "the grain at {x} starts outside the domain ({side}): the first step would \
                 remove it ({count} of the {total} grains start outside)"
            ),
        ))
    }

    /// The index in `wet` of the grain `at = [set, index]` of `[[bridges]]` entry `b`.
    fn bridge_end(
        &self,
        b: usize,
        at: [usize; 2],
        wet: &[WetGrain],
        set_sizes: &[usize],
    ) -> Result<u32, ScenarioError> {
        let key = format!("bridges[{b}].between");
        let [k, g] = at;
        let Some(&size) = set_sizes.get(k) else {
            let sets = set_sizes.len();
            return Err(self.error(key, format!("no grain set {k}: the file has {sets}")));
        };
        if g >= size {
            return Err(self.error(key, format!("grains[{k}] has {size} grains, no grain {g}")));
        }
        // the wet grains are in file order
        let found = wet.binary_search_by_key(&at, |w| w.at).map_err(|_| {
            self.error(
                key,
                format!("grains[{k}].wet is false: only wet grains form bridges"),
            )
        })?;
        Ok(found as u32)
    }

    /// Bridges the pairs of `wet` grains whose gap is at most the larger of their sets'
    /// `form_within`, above 0, and the pairs of `[[bridges]]`, sharing the liquid as bridges
    /// formed at the start of the run would.
    fn initial_bridges(
        &self,
        app: &mut App,
        wet: &[WetGrain],
        set_sizes: &[usize],
    ) -> Result<(), ScenarioError> {
        let reach = wet.iter().map(|w| w.form_within).fold(0.0, f64::max);
        let mut pairs = Vec::new();
        if reach > 0.0 {
            let positions: Vec<Vector> = wet.iter().map(|w| w.position).collect();
            let r_max = wet.iter().map(|w| w.radius).fold(0.0, f64::max);
            let mut grid = CellGrid::default();
            grid.build(&positions, 2.0 * r_max + reach);
            pairs = grid.pairs(&positions, |a, b| {
                let (a, b) = (&wet[a as usize], &wet[b as usize]);
                a.gap(b) <= a.form_within.max(b.form_within)
            });
        }
        // each pair of `[[bridges]]`, with its entry
        let mut listed = rustc_hash::FxHashMap::default();
        for (b, bridge) in self.bridges.iter().enumerate() {
            let [i, j] = bridge
                .between
                .map(|at| self.bridge_end(b, at, wet, set_sizes));
            let (i, j) = (i?, j?);
            if i == j {
                return Err(self.error(
                    format!("bridges[{b}].between"),
                    "a bridge joins two grains, not a grain to itself",
                ));
            }
            let pair = [i.min(j), i.max(j)];
            listed.entry(pair).or_insert(b);
            pairs.push(pair);
        }
        pairs.sort_unstable();
        pairs.dedup();
        if pairs.is_empty() {
            return Ok(());
        }
        let law = &app.resources.params.capillary;
        let wet_mass: f64 = wet
            .iter()
            .map(|w| {
                app.world
                    .get::<&Grain>(w.entity)
                    .expect("a live grain")
                    .mass
            })
            .sum();
        let volume = law.bond_volume(wet_mass, pairs.len());
        let d_rupture = law.rupture_distance(volume);
        let id = |e: Entity| *app.world.get::<&BodyId>(e).expect("a live grain");
        let mut bridges = Vec::with_capacity(pairs.len());
        for pair in pairs {
            let (a, b) = (&wet[pair[0] as usize], &wet[pair[1] as usize]);
            let gap = a.gap(b);
            if gap > d_rupture {
                let key = match listed.get(&pair) {
                    Some(b) => format!("bridges[{b}].between"),
                    None => {
                        let k = if a.form_within >= b.form_within {
                            a.at[0]
                        } else {
                            b.at[0]
                        };
                        format!("grains[{k}].form_within")
                    }
                };
                return Err(self.error(
                    key,
                    format!(
                        "a pair {gap:e} m apart is beyond the rupture distance of its bridge, \
                         {d_rupture:e} m: it would break at once"
                    ),
                ));
            }
            let (ends, ids) = match (id(a.entity), id(b.entity)) {
                (i, j) if i.0 < j.0 => ([a.entity, b.entity], [i, j]),
                (i, j) => ([b.entity, a.entity], [j, i]),
            };
            bridges.push(Bridge {
                a: ends[0],
                b: ends[1],
                ids,
                volume,
                d_rupture,
                formed_at: 0.0,
            });
        }
        bridges.sort_by_key(Bridge::key);
        for bridge in bridges {
            app.world.spawn((bridge,));
        }
        Ok(())
    }

    /// `(position, radius, velocity)` of each grain of a set.
    fn fill(
        &self,
        key: &str,
        fill: &FillSpec,
    ) -> Result<Vec<(Vector, f64, Vector)>, ScenarioError> {
        let key = format!("{key}.fill");
        let region = |min: Vector, max: Vector| -> Result<Region, ScenarioError> {
            let (min, max) = (
                self.finite(&format!("{key}.min"), min)?,
                self.finite(&format!("{key}.max"), max)?,
            );
            if (0..DIM).any(|d| max[d] <= min[d]) {
                return Err(
                    self.error(format!("{key}.max"), "must be above `min` along every axis")
                );
            }
            Ok(Region { min, max })
        };
        match fill {
            FillSpec::List(ListFill { grains }) if grains.is_empty() => {
                Err(self.error(format!("{key}.grains"), "lists no grain"))
            }
            FillSpec::List(ListFill { grains }) => grains
                .iter()
                .enumerate()
                .map(|(k, g)| {
                    let at = format!("{key}.grains[{k}]");
                    self.radius(&format!("{at}.radius"), g.radius)?;
                    let x = self.finite(&format!("{at}.position"), g.position)?;
                    let v = self.speed(&format!("{at}.velocity"), g.velocity)?;
                    Ok((x, g.radius, v))
                })
                .collect(),
            FillSpec::Random(RandomFill {
                min,
                max,
                count,
                radius,
                seed,
            }) => {
                let region = region(*min, *max)?;
                self.radius_range(&key, radius)?;
                self.count(&key, *count)?;
                let grains = random_fill(
                    region,
                    *count,
                    radius[0],
                    radius[1],
                    seed.unwrap_or(self.seed),
                )
                .map_err(|e| self.error(&key, e.to_string()))?;
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
            FillSpec::Deposit(DepositFill {
                base,
                width,
                within,
                count,
                radius,
                seed,
            }) => {
                let (base, width) = match (within, base, width) {
                    (Some(name), None, None) => self.enclosure_named(&key, name)?,
                    (None, Some(base), Some(width)) => (*base, *width),
                    (Some(_), _, _) => {
                        return Err(self.error(
                            format!("{key}.within"),
                            "give `within` or `base` and `width`, not both",
                        ));
                    }
                    (None, _, _) => {
                        return Err(self.error(
                            format!("{key}.base"),
                            "a deposit needs `base` and `width`, or `within` (a cylinder wall's name)",
                        ));
                    }
                };
                let base = self.finite(&format!("{key}.base"), base)?;
                self.positive(&format!("{key}.width"), width)?;
                self.radius_range(&key, radius)?;
                self.count(&key, *count)?;
                // a layer's drop sites are laid out whole: a row (2D) or a disc (3D) of them
                let sites = (width / (radius[0] + radius[1])).powi(DIM as i32 - 1);
                if sites > MAX_GRAINS as f64 {
                    let at = if within.is_some() { "within" } else { "width" };
                    return Err(self.error(
                        format!("{key}.{at}"),
                        format!(
                            "{width:e} m across holds about {sites:.1e} grains of {} to {} m a \
                             layer, more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})",
                            radius[0], radius[1]
                        ),
                    ));
                }
                let enclosure = Enclosure { base, width };
                let grains = deposit(
                    enclosure,
                    *count,
                    radius[0],
                    radius[1],
                    seed.unwrap_or(self.seed),
                )
                .ok_or_else(|| {
                    self.error(
                        format!("{key}.width"),
                        format!(
                            "{width} m is not wider than a grain of {} m",
                            2.0 * radius[1]
                        ),
                    )
                })?;
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
            FillSpec::Lattice(LatticeFill {
                min,
                max,
                radius,
                spacing,
            }) => {
                let region = region(*min, *max)?;
                self.radius(&format!("{key}.radius"), *radius)?;
                if !(spacing.is_finite() && *spacing >= 2.0 * radius) {
                    return Err(
                        self.error(format!("{key}.spacing"), "must be at least the diameter")
                    );
                }
                let sites = lattice_sites(region, *spacing);
                if sites > MAX_GRAINS as f64 {
                    return Err(self.error(
                        format!("{key}.spacing"),
                        format!("the box holds about {sites:e} sites, more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
                    ));
                }
                let grains = lattice_fill(region, *radius, *spacing);
                if grains.is_empty() {
                    return Err(self.error(
                        format!("{key}.max"),
                        format!("the box holds no grain of radius {radius} m"),
                    ));
                }
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
        }
    }

    /// Checks a fill's grain count.
    fn count(&self, key: &str, count: usize) -> Result<(), ScenarioError> {
        let key = format!("{key}.count");
        match count {
            0 => Err(self.error(key, "must be at least 1")),
            n if n > MAX_GRAINS => Err(self.error(
                key,
                format!("{n} is more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
            )),
            _ => Ok(()),
        }
    }

    /// Checks a grain's radius: positive, and not below [`MIN_RADIUS`].
    fn radius(&self, key: &str, r: f64) -> Result<(), ScenarioError> {
        self.positive(key, r)?;
        if r < MIN_RADIUS {
            return Err(self.error(
                key,
                format!(
                    "{r:e} m is smaller than a grain can be: at least {MIN_RADIUS:e} m (a \
                     nanometre)"
                ),
            ));
        }
        Ok(())
    }

    /// Checks a `[smallest, largest]` radius range.
    pub(super) fn radius_range(&self, key: &str, radius: &[f64; 2]) -> Result<(), ScenarioError> {
        self.radius(&format!("{key}.radius"), radius[0])?;
        self.radius(&format!("{key}.radius"), radius[1])?;
        if radius[1] < radius[0] {
            return Err(self.error(format!("{key}.radius"), "must be [smallest, largest]"));
        }
        Ok(())
    }
}

/// A wet grain of the file, for the bridges at the start.
struct WetGrain {
    entity: Entity,
    position: Vector,
    radius: f64,
    /// Its set's `form_within` (0 without).
    form_within: f64,
    /// `[set, index]`: its place in the file.
    at: [usize; 2],
}

impl WetGrain {
    /// The gap between the two grains (m).
    fn gap(&self, other: &WetGrain) -> f64 {
        self.position.distance(other.position) - self.radius - other.radius
    }
}

/// The grains placed so far, in a hash grid of cells as wide as the largest grain's diameter,
/// to refuse a listed grain that overlaps one of them.
#[derive(Default)]
pub(super) struct Placed {
    grains: Vec<(Vector, f64, String)>,
    /// Only grains added with the cell size that the largest radius so far gave.
    cells: rustc_hash::FxHashMap<[i64; DIM], Vec<u32>>,
    cell: f64,
}

impl Placed {
    /// The cell of `x`.
    fn cell_of(&self, x: Vector) -> [i64; DIM] {
        std::array::from_fn(|d| (x[d] / self.cell).floor() as i64)
    }

    pub(super) fn add(&mut self, x: Vector, r: f64, name: String) {
        if 2.0 * r > self.cell {
            // a larger grain: cells twice as wide, every grain again
            self.cell = 4.0 * r;
            self.cells.clear();
            for k in 0..self.grains.len() {
                let c = self.cell_of(self.grains[k].0);
                self.cells.entry(c).or_default().push(k as u32);
            }
        }
        let c = self.cell_of(x);
        self.cells
            .entry(c)
            .or_default()
            .push(self.grains.len() as u32);
        self.grains.push((x, r, name));
    }

    /// The name of a placed grain that `x`, of radius `r`, overlaps, if any.
    pub(super) fn overlapping(&self, x: Vector, r: f64) -> Option<&str> {
        if self.grains.is_empty() {
            return None;
        }
        // a grain wider than the cells reaches further
        let reach = ((2.0 * r / self.cell).ceil() as i64).max(1);
        let centre = self.cell_of(x);
        let offsets = (0..DIM).fold(vec![[0i64; DIM]], |acc, d| {
            acc.into_iter()
                .flat_map(|o| {
                    (-reach..=reach).map(move |k| {
                        let mut o = o;
                        o[d] = k;
                        o
                    })
                })
                .collect()
        });
        offsets.into_iter().find_map(|o| {
            // saturating: a grain placed absurdly far (a mutated file) lands in the last cell
            let c = std::array::from_fn(|d| centre[d].saturating_add(o[d]));
            self.cells.get(&c)?.iter().find_map(|&k| {
                let (y, s, name) = &self.grains[k as usize];
                (x.distance(*y) < (r + s) * (1.0 - START_OVERLAP_TOLERANCE))
                    .then_some(name.as_str())
            })
        })
    }
}
