//! Richefeu's capillary law f_c(g) against its closed form (model.md section 5): at contact,
//! at one decay length, just below the rupture distance and past it, for equal and unequal
//! radii, both decay exponents and two contact angles; and the scenario parameters.
mod common;

in_both_dims! {
    use talus::{BridgeVolume, CapillaryParams};

    /// Relative agreement to round-off.
    fn assert_close(got: f64, want: f64, what: &str) {
        assert!((got - want).abs() <= 1e-12 * want.abs(), "{what}: {got:e} != {want:e}");
    }

    #[test]
    fn force_follows_the_closed_form_up_to_rupture_and_vanishes_past_it() {
        let v = 1e-13;
        for (r_i, r_j) in [(3e-4, 3e-4), (3e-4, 1.5e-4), (1.5e-4, 2.7e-4)] {
            for decay_exponent in [-0.5, 0.5] {
                for contact_angle in [0.0, 0.4] {
                    let law = CapillaryParams { decay_exponent, contact_angle, ..CapillaryParams::default() };
                    let (f0, lambda, d) = richefeu(&law, r_i, r_j, v);
                    let case = format!("r {r_i:e} {r_j:e}, e {decay_exponent}, theta {contact_angle}");
                    assert!(lambda < d, "{case}: the decay length must lie inside the range");
                    let f = |g: f64| law.force(r_i, r_j, v, g);
                    assert_close(law.max_force(r_i, r_j), f0, &case);
                    assert_close(law.decay_length(r_i, r_j, v), lambda, &case);
                    assert_close(law.rupture_distance(v), d, &case);
                    assert_close(f(0.0), -f0, &format!("{case}, at contact"));
                    assert_close(f(-1e-6), -f0, &format!("{case}, overlapping"));
                    assert_close(f(lambda), -f0 / std::f64::consts::E, &format!("{case}, at lambda"));
                    let below = d * (1.0 - 1e-9);
                    assert_close(f(below), -f0 * (-below / lambda).exp(), &format!("{case}, below rupture"));
                    assert!(f(below) < 0.0);
                    assert_eq!(f(d * (1.0 + 1e-9)), 0.0, "{case}: past rupture");
                    assert_eq!(f(10.0 * d), 0.0, "{case}: far past rupture");
                }
            }
        }
    }

    #[test]
    fn the_two_decay_exponents_agree_only_for_equal_radii() {
        let v = 1e-13;
        let published = CapillaryParams::default();
        let printed = CapillaryParams { decay_exponent: 0.5, ..CapillaryParams::default() };
        let r = 3e-4;
        assert_close(printed.decay_length(r, r, v), published.decay_length(r, r, v), "equal radii");
        // h(r) = r^(+1/2) against r^(-1/2): a factor r between them
        let ratio = printed.decay_length(r, r / 2.0, v) / published.decay_length(r, r / 2.0, v);
        assert_close(ratio, 2.0, "radius ratio 2");
    }

    #[test]
    fn water_content_is_shared_evenly_over_the_bonds() {
        let w = 0.02;
        let wet = CapillaryParams { volume: BridgeVolume::WaterContent(w), ..CapillaryParams::default() };
        let mass = 3e-6;
        assert_close(wet.bond_volume(mass, 4), w * mass / 1000.0 / 4.0, "4 bonds");
        let fixed = CapillaryParams { volume: BridgeVolume::Absolute(1e-12), ..CapillaryParams::default() };
        assert_eq!(fixed.bond_volume(mass, 4), 1e-12);
    }

    #[test]
    fn parameters_have_the_documented_defaults_and_reject_unknown_keys() {
        let d = CapillaryParams::default();
        assert_eq!(d.surface_tension, 0.0728);
        assert_eq!(d.contact_angle, 0.0);
        assert_eq!(d.decay_exponent, -0.5);
        assert!(!d.wall_bridges);
        assert_eq!(d.volume, BridgeVolume::WaterContent(0.01));
        assert_eq!(Params::default().capillary, d);

        let p: CapillaryParams =
            serde_json::from_str(r#"{"surface_tension": 0.05, "volume": {"absolute": 2e-12}}"#).unwrap();
        assert_eq!(p.surface_tension, 0.05);
        assert_eq!(p.volume, BridgeVolume::Absolute(2e-12));
        assert_eq!(p.decay_exponent, d.decay_exponent, "missing keys take their defaults");
        let p: CapillaryParams = serde_json::from_str(r#"{"volume": {"water_content": 0.03}}"#).unwrap();
        assert_eq!(p.volume, BridgeVolume::WaterContent(0.03));
        assert!(serde_json::from_str::<CapillaryParams>(r#"{"surface_tenson": 0.05}"#).is_err());
    }
}
