//! A beam added during a run (healing, docs/model.md §4) is stress-free when created
//! (docs/experiments.md, Validation, Breaking and fragments: "a healed beam is stress-free when
//! created").

use glam::{DQuat, DVec3};
use shatter_3d::beam::{BeamStiffness, BendingCoefficients, beam_loads};
use shatter_3d::contact::{ContactLaw, effective_modulus};
use shatter_3d::solid::{InitialParticles, NewBeam, Solid, StepParams};
use shatter_core::breaking::BreakRule;
use shatter_core::integrator::Scheme;

#[test]
fn a_beam_added_in_a_deformed_state_carries_no_load() {
    let r = 0.25e-3;
    let l0 = 0.5e-3;
    let stiffness =
        BeamStiffness::circular(6e9, 6e9, 0.5e-3, l0, BendingCoefficients::HALF_STIFFNESS);
    let beam = |ends| NewBeam {
        ends,
        stiffness,
        strain_threshold: f64::INFINITY,
        theta_threshold: f64::INFINITY,
    };
    // Three particles in a row; 0–1 bonded, 1–2 not (yet). Spin and stretch the
    // pair so that particle 2 arrives rotated and at an arbitrary distance.
    let mut s = Solid::new(
        InitialParticles {
            positions: vec![
                DVec3::ZERO,
                DVec3::new(l0, 0.0, 0.0),
                DVec3::new(2.0 * l0, 0.0, 0.0),
            ],
            velocities: vec![
                DVec3::ZERO,
                DVec3::new(0.0, 0.5, 0.0),
                DVec3::new(0.3, -0.2, 0.1),
            ],
            radii: vec![r, r, r],
            density: 3000.0,
        },
        Scheme::Gear6,
        0.05e-3,
        vec![beam([0, 1])],
        StepParams {
            dt: 1e-9,
            rule: BreakRule::Plastic,
            e_star: effective_modulus(3e9, 0.2, 3e9, 0.2),
            law: ContactLaw {
                normal_damping: 0.0,
                tangential_damping: 0.0,
                friction_coefficient: 1.0,
                friction: true,
            },
            plate: None,
        },
    );
    s.particles
        .rotation
        .set_velocity(2, DVec3::new(1e4, -3e4, 2e4));
    for _ in 0..500 {
        s.step();
    }
    assert!(s.particles.orientation[2].angle_between(DQuat::IDENTITY) > 1e-3);
    s.add_beam(beam([1, 2]));
    assert_eq!(s.beams.len(), 2);
    // The new beam's loads in the state it was created in (rest state =
    // creation state, docs/model.md §4): zero to round-off.
    let p = &s.particles;
    let loads = beam_loads(
        &s.beams.rest[1],
        &s.beams.stiffness[1],
        p.translation.x[1],
        p.translation.x[2],
        p.orientation[1],
        p.orientation[2],
    );
    assert!(loads.strain.abs() < 1e-13, "strain {}", loads.strain);
    assert!(
        loads.theta_i.length() < 1e-13 && loads.theta_j.length() < 1e-13,
        "{loads:?}"
    );
    assert!(loads.twist.abs() < 1e-13);
    assert!(
        loads.force_j.length() < 1e-13 * stiffness.axial,
        "{loads:?}"
    );
    // And the old beam is unaffected: it is still loaded by the motion.
    assert!(s.beams.state[0].theta_i > 1e-5, "{:?}", s.beams.state[0]);
}

mod pressed_pairs {
    //! Healing in the time step (docs/model.md §4): a pair pressed for t_h gets
    //! a stress-free beam, the clock survives neighbour-list rebuilds and is
    //! reset when the contact opens, a healed beam breaks by the same rule,
    //! and t_h = ∞ leaves a run byte for byte as without healing.

    use glam::DVec3;
    use shatter_3d::beam::{BeamMaterial, BendingCoefficients, CoefficientLaw, beam_loads};
    use shatter_3d::bonds::bond_pairs;
    use shatter_3d::config::ImpactConfig;
    use shatter_3d::contact::{ContactLaw, effective_modulus};
    use shatter_3d::impact::{Impact, packing_params};
    use shatter_3d::packing::bimodal_sphere_packing;
    use shatter_3d::solid::{Healing, InitialParticles, Solid, StepParams, healing_steps};
    use shatter_core::breaking::{BreakRule, Thresholds, breaking_index};
    use shatter_core::integrator::Scheme;
    use shatter_core::rng::Streams;

    const R: f64 = 0.25e-3;
    const DT: f64 = 1e-9;
    const MATERIAL: BeamMaterial = BeamMaterial {
        youngs_modulus: 6e9,
        shear_modulus: 2.5e9,
        diameter: 0.5e-3,
        law: CoefficientLaw::Fixed(BendingCoefficients::HALF_STIFFNESS),
    };

