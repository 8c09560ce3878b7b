//! Bad scenario files are refused with an error that names the file and the key.

use std::path::Path;
use talus2d::scenario::Scenario;

const GOOD: &str = r#"
dim = 2
duration = 0.01
dt = 1e-4
output_interval = 0.005
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }

[[grains]]
material = "sand"
fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }
"#;

/// The error of building `text`, with `from` replaced by `to`.
fn error_of(from: &str, to: &str) -> String {
    assert!(
        GOOD.contains(from),
        "the test edits a line that exists: {from}"
    );
    let text = GOOD.replacen(from, to, 1);
    let file = Path::new("bad.toml");
    match Scenario::parse(&text, file).and_then(|s| s.build().map(|_| ())) {
        Ok(()) => panic!("accepted a bad scenario: {to}"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(error: &str, key: &str) {
    assert!(error.starts_with("bad.toml: "), "no file in: {error}");
    assert!(error.contains(key), "`{key}` not named in: {error}");
}

#[test]
fn the_good_scenario_builds() {
    let app = Scenario::parse(GOOD, Path::new("good.toml"))
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(app.grain_count(), 1);
}

/// Each table's settings are checked beside their type (`SolverParams::check`, ...), and the
/// error names the table and the key.
#[test]
fn settings_out_of_range_are_named_with_their_table() {
    let cases = [
        ("\n[solver]\ntheta = 0.2\n", "solver.theta"),
        (
            "\n[solver]\ndisplacement_tol = -1e-8\n",
            "solver.displacement_tol",
        ),
        ("\n[solver]\nmax_iter = 0\n", "solver.max_iter"),
        ("\n[settle]\nspeed = 0.0\n", "settle.speed"),
        (
            "\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, -1.0]\n",
            "domain.max",
        ),
        ("\n[measure]\nsectors = 0\n", "measure.sectors"),
        (
            "\n[capillary]\ncontact_angle = 3.0\n",
            "capillary.contact_angle",
        ),
    ];
    for (table, key) in cases {
        let at = "default_friction = 0.4\n";
        assert_names(&error_of(at, &format!("{at}{table}")), key);
    }
}

#[test]
fn unknown_key_is_named() {
    assert_names(&error_of("dt = 1e-4", "dtt = 1e-4"), "dtt");
}

#[test]
fn unknown_acceleration_is_named_with_the_choices() {
    let at = "default_friction = 0.4\n";
    let error = error_of(
        at,
        &format!("{at}\n[solver]\nacceleration = \"anderson\"\n"),
    );
    assert_names(&error, "acceleration");
    assert!(error.contains("nncg"), "the choices not given in: {error}");
}

#[test]
fn missing_key_is_named() {
    assert_names(&error_of("duration = 0.01\n", ""), "duration");
}

#[test]
fn wrong_type_is_named() {
    assert_names(&error_of("dt = 1e-4", "dt = \"fast\""), "dt");
}

#[test]
fn zero_radius_is_refused() {
    assert_names(
        &error_of("radius = 0.0003", "radius = 0.0"),
        "grains[0].fill.grains[0].radius",
    );
}

#[test]
fn non_positive_time_step_is_refused() {
    assert_names(&error_of("dt = 1e-4", "dt = -1e-4"), "dt");
    assert_names(&error_of("dt = 1e-4", "dt = 0.0"), "dt");
}

#[test]
fn negative_friction_is_refused() {
    assert_names(
        &error_of("default_friction = 0.4", "default_friction = -0.1"),
        "default_friction",
    );
}

#[test]
fn nan_is_refused() {
    assert_names(
        &error_of("density = 2650.0", "density = nan"),
        "material[0].density",
    );
    assert_names(
        &error_of("position = [0.0, 0.001]", "position = [nan, 0.001]"),
        "position",
    );
}

#[test]
fn unknown_material_is_named() {
    assert_names(
        &error_of("material = \"sand\"\nfill", "material = \"snad\"\nfill"),
        "grains[0].material",
    );
}

#[test]
fn grain_overlapping_a_wall_is_refused() {
    assert_names(
        &error_of("position = [0.0, 0.001]", "position = [0.0, 0.0001]"),
        "grains[0]",
    );
}

#[test]
fn wrong_dimension_is_refused() {
    assert_names(&error_of("dim = 2", "dim = 3"), "dim");
}

#[test]
fn capillary_section_is_read_and_checked() {
    let wet = GOOD.replace(
        "material = \"sand\"\nfill",
        "material = \"sand\"\nwet = true\nfill",
    ) + "\n[capillary]\nsurface_tension = 0.05\nvolume = { absolute = 1e-12 }\n";
    let scenario = Scenario::parse(&wet, Path::new("wet.toml")).unwrap();
    let app = scenario.build().unwrap();
    assert_eq!(app.resources.params.capillary.surface_tension, 0.05);
    assert_eq!(app.world.query::<&talus2d::Wet>().iter().count(), 1);
    let bad = wet.replace("surface_tension = 0.05", "surface_tension = -1.0");
    let error = Scenario::parse(&bad, Path::new("bad.toml")).and_then(|s| s.build().map(|_| ()));
    assert_names(&error.unwrap_err().to_string(), "capillary.surface_tension");
    let typo = wet.replace("surface_tension = 0.05", "surface_tensoin = 0.05");
    let error = Scenario::parse(&typo, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "surface_tensoin");
}

#[test]
fn expect_table_is_read_and_checked() {
    let expect = "\n[expect]\nheight_m = { value = 0.0006, tol = 1e-4 }\nangles_agree_deg = 3.0\n";
    let scenario = Scenario::parse(&(GOOD.to_owned() + expect), Path::new("e.toml")).unwrap();
    assert_eq!(
        scenario.expectations().unwrap(),
        [
            ("height_m", 0.0006, 1e-4),
            (talus2d::scenario::ANGLES_AGREE, 0.0, 3.0)
        ]
    );
    let typo = GOOD.to_owned() + &expect.replace("height_m", "hieght_m");
    let error = Scenario::parse(&typo, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "expect.hieght_m (line 21)");
    let untyped = GOOD.to_owned() + &expect.replace("tol = 1e-4", "tolerance = 1e-4");
    let error = Scenario::parse(&untyped, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "tolerance");
    let negative = GOOD.to_owned() + &expect.replace("tol = 1e-4", "tol = -1e-4");
    let error =
        Scenario::parse(&negative, Path::new("bad.toml")).and_then(|s| s.build().map(|_| ()));
    assert_names(&error.unwrap_err().to_string(), "expect.height_m.tol");
}

#[test]
fn negative_rolling_resistance_is_refused() {
    let default = "default_friction = 0.4\ndefault_rolling_resistance = -0.1";
    assert_names(
        &error_of("default_friction = 0.4", default),
        "default_rolling_resistance",
    );
    let pair = "[[friction]]\nbetween = [\"sand\", \"sand\"]\nmu = 0.4\nmu_r = -0.5\n\n[[wall]]";
    assert_names(&error_of("[[wall]]", pair), "friction[0].mu_r");
    let nan = "[[friction]]\nbetween = [\"sand\", \"sand\"]\nmu = 0.4\nmu_r = nan\n\n[[wall]]";
    assert_names(&error_of("[[wall]]", nan), "friction[0].mu_r");
}

/// The scenario with its one list grain replaced by `fill`.
fn with_fill(fill: &str) -> (&'static str, String) {
    (
        r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }"#,
        format!("fill = {fill}"),
    )
}

/// Inputs that ran, panicked or named no key before, each with the key its error must name
/// and a part of its message: the regression corpus of the reliability issue.
#[test]
fn nonsense_is_refused_with_its_key() {
    let random = |count: &str| {
        with_fill(&format!(
            r#"{{ kind = "random", min = [-0.001, 0.0], max = [0.001, 0.002], count = {count}, radius = [1e-4, 1e-4] }}"#
        ))
    };
    let cases: Vec<((&str, String), &str, &str)> = vec![
        (
            random("9223372036854775807"),
            "grains[0].fill.count",
            "more than 10000000 grains",
        ),
        (random("0"), "grains[0].fill.count", "at least 1"),
        (
            with_fill(
                r#"{ kind = "lattice", min = [-1e6, 0.0], max = [1e6, 1e6], radius = 1e-6, spacing = 2e-6 }"#,
            ),
            "grains[0].fill.spacing",
            "more than 10000000 grains",
        ),
        (
            with_fill(r#"{ kind = "list", grains = [] }"#),
            "grains[0].fill.grains",
            "lists no grain",
        ),
        (
            with_fill(
                r#"{ kind = "list", grains = [{ position = [0.0, 0.001], radius = 3e-4 }, { position = [1e-4, 0.001], radius = 3e-4 }] }"#,
            ),
            "grains[0].fill.grains[1]",
            "overlaps grains[0]'s grain 0",
        ),
        (
            ("duration = 0.01", "duration = 1e-5".into()),
            "duration",
            "shorter than one step",
        ),
        (
            ("density = 2650.0", "density = 1e-300".into()),
            "material[0].density",
            "not a material's density",
        ),
        (
            ("dim = 2", "dim = 2\ngravity = [0.0, -9.81, 0.0]".into()),
            "gravity (line 3)",
            "has 3 components but dim = 2 (line 2)",
        ),
        (
            ("dim = 2", "dim = 2\ngravity = [0.0, \"down\"]".into()),
            "gravity[1] (line 3)",
            "invalid type",
        ),
        (
            (
                r#"shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }"#,
                r#"shape = { kind = "segment", a = [0.0, 0.0], b = [0.0, 0.0] }"#.into(),
            ),
            "wall[0].shape.b",
            "two ends coincide",
        ),
        (
            (
                r#"shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }"#,
                r#"shape = { kind = "mesh", vertices = [], indices = [] }"#.into(),
            ),
            "wall[0].shape.indices",
            "at least one segment",
        ),
        (
            (
                "position = [0.0, 0.001], radius",
                "position = [0.0, 0.001], velocity = [-1e300, 0.0], radius".into(),
            ),
            "grains[0].fill.grains[0].velocity",
            "faster than 1000 m/s",
        ),
        (
            ("dt = 1e-4", "dt = 1e-4\ndt = 2e-4".into()),
            "dt (line 5)",
            "duplicate key `dt`, first set at line 4",
        ),
        (
            (
                "[[wall]]",
                "[solver]\ntol = 1e-4\n\n[solver]\ntol = 1e-3\n\n[[wall]]".into(),
            ),
            "solver (line 15)",
            "duplicate key `solver`, first set at line 12",
        ),
        (
            ("[[wall]]", "[domian]\nmin = [0.0, 0.0]\n\n[[wall]]".into()),
            "domian (line 12)",
            "did you mean `domain`?",
        ),
        (
            random("20.0"),
            "grains[0].fill.count (line 18)",
            "expected usize",
        ),
        (
            ("radius = 0.0003", "radius = \"big\"".into()),
            "grains[0].fill.grains[0].radius (line 18)",
            "expected f64",
        ),
        (
            with_fill(r#"{ kind = "lattice", min = [0.0, 0.0], max = [1.0, 1.0], radius = 1e-3 }"#),
            "grains[0].fill (line 18)",
            "missing field `spacing`",
        ),
        (
            (
                "normal = [0.0, 1.0] }",
                "normal = [0.0, 1.0], nromal = 1 }".into(),
            ),
            "wall[0].shape.nromal (line 14)",
            "did you mean `normal`?",
        ),
        (
            ("kind = \"list\"", "kind = \"lits\"".into()),
            "grains[0].fill.kind (line 18)",
            "did you mean `list`?",
        ),
    ];
    for ((from, to), key, message) in cases {
        let error = error_of(from, &to);
        assert_names(&error, key);
        assert!(error.contains(message), "`{message}` not in: {error}");
    }
    let no_grains = GOOD.split("[[grains]]").next().unwrap();
    let error = Scenario::parse(no_grains, Path::new("bad.toml"))
        .and_then(|s| s.build().map(|_| ()))
        .unwrap_err()
        .to_string();
    assert_names(&error, "grains: no grains");
}

#[test]
fn unusual_values_are_warned_of() {
    let good = Scenario::parse(GOOD, Path::new("good.toml")).unwrap();
    assert!(good.warnings().is_empty(), "{:?}", good.warnings());
    let floor = "[[wall]]\nmaterial = \"sand\"\nshape = { kind = \"plane\", point = [0.0, 0.0], normal = [0.0, 1.0] }\n";
    let unusual = GOOD
        .replace(floor, "")
        .replace("default_friction = 0.4", "default_friction = 1e9");
    let warnings = Scenario::parse(&unusual, Path::new("w.toml"))
        .unwrap()
        .warnings();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].starts_with("wall: no walls"), "{warnings:?}");
    assert!(
        warnings[1].starts_with("default_friction: 1000000000"),
        "{warnings:?}"
    );
}

#[test]
fn a_listed_grain_starts_turning_and_a_locked_set_never_turns() {
    let list =
        r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }"#;
    let spinning = r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003, angular_velocity = -2.5 }] }"#;
    let build = |text: &str| {
        Scenario::parse(text, Path::new("good.toml"))
            .unwrap()
            .build()
            .unwrap()
    };
    let spin_of = |app: &talus2d::App| {
        let mut q = app
            .world
            .query::<(&talus2d::Grain, &talus2d::AngularVelocity)>();
        q.iter().next().map(|(_, w)| w.0).unwrap()
    };
    let locked = |app: &talus2d::App| app.world.query::<&talus2d::RotationLocked>().iter().count();
    let app = build(&GOOD.replacen(list, spinning, 1));
    assert_eq!((spin_of(&app), locked(&app)), (-2.5, 0));
    let lock = "material = \"sand\"\nlock_rotation = true\nfill";
    let app = build(&GOOD.replacen("material = \"sand\"\nfill", lock, 1));
    assert_eq!((spin_of(&app), locked(&app)), (0.0, 1));
    // a locked grain given a spin, and a spin too fast for a grain
    let both = GOOD
        .replacen(list, spinning, 1)
        .replacen("material = \"sand\"\nfill", lock, 1);
    let error =
        match Scenario::parse(&both, Path::new("bad.toml")).and_then(|s| s.build().map(drop)) {
            Ok(()) => panic!("a locked grain was given a spin"),
            Err(e) => e.to_string(),
        };
    assert_names(&error, "grains[0].fill.grains[0].angular_velocity");
    assert!(error.contains("lock_rotation"), "{error}");
    let fast = spinning.replace("-2.5", "1e8");
    assert_names(
        &error_of(list, &fast),
        "grains[0].fill.grains[0].angular_velocity",
    );
    assert_names(
        &error_of(list, &spinning.replace("-2.5", "[1.0]")),
        "angular_velocity",
    );
}

