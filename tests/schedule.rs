//! The schedule is data: systems are inserted, replaced, reordered and removed by name, and a
//! new experiment's system runs where it was put.
mod common;

in_both_dims! {
    use std::sync::{Arc, Mutex};

    #[test]
    fn systems_run_in_the_edited_order() {
        let mut app = app_with(0.4, Params::default());
        assert_eq!(
            app.schedule.names(),
            ["wall_lift", "lost_grains", "gather", "broad_phase", "capillary", "nscd_solve", "measure"]
        );
        let log = Arc::new(Mutex::new(Vec::new()));
        let before = log.clone();
        app.schedule
            .insert_before("gather", "first_probe", move |_, _| before.lock().unwrap().push("first"))
            .unwrap();
        let after = log.clone();
        app.schedule
            .insert_after("nscd_solve", "second_probe", move |_, res| {
                after.lock().unwrap().push(if res.contacts.is_empty() { "second" } else { "?" })
            })
            .unwrap();
        app.schedule.remove("measure").unwrap();
        let replaced = log.clone();
        app.schedule
            .replace("wall_lift", move |_, _| replaced.lock().unwrap().push("lift"))
            .unwrap();
        assert_eq!(
            app.schedule.names(),
            ["wall_lift", "lost_grains", "first_probe", "gather", "broad_phase", "capillary", "nscd_solve", "second_probe"]
        );
        app.step();
        app.step();
        assert_eq!(*log.lock().unwrap(), ["lift", "first", "second", "lift", "first", "second"]);
        let profiled: Vec<_> = app.resources.profile.systems.iter().map(|(n, _, calls)| (n.as_str(), *calls)).collect();
        assert_eq!(profiled[2], ("first_probe", 2));
    }

    #[test]
    fn editing_an_unknown_or_duplicate_system_fails() {
        let mut app = app_with(0.4, Params::default());
        assert!(app.schedule.remove("nope").is_err());
        assert!(app.schedule.insert_after("nope", "x", |_, _| {}).is_err());
        assert!(app.schedule.insert_after("measure", "broad_phase", |_, _| {}).is_err());
        assert!(app.schedule.replace("nope", |_, _| {}).is_err());
    }

    #[test]
    fn despawns_requested_by_a_system_apply_before_the_next() {
        let mut app = app_with(0.4, Params::default());
        add_floor(&mut app);
        app.spawn_grain(grain_at(1e-3 * UP, 3e-4));
        app.schedule
            .insert_before("gather", "sweeper", |world, res| {
                for (e, _) in world.query::<(talus::hecs::Entity, &talus::Grain)>().iter() {
                    res.commands.despawn(e);
                }
            })
            .unwrap();
        app.step();
        assert_eq!(app.grain_count(), 0);
        assert_eq!(app.resources.bodies.grains, 0, "the gathering saw the despawn");
    }

    #[test]
    fn the_bodies_are_gathered_whatever_replaces_the_broad_phase() {
        let mut app = app_with(0.4, Params::default());
        app.spawn_grain(grain_at(1e-3 * UP, 3e-4));
        app.schedule.replace("broad_phase", |_, res| res.candidates.clear()).unwrap();
        app.step();
        assert_eq!(app.resources.bodies.grains, 1);
        app.spawn_grain(grain_at(3e-3 * UP, 3e-4));
        app.step();
        assert_eq!(app.resources.bodies.grains, 2, "stale arrays");
    }
}
