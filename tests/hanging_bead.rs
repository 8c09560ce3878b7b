//! A wet bead can start hanging at a gap: `form_within` on its grain set bridges it at the
//! start to the fixed wet grain above it, 0.1 mm away (within the bridge's rupture distance).
//! The bridge pulls it up against its weight into contact, where it hangs at rest, the pair's
//! normal impulse (contact and cohesion together) holding its weight: `r_n = -m g dt`.
//! A `[[bridges]]` entry between the two grains does the same. Without either no bridge forms
//! at a gap, and the bead falls.
mod common;

in_both_dims! {
    use std::path::Path;

    const R: f64 = 3e-4;

    /// A point on the vertical axis, at height `up`.
    fn v(up: f64) -> String {
        if DIM == 2 { format!("[0.0, {up}]") } else { format!("[0.0, 0.0, {up}]") }
    }

    /// The scenario: the fixed wet grain at 10 mm, the wet bead 0.1 mm under it; `bead` is
    /// the bead's set's last line.
    fn scenario(bead: &str) -> talus::App {
        let text = scenario_head(0.1, 0.05, -G * UP, 0.4) + &format!(
            r#"
[capillary]
surface_tension = 0.0728
volume = {{ water_content = 0.01 }}

[[grains]]
material = "sand"
wet = true
fixed = true
fill = {{ kind = "list", grains = [{{ position = {above}, radius = {R} }}] }}

[[grains]]
material = "sand"
wet = true
fill = {{ kind = "list", grains = [{{ position = {below}, radius = {R} }}] }}
{bead}
"#,
            above = v(0.01),
            below = v(0.01 - 2.0 * R - 1e-4),
        );
        talus::scenario::Scenario::parse(&text, Path::new("bead.toml")).unwrap().build().unwrap()
    }

    /// The bead's height after `steps` steps.
    fn bead_after(app: &mut talus::App, steps: usize) -> f64 {
        for _ in 0..steps {
            app.step();
        }
        let mut q = app.world.query::<(&talus::Grain, &talus::Position)>().without::<&talus::Fixed>();
        q.iter().next().map(|(_, x)| x.0.dot(UP)).unwrap()
    }

    #[test]
    fn a_bead_bridged_at_a_gap_is_pulled_up_and_hangs() {
        for bridged in ["form_within = 1.5e-4", "[[bridges]]\nbetween = [[1, 0], [0, 0]]"] {
            hangs(scenario(bridged));
        }
    }

    fn hangs(mut app: talus::App) {
        assert_eq!(app.world.query::<&talus::Bridge>().iter().count(), 1);
        let hanging = bead_after(&mut app, 500);
        // in contact, 2R under the fixed grain's centre
        assert!((hanging - (0.01 - 2.0 * R)).abs() < 1e-3 * R, "{hanging}");
        assert!((bead_after(&mut app, 500) - hanging).abs() < 1e-9, "the bead moves");
        let mass = app.world.query::<&talus::Grain>().iter().next().unwrap().mass;
        let dt = app.resources.params.dt;
        let r_n: Vec<f64> = app.resources.contacts.iter().map(|c| c.impulse.r_n).collect();
        assert_eq!(r_n.len(), 1, "{r_n:?}");
        let expected = -mass * G * dt;
        assert!((r_n[0] - expected).abs() < 1e-6 * expected.abs(), "{}, expected {expected}", r_n[0]);
    }

    #[test]
    fn without_form_within_the_bead_falls() {
        let mut app = scenario("");
        assert_eq!(app.world.query::<&talus::Bridge>().iter().count(), 0);
        let start = 0.01 - 2.0 * R - 1e-4;
        assert!(bead_after(&mut app, 200) < start - 1e-3, "the bead did not fall");
    }
}
