//! A small wet 2D pile stands clearly steeper than the dry pile built from the same seed: the
//! capillary bridges hold the grains together where the dry grains flow out.

use std::path::Path;
use talus2d::scenario::Scenario;

/// 150 grains settled in a 4 mm box, then the box lifted at 5 cm/s (faster than the paper's
/// 1 cm/s, to keep the test short) until it has cleared the grains.
fn pile(wet: bool) -> talus2d::measure::Observables {
    let text = format!(
        r#"
dim = 2
seed = 3
duration = 0.7
dt = 1e-4
output_interval = 0.1
default_friction = 0.4

[capillary]
volume = {{ absolute = 5e-14 }}

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = {{ kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }}

[[wall]]
material = "sand"
shape = {{ kind = "cylinder", center = [0.0, 0.02], radius = 0.002, height = 0.04 }}
lift = {{ velocity = [0.0, 0.05], start = 0.2 }}

[[grains]]
material = "sand"
wet = {wet}
fill = {{ kind = "random", min = [-0.002, 0.0], max = [0.002, 0.012], count = 150, radius = [0.00015, 0.0003] }}
"#
    );
    let scenario = Scenario::parse(&text, Path::new("wet_pile.toml")).unwrap();
    let mut app = scenario.build().unwrap();
    app.run_until(scenario.duration);
    assert!(
        app.world.query::<&talus2d::Wall>().iter().count() == 1,
        "the box has not cleared the grains"
    );
    talus2d::systems::observables(&app.world, &app.resources)
}

#[test]
fn wet_pile_stands_steeper_than_dry() {
    let (dry, wet) = (pile(false), pile(true));
    // the pile's slenderness: height over runout (a steeper pile is taller and narrower)
    let aspect = |o: &talus2d::measure::Observables| o.height_m / o.runout_m;
    println!(
        "dry: height {:e} m runout {:e} m; wet: height {:e} m runout {:e} m",
        dry.height_m, dry.runout_m, wet.height_m, wet.runout_m
    );
    assert!(aspect(&dry).is_finite() && aspect(&wet).is_finite());
    assert!(
        aspect(&wet) > 1.5 * aspect(&dry),
        "wet {:.3} vs dry {:.3}",
        aspect(&wet),
        aspect(&dry)
    );
}
