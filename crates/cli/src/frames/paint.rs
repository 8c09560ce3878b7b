//! What each colour mode draws: the grains' colours, the links between grains, the legend line
//! and the key.

use std::collections::HashMap;

use talus_render::{Key, Segment, palette};
use talus_snapshot::{GrainState, Snapshot};

use super::{ColorMode, Framing, to_f32};

/// Bands of a colour key.
const KEY_BANDS: usize = 32;

/// What a colour mode draws: a colour per grain, links between grains, and a line saying what
/// they show.
pub(super) struct Paint {
    pub(super) colors: Vec<[f32; 4]>,
    pub(super) links: Vec<Segment>,
    pub(super) legend: String,
    pub(super) key: Option<Key>,
}

impl Paint {
    /// What `mode` draws of `snapshot`, on the scales of the run's `framing`.
    pub(super) fn new(snapshot: &Snapshot, framing: &Framing, mode: ColorMode) -> Paint {
        match mode {
            ColorMode::Layer => Paint::layer(&snapshot.grains, framing),
            ColorMode::Speed => Paint::speed(&snapshot.grains, framing),
            ColorMode::Force => Paint::force(snapshot, framing),
            ColorMode::Bridges => Paint::bridges(snapshot, framing),
            ColorMode::Coordination => Paint::coordination(snapshot),
        }
    }

    /// [`ColorMode::Layer`]: each grain in the colour of its starting stratum.
    fn layer(grains: &[GrainState], framing: &Framing) -> Paint {
        Paint {
            colors: grains
                .iter()
                .map(|g| {
                    let h = g.origin[framing.up] - framing.bottom;
                    palette::strata((h / framing.layer).max(0.0) as usize)
                })
                .collect(),
            links: Vec::new(),
            legend: format!(
                "colour: initial layer ({:.1} mm strata)",
                1e3 * framing.layer
            ),
            key: None,
        }
    }

    /// [`ColorMode::Speed`]: viridis from rest to the run's speed scale.
    fn speed(grains: &[GrainState], framing: &Framing) -> Paint {
        Paint {
            colors: grains
                .iter()
                .map(|g| {
                    let speed = g.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
                    palette::viridis((speed / framing.speed) as f32)
                })
                .collect(),
            links: Vec::new(),
            legend: format!("colour: speed, 0 to {:.2} m/s", framing.speed),
            key: Some(Key::Colors {
                title: "speed (m/s)".into(),
                colors: viridis_bands(KEY_BANDS),
                ends: ["0".into(), format!("{:.2}", framing.speed)],
            }),
        }
    }

    /// [`ColorMode::Force`]: the contacts as segments as wide as their normal force says, over
    /// grains of one pale colour.
    fn force(snapshot: &Snapshot, framing: &Framing) -> Paint {
        let centres = Centres::new(&snapshot.grains);
        let color = palette::srgb(0x9b, 0x1c, 0x1c);
        let links = snapshot
            .contacts
            .iter()
            .filter_map(|c| {
                // A wall has no centre: its contacts end at the contact point.
                let a = if c.wall {
                    to_f32(c.point)
                } else {
                    centres.get(c.i)?
                };
                Some(Segment {
                    a,
                    b: centres.get(c.j)?,
                    width: force_width(c.normal_force, framing.force, framing.radius),
                    color,
                })
            })
            .collect();
        let lines = [0.5, 1.0, 2.0, 4.0].map(|f| {
            let force = f * framing.force;
            let width = f64::from(force_width(force, framing.force, framing.radius));
            ((width / framing.px) as f32, format!("{force:.1e}"))
        });
        Paint {
            colors: vec![palette::srgb(0xd8, 0xd4, 0xcc); snapshot.grains.len()],
            links,
            legend: "force network: width \u{221d} normal force".into(),
            key: Some(Key::Widths {
                title: "normal force (N)".into(),
                lines: lines.to_vec(),
                color,
            }),
        }
    }

    /// [`ColorMode::Bridges`]: wet grains blue, dry ones sand, the bridges as segments.
    fn bridges(snapshot: &Snapshot, framing: &Framing) -> Paint {
        let grains = &snapshot.grains;
        let centres = Centres::new(grains);
        let links: Vec<Segment> = snapshot
            .bridges
            .iter()
            .filter_map(|&[i, j]| {
                Some(Segment {
                    a: centres.get(i)?,
                    b: centres.get(j)?,
                    width: (0.4 * framing.radius) as f32,
                    color: palette::srgb(0x1f, 0x4e, 0x9c),
                })
            })
            .collect();
        let wet = grains.iter().filter(|g| g.wet).count();
        Paint {
            colors: grains
                .iter()
                .map(|g| {
                    if g.wet {
                        palette::srgb(0x7f, 0xa7, 0xd8)
                    } else {
                        palette::srgb(0xe8, 0xc9, 0x8a)
                    }
                })
                .collect(),
            legend: format!("{} capillary bridges, {wet} wet grains", links.len()),
            links,
            key: None,
        }
    }

    /// [`ColorMode::Coordination`]: viridis from no contact to the kissing number.
    fn coordination(snapshot: &Snapshot) -> Paint {
        let z = snapshot.coordination();
        // The most equal neighbours a grain can touch.
        let kissing = if snapshot.dim == 3 { 12 } else { 6 };
        Paint {
            colors: z
                .iter()
                .map(|&z| palette::viridis(z as f32 / kissing as f32))
                .collect(),
            links: Vec::new(),
            legend: format!("colour: force-carrying contacts per grain, 0 to {kissing}"),
            key: Some(Key::Colors {
                title: "contacts per grain".into(),
                colors: (0..=kissing)
                    .map(|z| palette::viridis(z as f32 / kissing as f32))
                    .collect(),
                ends: ["0".into(), kissing.to_string()],
            }),
        }
    }
}

/// The grains' centres by id, where the links between grains end.
struct Centres<'a> {
    grains: &'a [GrainState],
    index: HashMap<u32, usize>,
}

impl Centres<'_> {
    fn new(grains: &[GrainState]) -> Centres<'_> {
        let index = grains.iter().enumerate().map(|(k, g)| (g.id, k)).collect();
        Centres { grains, index }
    }

    /// The centre of the grain `id`, if it is in the snapshot.
    fn get(&self, id: u32) -> Option<[f32; 3]> {
        self.index
            .get(&id)
            .map(|&k| to_f32(self.grains[k].position))
    }
}

/// The width (m) of a contact segment carrying `force` where the scale is `scale`: half the
/// mean grain `radius` at the scale, in proportion up to four times it (two radii), so that a
/// single impact does not thin every other chain to nothing.
fn force_width(force: f64, scale: f64, radius: f64) -> f32 {
    (0.5 * radius * (force / scale).min(4.0)) as f32
}

/// The colours of viridis from 0 to 1 in `bands` steps, for a colour key.
fn viridis_bands(bands: usize) -> Vec<[f32; 4]> {
    let last = (bands - 1) as f32;
    (0..bands)
        .map(|k| palette::viridis(k as f32 / last))
        .collect()
}