    /// Two unbonded particles along x that overlap by `overlap`, and a third
    /// far away; particles 0 and 1 are moved at ∓`speed` along x (a
    /// loading machine), so that they are pressed together from the first
    /// step while speed ≥ 0.
    fn pressed_pair(overlap: f64, speed: f64, healing_time: f64, strain_th: f64) -> Solid {
        let mut s = Solid::new(
            InitialParticles {
                positions: vec![
                    DVec3::ZERO,
                    DVec3::new(2.0 * R - overlap, 0.0, 0.0),
                    DVec3::new(0.0, 10.0 * R, 0.0),
                ],
                velocities: vec![DVec3::ZERO; 3],
                radii: vec![R; 3],
                density: 3000.0,
            },
            Scheme::Gear6,
            0.05e-3,
            Vec::new(),
            StepParams {
                dt: DT,
                rule: BreakRule::Plastic,
                e_star: effective_modulus(3e9, 0.2, 3e9, 0.2),
                law: ContactLaw {
                    normal_damping: 0.0,
                    tangential_damping: 0.0,
                    friction_coefficient: 0.5,
                    friction: true,
                },
                plate: None,
            },
        );
        s.set_healing(Healing {
            time: healing_time,
            material: MATERIAL,
            thresholds: Thresholds::Fixed {
                strain: strain_th,
                theta: 1.0,
            },
            rng: Streams::new(1).stream("healing"),
        });
        approach(&mut s, speed);
        s
    }

    /// Moves particles 0 and 1 towards each other at `speed` each (apart if negative).
    fn approach(s: &mut Solid, speed: f64) {
        s.set_prescribed(0, DVec3::new(speed, 0.0, 0.0));
        s.set_prescribed(1, DVec3::new(-speed, 0.0, 0.0));
    }

    fn overlap(s: &Solid) -> f64 {
        let x = &s.particles.translation.x;
        2.0 * R - x[0].distance(x[1])
    }

    /// Steps until the first heal event; returns its step.
    fn step_until_healed(s: &mut Solid, limit: u64) -> u64 {
        for _ in 0..limit {
            s.step();
            if let Some(h) = s.heal_events().first() {
                return h.step;
            }
        }
        panic!("no heal in {limit} steps");
    }

    #[test]
    fn the_number_of_healing_steps_is_the_ceiling_of_th_over_dt() {
        assert_eq!(
            healing_steps(0.0, DT),
            1,
            "t_h = 0 heals in the first pressed step"
        );
        assert_eq!(healing_steps(10.0 * DT, DT), 10);
        assert_eq!(healing_steps(10.5 * DT, DT), 11);
        assert_eq!(healing_steps(f64::INFINITY, DT), u32::MAX);
    }

    #[test]
    fn a_pressed_pair_heals_after_th_and_not_before_into_a_stress_free_beam() {
        let mut s = pressed_pair(1e-7, 0.01, 50.0 * DT, 0.02);
        for step in 1..50 {
            s.step();
            assert!(
                s.heal_events().is_empty(),
                "healed at step {step}, before t_h = 50 dt"
            );
            assert_eq!(s.beams.len(), 0);
        }
        s.step();
        let h = *s.heal_events().first().expect("heals at step 50 = t_h/dt");
        assert_eq!((h.step, h.i, h.j, h.beam), (50, 0, 1, 0));
        assert_eq!(s.healed(), 1);
        assert_eq!(s.beams.len(), 1);
        assert!(s.beams.intact[0]);
        // Thresholds from the run's distribution.
        assert_eq!(s.beams.strain_threshold[0], 0.02);
        // Rest state = the state at creation: no load in that state.
        let p = &s.particles;
        let loads = beam_loads(
            &s.beams.rest[0],
            &s.beams.stiffness[0],
            p.translation.x[0],
            p.translation.x[1],
            p.orientation[0],
            p.orientation[1],
        );
        assert!(loads.strain.abs() < 1e-13, "{loads:?}");
        assert!(loads.theta_i.length() < 1e-13 && loads.theta_j.length() < 1e-13);
        assert!(loads.force_j.length() < 1e-12 * MATERIAL.stiffness(1.0).axial);
        // The rest length is the pressed distance, shorter than 2R.
        assert!(s.beams.rest[0].length < 2.0 * R - 1e-7);
        // Only the pressed pair healed, and no second beam grows on it.
        for _ in 0..100 {
            s.step();
            assert!(s.heal_events().is_empty());
        }
    }

    #[test]
    fn th_zero_heals_in_the_first_pressed_step() {
        let mut s = pressed_pair(1e-7, 0.01, 0.0, 0.02);
        assert_eq!(step_until_healed(&mut s, 10), 1);
    }