#[test]
fn a_fixed_grain_given_a_velocity_is_refused() {
    let list =
        r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }"#;
    let moving = list.replace(
        "radius = 0.0003 }",
        "radius = 0.0003, velocity = [0.1, 0.0] }",
    );
    let text = GOOD.replacen(list, &moving, 1).replacen(
        "material = \"sand\"\nfill",
        "material = \"sand\"\nfixed = true\nfill",
        1,
    );
    let error =
        match Scenario::parse(&text, Path::new("bad.toml")).and_then(|s| s.build().map(drop)) {
            Ok(()) => panic!("a fixed grain was given a velocity"),
            Err(e) => e.to_string(),
        };
    assert_names(&error, "grains[0].fill.grains[0]");
    assert!(error.contains("fixed"), "{error}");
}

#[test]
fn a_kinematic_grain_set_is_refused_fixed_locked_turning_or_given_velocities() {
    let set = "material = \"sand\"\nfill";
    let motion = "motion = [{ start = 0.0, velocity = [0.01, 0.0] }]";
    let fixed = format!("material = \"sand\"\nfixed = true\n{motion}\nfill");
    let error = error_of(set, &fixed);
    assert_names(&error, "grains[0].motion");
    assert!(error.contains("not both"), "{error}");
    let turning = motion.replace(" }]", ", angular_velocity = 1.0 }]");
    let locked = format!("material = \"sand\"\nlock_rotation = true\n{turning}\nfill");
    assert_names(
        &error_of(set, &locked),
        "grains[0].motion[0].angular_velocity",
    );
    let overlapping = "motion = [{ start = 0.0, end = 0.2 }, { start = 0.1 }]";
    assert_names(
        &error_of(set, &format!("material = \"sand\"\n{overlapping}\nfill")),
        "grains[0].motion[1].start",
    );
    let list = "radius = 0.0003 }";
    let text = GOOD
        .replacen(list, "radius = 0.0003, velocity = [0.1, 0.0] }", 1)
        .replacen(set, &format!("material = \"sand\"\n{motion}\nfill"), 1);
    let error = Scenario::parse(&text, Path::new("bad.toml"))
        .and_then(|s| s.build().map(drop))
        .unwrap_err()
        .to_string();
    assert_names(&error, "grains[0].fill.grains[0]");
    assert!(error.contains("motion gives"), "{error}");
}

