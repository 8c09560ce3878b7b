//! The schedule is data: systems are inserted, replaced, reordered and removed by name, and a
//! new experiment's system runs where it was put.
mod common;

in_both_dims! {
    use std::sync::{Arc, Mutex};
    use talus::{Access, Data, ScheduleError};

    /// A system that moves or removes grains.
    const MOVES_GRAINS: Access = Access { reads: &[Data::Grains], writes: &[Data::Grains] };
    /// A probe of the last solve's contacts.
    const READS_CONTACTS: Access = Access { reads: &[Data::Contacts], writes: &[] };

    /// A system that shifts every grain by `dx` (m) along the first axis.
    fn shaker(dx: f64) -> impl FnMut(&mut talus::hecs::World, &mut talus::Resources) + Send {
        move |world, _| {
            for (x, _) in world.query_mut::<(&mut talus::Position, &talus::Grain)>() {
                x.0[0] += dx;
            }
        }
    }

    #[test]
    fn a_system_that_moves_grains_after_they_are_gathered_is_refused() {
        let mut app = app_with(0.4, Params::default());
        let refused = app.schedule.insert_after("gather", "shaker", MOVES_GRAINS, shaker(1e-3));
        let Err(error) = refused else { panic!("a stale order was accepted") };
        assert!(matches!(&error, ScheduleError::Stale { writer, copier, reader, .. }
            if writer == "shaker" && copier == "gather" && reader == "broad_phase"), "{error:?}");
        let message = error.to_string();
        assert!(message.contains("insert `shaker` before `gather`"), "{message}");
        assert!(!app.schedule.names().contains(&"shaker"), "the refused system is not kept");
        // nor in the place of a system it would leave stale copies after
        let replaced = app.schedule.replace("capillary", MOVES_GRAINS, shaker(1e-3));
        assert!(matches!(replaced, Err(ScheduleError::Stale { .. })));
        // a probe that only looks may go anywhere
        app.schedule.insert_after("gather", "probe", Access::NONE, |_, _| {}).unwrap();
    }

    #[test]
    fn a_system_that_moves_grains_before_they_are_gathered_is_seen_by_the_step() {
        let mut app = app_with(0.4, Params::default());
        let grain = app.spawn_grain(grain_at(1e-3 * UP, 3e-4));
        app.schedule.insert_before("gather", "shaker", MOVES_GRAINS, shaker(1e-3)).unwrap();
        app.step();
        // moved by the shaker, then copied: the solver's bodies and the world agree
        let x = app.world.get::<&talus::Position>(grain).unwrap().0;
        assert!((x[0] - 1e-3).abs() < 1e-12, "{x:?}");
        assert_eq!(app.resources.bodies.x[0][0], x[0]);
    }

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
            .insert_before("gather", "first_probe", Access::NONE, move |_, _| before.lock().unwrap().push("first"))
            .unwrap();
        let after = log.clone();
        app.schedule
            .insert_after("nscd_solve", "second_probe", READS_CONTACTS, move |_, res| {
                after.lock().unwrap().push(if res.contacts.is_empty() { "second" } else { "?" })
            })
            .unwrap();
        app.schedule.remove("measure").unwrap();
        let replaced = log.clone();
        app.schedule
            .replace("wall_lift", Access::NONE, move |_, _| replaced.lock().unwrap().push("lift"))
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
        assert!(app.schedule.insert_after("nope", "x", Access::NONE, |_, _| {}).is_err());
        assert!(app.schedule.insert_after("measure", "broad_phase", Access::NONE, |_, _| {}).is_err());
        assert!(app.schedule.replace("nope", Access::NONE, |_, _| {}).is_err());
    }

    #[test]
    fn despawns_requested_by_a_system_apply_before_the_next() {
        let mut app = app_with(0.4, Params::default());
        add_floor(&mut app);
        app.spawn_grain(grain_at(1e-3 * UP, 3e-4));
        app.schedule
            .insert_before("gather", "sweeper", MOVES_GRAINS, |world, res| {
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
        let clears = Access { reads: &[], writes: &[Data::Candidates] };
        app.schedule.replace("broad_phase", clears, |_, res| res.candidates.clear()).unwrap();
        app.step();
        assert_eq!(app.resources.bodies.grains, 1);
        app.spawn_grain(grain_at(3e-3 * UP, 3e-4));
        app.step();
        assert_eq!(app.resources.bodies.grains, 2, "stale arrays");
    }
}