    #[test]
    fn the_pressed_clock_survives_neighbour_list_rebuilds() {
        let mut s = pressed_pair(1e-7, 0.01, 100.0 * DT, 0.02);
        let before = s.rebuilds;
        for step in 1..100 {
            if step % 30 == 0 {
                s.rebuild_neighbours();
            }
            s.step();
            assert!(s.heal_events().is_empty(), "healed at step {step}");
        }
        assert_eq!(s.rebuilds - before, 3);
        s.step();
        assert_eq!(
            s.heal_events().first().map(|h| h.step),
            Some(100),
            "the clock restarted at a rebuild"
        );
    }

    #[test]
    fn the_pressed_clock_is_reset_when_the_contact_opens() {
        // Pressed for 30 steps, then pulled apart until open, then pressed again:
        // the heal comes 100 pressed steps after the second touch, not 70.
        let speed = 0.1; // 2e-10 m of approach per step
        let mut s = pressed_pair(2e-9, speed, 100.0 * DT, 0.02);
        for _ in 0..30 {
            s.step();
        }
        approach(&mut s, -speed);
        while overlap(&s) > 0.0 {
            s.step();
            assert!(s.heal_events().is_empty());
        }
        for _ in 0..10 {
            s.step();
        }
        approach(&mut s, speed);
        let mut touched = None;
        for _ in 0..1000 {
            s.step();
            // Prescribed particles move exactly: the predicted state of a step,
            // where the contact is evaluated, is its end state.
            if touched.is_none() && overlap(&s) > 0.0 {
                touched = Some(s.step);
            }
            if let Some(h) = s.heal_events().first() {
                let touched = touched.expect("touched before healing");
                assert_eq!(
                    h.step,
                    touched + 99,
                    "pressed steps counted across the opening"
                );
                return;
            }
        }
        panic!("never healed");
    }

    #[test]
    fn a_healed_beam_breaks_by_the_same_rule() {
        let strain_th = 0.01;
        let mut s = pressed_pair(1e-7, 0.01, 0.0, strain_th);
        assert_eq!(step_until_healed(&mut s, 10), 1);
        // Pull the pair apart at 60 m/s: ≈ 1.2e-4 of strain per step.
        approach(&mut s, -30.0);
        let mut before = 0.0;
        for _ in 0..10_000 {
            before = s.beams.state[0].strain;
            s.step();
            if let Some(e) = s.events().first() {
                assert_eq!(e.beam, 0, "the healed beam broke");
                assert!(!s.beams.intact[0]);
                let index = breaking_index(BreakRule::Plastic, e.strain, 0.0, strain_th, 1.0);
                assert!(index >= 1.0, "broke below the rule: ε = {}", e.strain);
                let prior = breaking_index(BreakRule::Plastic, before, 0.0, strain_th, 1.0);
                assert!(
                    prior < 1.0,
                    "should have broken a step earlier: ε = {before}"
                );
                assert!(e.theta_i < 1e-9 && e.theta_j < 1e-9, "{e:?}");
                return;
            }
        }
        panic!("the healed beam never broke; strain {before}");
    }

    /// A small impact with many breaks and contacts, with the healing clocks
    /// running but t_h = ∞, and without healing: the same bytes.
    #[test]
    fn infinite_healing_time_is_the_run_without_healing() {
        let mut cfg = ImpactConfig::default();
        cfg.sample.radius = 2.0e-3;
        cfg.impact.velocity = 200.0;
        cfg.breaking.rule = shatter_3d::config::RuleName::Plastic;
        cfg.breaking.bend_threshold_deg = 1.0;
        let packing = bimodal_sphere_packing(&packing_params(&cfg));
        let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
        let mut plain = Impact::new(&cfg, packing.clone(), &bonds);
        let mut tracked = Impact::new(&cfg, packing, &bonds);
        tracked.solid.set_healing(Healing {
            time: f64::INFINITY,
            material: MATERIAL,
            thresholds: Thresholds::Fixed {
                strain: 0.02,
                theta: 1.0,
            },
            rng: Streams::new(1).stream("healing"),
        });
        let mut breaks = 0;
        for _ in 0..2000 {
            plain.step().unwrap();
            tracked.step().unwrap();
            assert_eq!(plain.solid.events(), tracked.solid.events());
            assert!(tracked.solid.heal_events().is_empty());
            breaks += plain.solid.events().len();
        }
        assert!(breaks > 100, "only {breaks} breaks: the test means little");
        let (a, b) = (&plain.solid.particles, &tracked.solid.particles);
        for i in 0..a.radius.len() {
            assert_eq!(
                a.translation.x[i].to_array().map(f64::to_bits),
                b.translation.x[i].to_array().map(f64::to_bits)
            );
            assert_eq!(
                a.rotation.v[i].to_array().map(f64::to_bits),
                b.rotation.v[i].to_array().map(f64::to_bits)
            );
        }
    }
}