#[test]
fn a_rough_floor_is_refused_off_a_box_or_under_a_grain() {
    let plane = r#"shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }"#;
    let rough = |r: &str| format!("rough_floor = {{ radius = {r} }}");
    let on_plane = format!("{plane}\n{}", rough("[0.0003, 0.0003]"));
    assert_names(&error_of(plane, &on_plane), "wall[0].rough_floor");
    let floor = r#"shape = { kind = "box", center = [0.0, -0.001], half_extents = [0.01, 0.001] }"#;
    let inverted = format!("{floor}\n{}", rough("[0.0003, 0.0001]"));
    assert_names(&error_of(plane, &inverted), "wall[0].rough_floor.radius");
    let under = format!("{floor}\n{}", rough("[0.0005, 0.0005]"));
    let error = error_of(plane, &under);
    assert_names(&error, "grains[0].fill.grains[0]");
    assert!(error.contains("wall[0].rough_floor's grain"), "{error}");
    // a second floor whose layer meets the first's
    let lined = format!("{floor}\n{}", rough("[0.0003, 0.0003]"));
    let twice = format!("{lined}\n\n[[wall]]\nmaterial = \"sand\"\n{lined}");
    let error = error_of(plane, &twice);
    assert_names(&error, "wall[1].rough_floor");
    assert!(
        error.contains("overlaps wall[0].rough_floor's grain"),
        "{error}"
    );
}

#[test]
fn a_bridge_between_grains_that_are_not_there_not_wet_or_too_far_is_refused() {
    let one =
        r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }"#;
    let two = r#"fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }, { position = [0.003, 0.001], radius = 0.0003 }] }"#;
    let with = |wet: bool, between: &str| {
        let set = if wet {
            format!("wet = true\n{two}")
        } else {
            two.to_string()
        };
        format!("{set}\n\n[[bridges]]\nbetween = {between}")
    };
    let cases = [
        (with(true, "[[1, 0], [0, 0]]"), "no grain set 1"),
        (with(true, "[[0, 0], [0, 2]]"), "no grain 2"),
        (with(true, "[[0, 1], [0, 1]]"), "not a grain to itself"),
        (with(false, "[[0, 0], [0, 1]]"), "only wet grains"),
        // 2.4 mm apart: far beyond the rupture distance
        (
            with(true, "[[0, 0], [0, 1]]"),
            "beyond the rupture distance of its bridge, ",
        ),
    ];
    for (to, message) in cases {
        let error = error_of(one, &to);
        assert_names(&error, "bridges[0].between");
        assert!(error.contains(message), "{message:?} not in {error}");
    }
}

#[test]
fn form_within_is_refused_on_dry_grains_and_when_negative() {
    let dry = "material = \"sand\"\nform_within = 1e-5\nfill";
    assert_names(
        &error_of("material = \"sand\"\nfill", dry),
        "grains[0].form_within",
    );
    let negative = "material = \"sand\"\nwet = true\nform_within = -1e-5\nfill";
    assert_names(
        &error_of("material = \"sand\"\nfill", negative),
        "grains[0].form_within",
    );
}

/// A deposit `within` a named cylinder wall fills it as `base` and `width` written by hand do,
/// and a missing, wrong or doubled name is refused with its key.
#[test]
fn a_deposit_within_a_named_enclosure_fills_it() {
    let preset = include_str!("../assets/scenarios/quick-2d-dry.toml");
    let named = r#"within = "enclosure","#;
    assert!(preset.contains(named) && preset.contains("name = \"enclosure\"\n"));
    let positions = |text: &str| -> Result<Vec<[f64; 2]>, String> {
        let app = Scenario::parse(text, Path::new("bad.toml"))
            .and_then(|s| s.build())
            .map_err(|e| e.to_string())?;
        let mut grains: Vec<(u32, [f64; 2])> = app
            .world
            .query::<(&talus2d::BodyId, &talus2d::Grain, &talus2d::Position)>()
            .iter()
            .map(|(id, _, x)| (id.0, x.0.to_array()))
            .collect();
        grains.sort_by_key(|g| g.0);
        Ok(grains.into_iter().map(|g| g.1).collect())
    };
    let by_hand = preset.replacen(named, "base = [0.0, 0.0], width = 0.04,", 1);
    assert_eq!(positions(preset).unwrap(), positions(&by_hand).unwrap());
    let fill = |within: &str| preset.replacen(named, within, 1);
    let missing = positions(&fill(r#"within = "walls","#)).unwrap_err();
    assert_names(&missing, "grains[0].fill.within");
    assert!(missing.contains("\"walls\""), "{missing}");
    let both = fill(r#"within = "enclosure", width = 0.04,"#);
    assert_names(&positions(&both).unwrap_err(), "grains[0].fill.within");
    assert_names(&positions(&fill("")).unwrap_err(), "grains[0].fill.base");
    let floor = preset.replacen("name = \"enclosure\"\n", "", 1).replacen(
        "[[wall]]",
        "[[wall]]\nname = \"enclosure\"",
        1,
    );
    let error = positions(&floor).unwrap_err();
    assert_names(&error, "grains[0].fill.within");
    assert!(error.contains("not a `cylinder`"), "{error}");
}

/// The quick 2D preset, the one a new user copies first.
const PRESET: &str = include_str!("../assets/scenarios/quick-2d-dry.toml");

/// The error of building `text` (as `bad.toml`) in the 2D build.
fn error_of_text(text: &str) -> String {
    match Scenario::parse(text, Path::new("bad.toml")).and_then(|s| s.build().map(drop)) {
        Ok(()) => panic!("accepted a bad scenario:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// A radius of 1e-300 m made the preset's deposit lay out a layer of 1e298 drop sites (an
/// allocation that aborted the process without a word): a radius below a nanometre is
/// refused, and so is a deposit whose layer holds more grains than a scenario may.
#[test]
fn a_radius_below_a_nanometre_or_a_layer_of_too_many_grains_is_refused() {
    let deposit = "radius = [0.00015, 0.0003]";
    assert!(PRESET.contains(deposit));
    let error = error_of_text(&PRESET.replacen(deposit, "radius = [1e-300, 1e-300]", 1));
    assert_names(&error, "grains[0].fill.radius");
    assert!(
        error.contains("1e-300 m is smaller than a grain can be: at least 1e-9 m"),
        "{error}"
    );
    let error = error_of("radius = 0.0003", "radius = 5e-10");
    assert_names(&error, "grains[0].fill.grains[0].radius");
    assert!(error.contains("smaller than a grain can be"), "{error}");
    // a nanometre is a grain, but not four centimetres of them in one layer
    let error = error_of_text(&PRESET.replacen(deposit, "radius = [1e-9, 1e-9]", 1));
    assert_names(&error, "grains[0].fill.within");
    assert!(error.contains("more than 10000000 grains"), "{error}");
    let wide = PRESET.replacen(
        r#"within = "enclosure","#,
        "base = [0.0, 0.0], width = 1e300,",
        1,
    );
    let error = error_of_text(&wide);
    assert_names(&error, "grains[0].fill.width");
    assert!(error.contains("1e300 m across holds about"), "{error}");
}

/// A domain that no grain starts in ran to its end without a word, every grain removed at the
/// first step; one that leaves some grains out is refused at the first of them.
#[test]
fn grains_starting_outside_the_domain_are_refused() {
    let at = "default_friction = 0.4\n";
    let above = format!("{at}\n[domain]\nmin = [-1.0, 0.5]\nmax = [1.0, 1.0]\n");
    let error = error_of(at, &above);
    assert_names(&error, "bad.toml: domain: ");
    assert!(
        error.contains("every grain starts outside the domain")
            && error.contains("grains[0]'s grain 0, at [0, 0.001], is below domain.min[1] = 0.5"),
        "{error}"
    );
    let two = r#"grains = [{ position = [0.0, 0.001], radius = 0.0003 }, { position = [0.005, 0.001], radius = 0.0003 }]"#;
    let narrow = format!("{at}\n[domain]\nmin = [-1.0, -1.0]\nmax = [0.001, 1.0]\n");
    let text = GOOD.replacen(at, &narrow, 1).replacen(
        r#"grains = [{ position = [0.0, 0.001], radius = 0.0003 }]"#,
        two,
        1,
    );
    let error = error_of_text(&text);
    assert_names(&error, "grains[0].fill.grains[1]");
    assert!(
        error.contains("starts outside the domain (beyond domain.max[0] = 0.001)"),
        "{error}"
    );
    // the preset's deposit, its domain moved above it
    let preset = PRESET.replacen("min = [-0.2, -0.01]", "min = [-0.2, 0.5]", 1);
    assert_names(
        &error_of_text(&preset),
        "bad.toml: domain: every grain starts outside",
    );
}

/// A listed grain centred on the floor's surface, half in the wall, has no contact normal: it
/// was taken for clear of the wall and ran on; so was a grain on an enclosure's axis wider
/// than the enclosure.
#[test]
fn a_grain_centred_on_a_wall_or_wider_than_its_enclosure_is_refused() {
    let error = error_of("position = [0.0, 0.001]", "position = [0.0, 0.0]");
    assert_names(&error, "grains[0]");
    assert!(
        error.contains("the grain at [0, 0] (radius 0.0003) overlaps a wall by 3e-4 m"),
        "{error}"
    );
    let list =
        r#"fill = { kind = "list", grains = [{ position = [0.0, 0.015], radius = 0.0003 }] }"#;
    let listed = PRESET.replacen(
        r#"fill = { kind = "deposit", within = "enclosure", count = 2000, radius = [0.00015, 0.0003] }"#,
        list,
        1,
    );
    assert!(listed.contains(list));
    let on_floor = listed.replacen("position = [0.0, 0.015]", "position = [0.0, 0.0]", 1);
    let error = error_of_text(&on_floor);
    assert_names(
        &error,
        "grains[0]: the grain at [0, 0] (radius 0.0003) overlaps a wall",
    );
    // on the axis of the enclosure, 40 mm wide, clear of the floor: 55 mm wide
    let wide = listed.replacen(
        "[0.0, 0.015], radius = 0.0003 }",
        "[0.0, 0.03], radius = 0.0275 }",
        1,
    );
    assert_ne!(wide, listed);
    let error = error_of_text(&wide);
    assert_names(
        &error,
        "grains[0]: the grain at [0, 0.03] (radius 0.0275) overlaps a wall by 7.5",
    );
}

/// `dim = 3` on a 2D file is read by the 3D build, which found the first vector too short:
/// the error says that the dimension and the vectors disagree, naming `dim` and its line.
#[test]
fn a_dimension_that_disagrees_with_the_vectors_is_named() {
    let text = GOOD.replacen("dim = 2", "dim = 3", 1);
    let error = talus3d::scenario::Scenario::parse(&text, Path::new("bad.toml"))
        .map(drop)
        .unwrap_err()
        .to_string();
    assert!(error.starts_with("bad.toml: "), "{error}");
    assert!(
        error.contains(
            "has 2 components but dim = 3 (line 2): the dimension and the vectors disagree"
        ),
        "{error}"
    );
    // the 3D preset made 2D, in the 2D build
    let three =
        include_str!("../assets/scenarios/quick-3d-dry.toml").replacen("dim = 3", "dim = 2", 1);
    let error = Scenario::parse(&three, Path::new("bad.toml"))
        .map(drop)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("has 3 components but dim = 2 (line "),
        "{error}"
    );
    // the file of the other dimension read by this build (the command line never does)
    let error = Scenario::parse(
        &three.replacen("dim = 2", "dim = 3", 1),
        Path::new("bad.toml"),
    )
    .map(drop)
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("has 3 components but this is the 2D build"),
        "{error}"
    );
}

/// A file that is not UTF-8 was refused with "stream did not contain valid UTF-8": the error
/// names the file, the line and the column, read in-process and by the `talus` binary.
#[test]
fn a_file_that_is_not_utf8_is_refused_at_its_line() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenario-errors-utf8");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("latin1.toml");
    let comment = "# kg/m^3, quartz";
    assert!(PRESET.contains(comment));
    let at = PRESET.find(comment).unwrap() + comment.len();
    let line = PRESET[..at].matches('\n').count() + 1;
    // the column of the byte after `at`, counted from 1
    let column = at + 1 - PRESET[..at].rfind('\n').unwrap();
    // "quartz é" in Latin-1
    let bytes = [&PRESET.as_bytes()[..at], b" \xe9", &PRESET.as_bytes()[at..]].concat();
    std::fs::write(&file, bytes).unwrap();
    let expected = format!(
        "{}: (document) (line {line}): byte 0xe9 at column {column} is not UTF-8",
        file.display(),
    );
    let error = Scenario::load(&file).map(drop).unwrap_err().to_string();
    assert!(error.starts_with(&expected), "{expected:?} not in: {error}");
    let out = dir.join("run");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_talus"))
        .arg("run")
        .arg(&file)
        .args(["--no-render", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("error: {expected}")), "{stderr}");
    assert!(!out.exists());
}
