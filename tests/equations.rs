//! Each equation of MODEL.md against values computed by hand.

use bevy_app::Update;
use glam::{DVec2, IVec2};
use rand::{RngExt, SeedableRng};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, FRAC_PI_6, PI, SQRT_2};
use std::path::Path;
use swarmsearch::agents::{Uav, UavMode};
use swarmsearch::maps::kernel::search_factor;
use swarmsearch::maps::{CoverageMap, PheromoneMap, SensorKernel};
use swarmsearch::methods::{
    Covariance, MtpmAxis, Observation, PriorMethod, Tpm, mtpm_sigmas, rho_sign,
};
use swarmsearch::metrics::Recording;
use swarmsearch::mission::Mission;
use swarmsearch::planning::constraints::{CandidateSet, ConstraintInput, candidate_set};
use swarmsearch::planning::decision::{apf_choice, roulette_pick};
use swarmsearch::planning::forces::{
    ForceInput, attraction, attraction_magnitude, repulsion_magnitude, total_force,
};
use swarmsearch::planning::geodesic::GeodesicField;
use swarmsearch::planning::moves::{angle_between, move_angle};
use swarmsearch::plugin::SwarmSearchPlugins;
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::runner::run_mission;
use swarmsearch::scenario::{Params, Profile, ReturnPath, Scenario, Switches, parse_scenario};
use swarmsearch::world::{Obstacle, Orbit, WorldSpec};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b): (f64, f64) = ($a, $b);
        assert!(
            close(a, b, $tol),
            "{} = {a}, expected {b} (tolerance {})",
            stringify!($a),
            $tol
        );
    }};
}

fn default_params() -> Params {
    Params::from_scenario(&Scenario::default())
}

// ---------------------------------------------------------------------------------------------
// Eqs. (5)-(6): MTPM sigmas and the sign of rho.

#[test]
fn mtpm_sigmas_by_hand() {
    let delta = 60.0;
    // theta = 0: sin^4 + cos^4 = 1, sigma_x = delta / 3, sigma_y = 0.
    let (sx, sy) = mtpm_sigmas(delta, 0.0);
    assert_close!(sx, 20.0, 1e-12);
    assert_close!(sy, 0.0, 1e-12);
    // theta = +-pi/2: sigma_x = 0, sigma_y = delta / 3 (finite: no tan).
    for t in [FRAC_PI_2, -FRAC_PI_2] {
        let (sx, sy) = mtpm_sigmas(delta, t);
        assert_close!(sx, 0.0, 1e-12);
        assert_close!(sy, 20.0, 1e-12);
    }
    // theta = pi: like theta = 0.
    let (sx, sy) = mtpm_sigmas(delta, PI);
    assert_close!(sx, 20.0, 1e-12);
    assert_close!(sy, 0.0, 1e-12);
    // theta = pi/4: sin^2 = cos^2 = 1/2, sqrt(1/4 + 1/4) = 1/sqrt 2, so both = delta / (3 sqrt 2).
    let (sx, sy) = mtpm_sigmas(delta, FRAC_PI_4);
    assert_close!(sx, 60.0 / (3.0 * SQRT_2), 1e-12);
    assert_close!(sy, 60.0 / (3.0 * SQRT_2), 1e-12);
    assert_close!(sx, 14.142_135_623_730_95, 1e-9);
    // theta = pi/6: sin^2 = 1/4, cos^2 = 3/4, sin^4 + cos^4 = 10/16, sqrt = sqrt(10)/4:
    // sigma_x = delta (3/4) / (3 sqrt(10)/4) = delta / sqrt 10, sigma_y = delta / (3 sqrt 10).
    let (sx, sy) = mtpm_sigmas(delta, FRAC_PI_6);
    assert_close!(sx, 60.0 / 10f64.sqrt(), 1e-12);
    assert_close!(sy, 20.0 / 10f64.sqrt(), 1e-12);
    assert_close!(sx, 18.973_665_961_010_276, 1e-9);
    assert_close!(sy, 6.324_555_320_336_759, 1e-9);
}

#[test]
fn rho_sign_by_hand() {
    // + on [0, pi/2] and [-pi, -pi/2], - elsewhere; pi counts as -pi.
    let cases = [
        (0.0, 1.0),
        (FRAC_PI_4, 1.0),
        (FRAC_PI_2, 1.0),
        (3.0 * FRAC_PI_4, -1.0),
        (PI, 1.0),
        (-FRAC_PI_4, -1.0),
        (-FRAC_PI_2, 1.0),
        (-3.0 * FRAC_PI_4, 1.0),
    ];
    for (theta, expected) in cases {
        assert_eq!(rho_sign(theta), expected, "rho_sign({theta})");
    }
}

// ---------------------------------------------------------------------------------------------
// Covariances: the eigenvalue clamp, TPM and mtpm_axis.

#[test]
fn clamp_eigen_raises_small_eigenvalue_keeps_eigenvector() {
    // Principal axis at 45 degrees, sigmas 10 and 0.1: eigenvalues 100 and 0.01.
    let c = Covariance::along(FRAC_PI_4, 10.0, 0.1);
    assert_close!(c.xx, 50.005, 1e-9);
    assert_close!(c.xy, 49.995, 1e-9);
    assert_close!(c.yy, 50.005, 1e-9);
    let (l1, l2) = c.eigenvalues();
    assert_close!(l1, 0.01, 1e-9);
    assert_close!(l2, 100.0, 1e-9);
    // Floor 1: eigenvalues become (1, 100), eigenvectors unchanged: (1,1)/sqrt2 for 100,
    // so xx = yy = (100 + 1) / 2 and xy = (100 - 1) / 2.
    let k = c.clamp_eigen(1.0);
    assert_close!(k.xx, 50.5, 1e-9);
    assert_close!(k.xy, 49.5, 1e-9);
    assert_close!(k.yy, 50.5, 1e-9);
    let (l1, l2) = k.eigenvalues();
    assert_close!(l1, 1.0, 1e-9);
    assert_close!(l2, 100.0, 1e-9);

    // Axis-aligned and degenerate (the paper's form at theta = 0): sigma_y = 0.
    let d = Covariance::from_sigmas(20.0, 0.0, 0.9).clamp_eigen(1.0);
    assert_eq!(
        d,
        Covariance {
            xx: 400.0,
            xy: 0.0,
            yy: 1.0
        }
    );
    let d = Covariance::from_sigmas(0.0, 20.0, -0.9).clamp_eigen(1.0);
    assert_eq!(
        d,
        Covariance {
            xx: 1.0,
            xy: 0.0,
            yy: 400.0
        }
    );

    // Negative correlation: axis at -45 degrees, eigenvalues 0.01 and 100.
    let n = Covariance::along(-FRAC_PI_4, 10.0, 0.1).clamp_eigen(1.0);
    assert_close!(n.xx, 50.5, 1e-9);
    assert_close!(n.xy, -49.5, 1e-9);
    assert_close!(n.yy, 50.5, 1e-9);

    // Above the floor: unchanged.
    let big = Covariance {
        xx: 9.0,
        xy: 1.0,
        yy: 4.0,
    };
    assert_eq!(big.clamp_eigen(1.0), big);
}

#[test]
fn mtpm_covariance_at_45_degrees_and_at_0() {
    let p = default_params();
    // speed 0.5, tau_scan 120: delta = 60. theta = pi/4: sigma_x = sigma_y = 60 / (3 sqrt 2),
    // sigma^2 = 200, rho = +0.9: xy = 180. Eigenvalues 20 and 380: no clamp.
    let obs = Observation {
        pos: DVec2::new(50.0, 50.0),
        speed: 0.5,
        heading: FRAC_PI_4,
        t: 0.0,
    };
    let c = swarmsearch::methods::Mtpm.covariance(&obs, &p);
    assert_close!(c.xx, 200.0, 1e-9);
    assert_close!(c.xy, 180.0, 1e-9);
    assert_close!(c.yy, 200.0, 1e-9);
    // theta = 3pi/4: rho = -0.9.
    let obs = Observation {
        heading: 3.0 * FRAC_PI_4,
        ..obs
    };
    let c = swarmsearch::methods::Mtpm.covariance(&obs, &p);
    assert_close!(c.xy, -180.0, 1e-9);
    // theta = 0: sigma_x = 20, sigma_y = 0 -> clamp to sigma_min^2 = 1.
    let obs = Observation {
        heading: 0.0,
        ..obs
    };
    let c = swarmsearch::methods::Mtpm.covariance(&obs, &p);
    assert_close!(c.xx, 400.0, 1e-9);
    assert_close!(c.xy, 0.0, 1e-9);
    assert_close!(c.yy, 1.0, 1e-9);
}

#[test]
fn tpm_covariance_is_isotropic_delta_over_3_sqrt2() {
    let p = default_params();
    // delta = 0.5 * 120 = 60, sigma = 60 / (3 sqrt 2) = 14.142..., sigma^2 = 200.
    let obs = Observation {
        pos: DVec2::new(10.0, 20.0),
        speed: 0.5,
        heading: 1.0,
        t: 0.0,
    };
    let c = Tpm.covariance(&obs, &p);
    assert_close!(c.xx, 200.0, 1e-9);
    assert_close!(c.yy, 200.0, 1e-9);
    assert_close!(c.xy, 0.0, 0.0);
    // The heading does not matter.
    let c2 = Tpm.covariance(
        &Observation {
            heading: -2.5,
            ..obs
        },
        &p,
    );
    assert_eq!(c, c2);
    // speed 0.7: delta = 84, sigma = 84 / (3 sqrt 2) = 19.799, sigma^2 = 392.
    let c = Tpm.covariance(&Observation { speed: 0.7, ..obs }, &p);
    assert_close!(c.xx, 392.0, 1e-9);
    // A tiny delta is raised to sigma_min = 1.
    let c = Tpm.covariance(&Observation { speed: 0.01, ..obs }, &p);
    assert_close!(c.xx, 1.0, 1e-12);
    assert_close!(c.yy, 1.0, 1e-12);
}

#[test]
fn mtpm_axis_along_and_cross() {
    let p = default_params();
    // along = delta / 3 = 20, cross = sigma_cross = 4.
    let obs = Observation {
        pos: DVec2::ZERO,
        speed: 0.5,
        heading: 0.0,
        t: 0.0,
    };
    let c = MtpmAxis.covariance(&obs, &p);
    assert_close!(c.xx, 400.0, 1e-9);
    assert_close!(c.xy, 0.0, 1e-9);
    assert_close!(c.yy, 16.0, 1e-9);
    // 45 degrees: xx = yy = (400 + 16) / 2 = 208, xy = (400 - 16) / 2 = 192.
    let c = MtpmAxis.covariance(
        &Observation {
            heading: FRAC_PI_4,
            ..obs
        },
        &p,
    );
    assert_close!(c.xx, 208.0, 1e-9);
    assert_close!(c.xy, 192.0, 1e-9);
    assert_close!(c.yy, 208.0, 1e-9);
    let (l1, l2) = c.eigenvalues();
    assert_close!(l1, 16.0, 1e-9);
    assert_close!(l2, 400.0, 1e-9);
    // 90 degrees: the long axis along y.
    let c = MtpmAxis.covariance(
        &Observation {
            heading: FRAC_PI_2,
            ..obs
        },
        &p,
    );
    assert_close!(c.xx, 16.0, 1e-9);
    assert_close!(c.yy, 400.0, 1e-9);
    // 30 degrees: the principal axis is at 30 degrees (tan 2a = 2 xy / (xx - yy)).
    let c = MtpmAxis.covariance(
        &Observation {
            heading: FRAC_PI_6,
            ..obs
        },
        &p,
    );
    let axis = 0.5 * libm::atan2(2.0 * c.xy, c.xx - c.yy);
    assert_close!(axis, FRAC_PI_6, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Eq. (9): the search factor and the sensor disc.

#[test]
fn search_factor_by_hand() {
    assert_close!(search_factor(0.1, 0.0, 50.0), 0.9, 1e-15);
    assert_close!(search_factor(0.3, 0.0, 30.0), 0.7, 1e-15);
    assert_close!(search_factor(0.1, 50.0, 50.0), 1.0, 1e-15);
    assert_close!(search_factor(0.3, 30.0, 30.0), 1.0, 1e-15);
    // d = R/2: 1 - 0.1 (1 - 1/16) = 0.90625.
    assert_close!(search_factor(0.1, 25.0, 50.0), 0.90625, 1e-15);
}

#[test]
fn sensor_kernel_counts_lattice_points_of_the_disc() {
    let brute = |r: f64| {
        let ri = r.ceil() as i32 + 1;
        let mut n = 0;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if f64::from(dx * dx + dy * dy) <= r * r {
                    n += 1;
                }
            }
        }
        n
    };
    // Gauss's circle problem: N(1) = 5, N(2) = 13, N(3) = 29, N(5) = 81, N(10) = 317.
    for (r, n) in [(1.0, 5), (2.0, 13), (3.0, 29), (5.0, 81), (10.0, 317)] {
        assert_eq!(SensorKernel::new(r, 0.1, 0.1).len(), n, "R = {r}");
        assert_eq!(brute(r), n);
    }
    for r in [30.0, 50.0, 7.5, 12.3] {
        assert_eq!(SensorKernel::new(r, 0.1, 0.1).len(), brute(r), "R = {r}");
    }
    // The centre cell carries 1 - lambda; the rim cell (dx = R, dy = 0) carries 1.
    let k = SensorKernel::new(10.0, 0.2, 0.1);
    let mid = k.rows.iter().find(|r| r.dy == 0).unwrap();
    assert_eq!(mid.half, 10);
    let centre = mid.start + mid.half as usize;
    assert_close!(f64::from(k.log_p[centre]), libm::log(0.8), 1e-6);
    assert_close!(f64::from(k.aco[centre]), 0.9, 1e-6);
    assert_close!(f64::from(k.removed_p[centre]), 0.2, 1e-6);
    let rim = mid.start + 2 * mid.half as usize;
    assert_close!(f64::from(k.aco[rim]), 1.0, 1e-6);
    assert_close!(f64::from(k.log_p[rim]), 0.0, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Eqs. (10)-(12): forces.

#[test]
fn repulsion_magnitude_by_hand() {
    let (rs, rr) = (4.0, 10.0);
    assert_close!(repulsion_magnitude(4.0, rs, rr), 1.0, 1e-15);
    assert_close!(repulsion_magnitude(10.0, rs, rr), 0.16, 1e-15);
    assert_close!(repulsion_magnitude(10.0001, rs, rr), 0.0, 0.0);
    assert_close!(repulsion_magnitude(50.0, rs, rr), 0.0, 0.0);
    assert_close!(repulsion_magnitude(2.0, rs, rr), 1.0, 1e-15);
    assert_close!(repulsion_magnitude(0.0, rs, rr), 1.0, 1e-15);
    assert_close!(repulsion_magnitude(-3.0, rs, rr), 1.0, 1e-15);
    // Between: (4/5)^2 = 0.64, (4/8)^2 = 0.25.
    assert_close!(repulsion_magnitude(5.0, rs, rr), 0.64, 1e-15);
    assert_close!(repulsion_magnitude(8.0, rs, rr), 0.25, 1e-15);
}

#[test]
fn attraction_magnitude_by_hand() {
    let (ra, ru) = (5.0, 50.0);
    assert_close!(attraction_magnitude(5.0, ra, ru), 1.0, 1e-15);
    assert_close!(attraction_magnitude(50.0, ra, ru), 0.01, 1e-15);
    assert_close!(attraction_magnitude(50.5, ra, ru), 0.0, 0.0);
    assert_close!(attraction_magnitude(10.0, ra, ru), 0.25, 1e-15);
    assert_close!(attraction_magnitude(2.0, ra, ru), 1.0, 1e-15);
}

fn force_input<'a>(
    pos: DVec2,
    obstacles: &'a [Obstacle],
    others: &'a [DVec2],
    targets: &'a [DVec2],
) -> ForceInput<'a> {
    ForceInput {
        pos,
        r_safe: 4.0,
        r_rep: 10.0,
        r_atk: 5.0,
        r_uav: 50.0,
        obstacles,
        others,
        targets,
        edges: None,
        home: None,
    }
}

#[test]
fn attraction_keeps_only_the_largest() {
    let pos = DVec2::new(50.5, 50.5);
    // Target A 10 cells east (0.25), target B 20 cells north (0.0625), C out of range.
    let targets = [
        pos + DVec2::new(10.0, 0.0),
        pos + DVec2::new(0.0, 20.0),
        pos + DVec2::new(-60.0, 0.0),
    ];
    let f = force_input(pos, &[], &[], &targets);
    let a = attraction(&f);
    assert_close!(a.x, 0.25, 1e-12);
    assert_close!(a.y, 0.0, 1e-12);
    assert_eq!(total_force(&f), a);
    // The order of the targets does not matter.
    let rev = [targets[2], targets[1], targets[0]];
    let f = force_input(pos, &[], &[], &rev);
    assert_close!(attraction(&f).x, 0.25, 1e-12);
    // No target in range: zero.
    let far = [pos + DVec2::new(0.0, 51.0)];
    assert_eq!(attraction(&force_input(pos, &[], &[], &far)), DVec2::ZERO);
}

#[test]
fn return_unit_vector_wins_ties_and_beats_weaker_targets() {
    let pos = DVec2::new(50.5, 50.5);
    let home = DVec2::new(-1.0, 0.0);
    // A target at R_atk has magnitude exactly 1: a tie, the return wins.
    let targets = [pos + DVec2::new(0.0, 5.0)];
    let f = ForceInput {
        home: Some(home),
        ..force_input(pos, &[], &[], &targets)
    };
    assert_eq!(attraction(&f), home);
    // Closer than R_atk: still clamped to 1, still a tie.
    let targets = [pos + DVec2::new(0.0, 2.0)];
    let f = ForceInput {
        home: Some(home),
        ..force_input(pos, &[], &[], &targets)
    };
    assert_eq!(attraction(&f), home);
    // Weaker target: return.
    let targets = [pos + DVec2::new(0.0, 10.0)];
    let f = ForceInput {
        home: Some(home),
        ..force_input(pos, &[], &[], &targets)
    };
    assert_eq!(total_force(&f), home);
}

#[test]
fn total_force_sums_repulsions_and_the_kept_attraction() {
    let pos = DVec2::new(50.5, 50.5);
    // Obstacle boundary 5 cells east: 0.64 westwards.
    let obstacles = [Obstacle {
        centre: DVec2::new(60.5, 50.5),
        radius: 5.0,
    }];
    // Another UAV 8 cells south: (4/8)^2 = 0.25 northwards.
    let others = [DVec2::new(50.5, 42.5)];
    // A target 10 cells north: 0.25 northwards.
    let targets = [DVec2::new(50.5, 60.5)];
    let f = force_input(pos, &obstacles, &others, &targets);
    let t = total_force(&f);
    assert_close!(t.x, -0.64, 1e-12);
    assert_close!(t.y, 0.5, 1e-12);
    // Edge repulsion: 2 cells from the west wall of a 100 x 100 map -> 1 eastwards; 7 cells from
    // the south wall -> (4/7)^2 northwards.
    let pos = DVec2::new(2.0, 7.0);
    let f = ForceInput {
        edges: Some((100.0, 100.0)),
        ..force_input(pos, &[], &[], &[])
    };
    let t = total_force(&f);
    assert_close!(t.x, 1.0, 1e-12);
    assert_close!(t.y, 16.0 / 49.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Eqs. (13)-(14): the decision.

#[test]
fn apf_choice_nearest_to_force_ties_to_heading() {
    let opts = [IVec2::new(1, 0), IVec2::new(1, 1), IVec2::new(1, -1)];
    assert_eq!(
        apf_choice(&opts, DVec2::new(1.0, 0.1), 0.0),
        IVec2::new(1, 0)
    );
    assert_eq!(
        apf_choice(&opts, DVec2::new(1.0, 0.5), 0.0),
        IVec2::new(1, 1)
    );
    assert_eq!(
        apf_choice(&opts, DVec2::new(0.0, -1.0), 0.0),
        IVec2::new(1, -1)
    );
    // A force pointing backwards: the nearest option by angle, (1,1) at 135 deg vs (1,0) at 180.
    assert_eq!(
        apf_choice(&opts, DVec2::new(-1.0, 0.01), 0.0),
        IVec2::new(1, 1)
    );
    // F at 22.5 degrees: (1,0) and (1,1) tie; the heading breaks the tie.
    let f = DVec2::new(libm::cos(PI / 8.0), libm::sin(PI / 8.0));
    assert_eq!(apf_choice(&opts, f, 0.0), IVec2::new(1, 0));
    assert_eq!(apf_choice(&opts, f, FRAC_PI_4), IVec2::new(1, 1));
    let rev = [IVec2::new(1, 1), IVec2::new(1, 0), IVec2::new(1, -1)];
    assert_eq!(apf_choice(&rev, f, 0.0), IVec2::new(1, 0));
    assert_eq!(apf_choice(&rev, f, 0.5), IVec2::new(1, 1));
}

#[test]
fn roulette_pick_thresholds() {
    // Weights 1 : 2 : 3 -> cumulative 1/6, 1/2, 1.
    let w = [0.0, 2f64.ln(), 3f64.ln()];
    assert_eq!(roulette_pick(&w, 0.0), Some(0));
    assert_eq!(roulette_pick(&w, 1.0 / 6.0 - 1e-9), Some(0));
    assert_eq!(roulette_pick(&w, 1.0 / 6.0 + 1e-9), Some(1));
    assert_eq!(roulette_pick(&w, 0.5 - 1e-9), Some(1));
    assert_eq!(roulette_pick(&w, 0.5 + 1e-9), Some(2));
    assert_eq!(roulette_pick(&w, 0.999_999_999), Some(2));
    // Log weights far below any f64 (P ~ e^-100000) still compare by their differences.
    let deep = [-1e5, -1e5 + 2f64.ln(), -1e5 + 3f64.ln()];
    assert_eq!(roulette_pick(&deep, 0.4), Some(1));
    // Every weight -inf: nothing to compare.
    assert_eq!(roulette_pick(&[f64::NEG_INFINITY; 3], 0.5), None);
    // One -inf weight is never picked.
    let w = [f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY];
    for u in [0.0, 0.3, 0.999] {
        assert_eq!(roulette_pick(&w, u), Some(1));
    }
}

#[test]
fn roulette_frequencies_match_softmax() {
    let log_w: [f64; 4] = [0.3, -1.2, 1.0, 0.0];
    let z: f64 = log_w.iter().map(|w| w.exp()).sum();
    let probs: Vec<f64> = log_w.iter().map(|w| w.exp() / z).collect();
    let n = 200_000usize;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(12345);
    let mut counts = [0usize; 4];
    for _ in 0..n {
        let u: f64 = rng.random();
        counts[roulette_pick(&log_w, u).unwrap()] += 1;
    }
    for (j, &p) in probs.iter().enumerate() {
        let f = counts[j] as f64 / n as f64;
        let se = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (f - p).abs() <= 3.0 * se,
            "option {j}: frequency {f}, softmax {p}, 3 se = {}",
            3.0 * se
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Eq. (1): orbits.

#[test]
fn orbit_eq1_by_hand() {
    // Rx 30, Ry 20, V_T 0.5: w = 0.5 / 25 = 0.02.
    let o = Orbit::with_speed(DVec2::new(100.0, 80.0), 30.0, 20.0, 0.5, 0.0, false);
    assert_close!(o.omega, 0.02, 1e-15);
    let p0 = o.position(0.0);
    assert_close!(p0.x, 130.0, 1e-12);
    assert_close!(p0.y, 80.0, 1e-12);
    let q = o.position(FRAC_PI_2 / 0.02);
    assert_close!(q.x, 100.0, 1e-9);
    assert_close!(q.y, 100.0, 1e-9);
    // dx/dt = -Rx w sin, dy/dt = Ry w cos: at t = 0, (0, 0.4).
    let v = o.velocity(0.0);
    assert_close!(v.x, 0.0, 1e-12);
    assert_close!(v.y, 0.4, 1e-12);
    // Clockwise: w < 0, a quarter period goes down.
    let c = Orbit::with_speed(DVec2::new(100.0, 80.0), 30.0, 20.0, 0.5, 0.0, true);
    assert_close!(c.omega, -0.02, 1e-15);
    let q = c.position(FRAC_PI_2 / 0.02);
    assert_close!(q.x, 100.0, 1e-9);
    assert_close!(q.y, 60.0, 1e-9);
    // A phase of pi/2 starts at the top.
    let ph = Orbit::with_speed(DVec2::new(100.0, 80.0), 30.0, 20.0, 0.5, FRAC_PI_2, false);
    assert_close!(ph.position(0.0).x, 100.0, 1e-9);
    assert_close!(ph.position(0.0).y, 100.0, 1e-9);
    // A circle moves at exactly V_T.
    let circle = Orbit::with_speed(DVec2::new(50.0, 50.0), 25.0, 25.0, 0.6, 1.0, true);
    for t in [0.0, 3.7, 100.0, 1234.5] {
        assert_close!(circle.velocity(t).length(), 0.6, 1e-12);
        assert_close!(
            circle.position(t).distance(DVec2::new(50.0, 50.0)),
            25.0,
            1e-9
        );
    }
    // Successive positions of a circle are V_T apart (to first order).
    let d = circle.position(10.0).distance(circle.position(11.0));
    assert_close!(d, 0.6, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Eq. (2): the candidate set.

fn constraints<'a>(
    obstacles: &'a [Obstacle],
    others: &'a [DVec2],
    hard: bool,
) -> ConstraintInput<'a> {
    ConstraintInput {
        width: 100,
        height: 100,
        phi_max: FRAC_PI_4,
        r_safe: 4.0,
        obstacles,
        others,
        hard,
        viable: None,
        returning: false,
    }
}

#[test]
fn candidate_set_free_cell_has_three_options() {
    let c = constraints(&[], &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Options(vec![IVec2::new(1, 0), IVec2::new(1, 1), IVec2::new(1, -1)])
    );
    assert_eq!(
        candidate_set(IVec2::new(50, 50), FRAC_PI_2, &c),
        CandidateSet::Options(vec![IVec2::new(1, 1), IVec2::new(0, 1), IVec2::new(-1, 1)])
    );
    // phi_max = pi/2: 5 options.
    let wide = ConstraintInput {
        phi_max: FRAC_PI_2,
        ..constraints(&[], &[], true)
    };
    match candidate_set(IVec2::new(50, 50), 0.0, &wide) {
        CandidateSet::Options(o) => assert_eq!(o.len(), 5),
        other => panic!("{other:?}"),
    }
}

#[test]
fn candidate_set_obstacle_removes_a_candidate() {
    // UAV at cell (50,50) heading +x. Candidate (1,1) has centre (51.5,51.5): 7 from the obstacle
    // centre (51.5,58.5), 3.5 from its boundary (< R_safe 4). (1,0): 4.5, (1,-1): 5.5.
    let obstacles = [Obstacle {
        centre: DVec2::new(51.5, 58.5),
        radius: 3.5,
    }];
    let c = constraints(&obstacles, &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Options(vec![IVec2::new(1, 0), IVec2::new(1, -1)])
    );
    // Exactly R_safe away is allowed (radius 3: boundary distance 4 from (51.5,51.5)).
    let obstacles = [Obstacle {
        centre: DVec2::new(51.5, 58.5),
        radius: 3.0,
    }];
    let c = constraints(&obstacles, &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Options(vec![IVec2::new(1, 0), IVec2::new(1, 1), IVec2::new(1, -1)])
    );
}

#[test]
fn candidate_set_uav_removes_a_candidate() {
    // Another UAV at (51.5, 46.0): 3.5 from (1,-1)'s centre (51.5,49.5), 4.5 and 5.5 from the others.
    let others = [DVec2::new(51.5, 46.0)];
    let c = constraints(&[], &others, true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Options(vec![IVec2::new(1, 0), IVec2::new(1, 1)])
    );
}

#[test]
fn candidate_set_all_blocked_falls_back_to_largest_clearance() {
    // Obstacle (55.5, 50.0) radius 2: clearances (1,0): sqrt(16.25) - 2 = 2.03,
    // (1,1): sqrt(18.25) - 2 = 2.27, (1,-1): sqrt(16.25) - 2 = 2.03: all < 4.
    let obstacles = [Obstacle {
        centre: DVec2::new(55.5, 50.0),
        radius: 2.0,
    }];
    let c = constraints(&obstacles, &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Fallback(IVec2::new(1, 1))
    );
    // Soft constraints keep the unsafe moves.
    let soft = constraints(&obstacles, &[], false);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &soft),
        CandidateSet::Options(vec![IVec2::new(1, 0), IVec2::new(1, 1), IVec2::new(1, -1)])
    );
    // Soft constraints also ignore other UAVs.
    let others = [DVec2::new(51.5, 46.0)];
    let soft = constraints(&[], &others, false);
    match candidate_set(IVec2::new(50, 50), 0.0, &soft) {
        CandidateSet::Options(o) => assert_eq!(o.len(), 3),
        other => panic!("{other:?}"),
    }
}

#[test]
fn candidate_set_fallback_clearance_tie_prefers_smaller_turn() {
    // Obstacle straight ahead at (60.5, 50.5), radius 7: clearances (1,0): 9 - 7 = 2,
    // (1,1) and (1,-1): sqrt(82) - 7 = 2.055: a tie between the two diagonals (equal turn).
    // Heading slightly left of +x (0.1 rad): (1,-1) turns 0.885 > phi_max and is not a candidate.
    let obstacles = [Obstacle {
        centre: DVec2::new(60.5, 50.5),
        radius: 7.0,
    }];
    let c = constraints(&obstacles, &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.1, &c),
        CandidateSet::Fallback(IVec2::new(1, 1))
    );
    assert_eq!(
        candidate_set(IVec2::new(50, 50), -0.1, &c),
        CandidateSet::Fallback(IVec2::new(1, -1))
    );
}

#[test]

fn candidate_set_fallback_full_tie_goes_to_neighbour_order() {
    // Heading exactly +x: (1,1) and (1,-1) tie in clearance (2.055) and in turn (pi/4).
    // constraints.rs documents "ties to the smallest turn, then neighbour order": (1,1) comes
    // before (1,-1) in NEIGHBOURS.
    let obstacles = [Obstacle {
        centre: DVec2::new(60.5, 50.5),
        radius: 7.0,
    }];
    let c = constraints(&obstacles, &[], true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Fallback(IVec2::new(1, 1))
    );
}

#[test]
fn candidate_set_at_wall_takes_smallest_turn_on_map() {
    let c = constraints(&[], &[], true);
    // East wall, heading east: nothing within phi_max is on the map; (0,1) and (0,-1) are 90 deg.
    match candidate_set(IVec2::new(99, 50), 0.0, &c) {
        CandidateSet::Fallback(d) => {
            assert!(d == IVec2::new(0, 1) || d == IVec2::new(0, -1), "{d}");
            assert_close!(angle_between(move_angle(d), 0.0), FRAC_PI_2, 1e-12);
        }
        other => panic!("{other:?}"),
    }
    // Heading slightly north of east: (0,1) is the smaller turn.
    assert_eq!(
        candidate_set(IVec2::new(99, 50), 0.2, &c),
        CandidateSet::Fallback(IVec2::new(0, 1))
    );
    assert_eq!(
        candidate_set(IVec2::new(99, 50), -0.2, &c),
        CandidateSet::Fallback(IVec2::new(0, -1))
    );
    // North-east corner heading north-east: the on-map moves are west, south-west, south;
    // west and south turn 135 degrees, south-west 180.
    match candidate_set(IVec2::new(99, 99), FRAC_PI_4, &c) {
        CandidateSet::Fallback(d) => {
            assert!(d == IVec2::new(-1, 0) || d == IVec2::new(0, -1), "{d}");
        }
        other => panic!("{other:?}"),
    }
    // At the wall but heading along it: options, all on the map.
    assert_eq!(
        candidate_set(IVec2::new(99, 50), FRAC_PI_2, &c),
        CandidateSet::Options(vec![IVec2::new(0, 1), IVec2::new(-1, 1)])
    );
}

// ---------------------------------------------------------------------------------------------
// The geodesic return field.

fn empty_world(w: u32, h: u32, airports: Vec<DVec2>, obstacles: Vec<Obstacle>) -> WorldSpec {
    WorldSpec {
        width: w,
        height: h,
        airports,
        obstacles,
        targets: vec![],
    }
}

fn octile(a: IVec2, b: IVec2) -> f64 {
    let (dx, dy) = ((a.x - b.x).abs() as f64, (a.y - b.y).abs() as f64);
    dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy)
}

#[test]
fn geodesic_equals_octile_distance_on_an_empty_map() {
    let (w, h) = (40u32, 30u32);
    let airports = vec![DVec2::new(0.5, 0.5), DVec2::new(39.5, 29.5)];
    let cells = [IVec2::new(0, 0), IVec2::new(39, 29)];
    let g = GeodesicField::new(&empty_world(w, h, airports, vec![]), 4.0);
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            let c = IVec2::new(x, y);
            let expect = cells
                .iter()
                .map(|&a| octile(c, a))
                .fold(f64::INFINITY, f64::min);
            // The field is fixed-point (a diagonal costs 1.414): relative error <= 1.5e-4.
            let tol = 1e-3f64.max(2e-4 * expect);
            assert!(
                close(g.at(c), expect, tol),
                "G{c} = {}, octile {expect}",
                g.at(c)
            );
        }
    }
    assert_eq!(g.at(IVec2::new(0, 0)), 0.0);
    assert_eq!(g.at(IVec2::new(39, 29)), 0.0);
    assert_close!(g.at(IVec2::new(5, 0)), 5.0, 1e-6);
    assert_close!(g.at(IVec2::new(3, 3)), 3.0 * SQRT_2, 1e-3);
    assert_close!(g.at(IVec2::new(36, 29)), 3.0, 1e-6);
}

/// Reference Dijkstra with a binary heap over the same step costs (MODEL.md section 2).
fn heap_geodesic(g: &GeodesicField, airports: &[DVec2]) -> Vec<f32> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    use swarmsearch::planning::geodesic::{BLOCKED_FACTOR, NEIGHBOURS};
    let (w, h) = (g.width as i32, g.height as i32);
    let free = |c: IVec2| g.mask.is_free((c.y * w + c.x) as usize);
    let mut best = vec![u64::MAX; (w * h) as usize];
    let mut heap = BinaryHeap::new();
    for a in airports {
        let i = g.mask.index_of(*a).expect("airport on the map");
        best[i] = 0;
        heap.push(Reverse((0u64, i)));
    }
    while let Some(Reverse((d, i))) = heap.pop() {
        if d != best[i] {
            continue;
        }
        let c = IVec2::new(i as i32 % w, i as i32 / w);
        for dir in NEIGHBOURS {
            let n = c + dir;
            if n.x < 0 || n.y < 0 || n.x >= w || n.y >= h {
                continue;
            }
            let diag = dir.x != 0 && dir.y != 0;
            let both = free(c) && free(n);
            if both
                && diag
                && (!free(IVec2::new(c.x + dir.x, c.y)) || !free(IVec2::new(c.x, c.y + dir.y)))
            {
                continue;
            }
            let len = if diag { 1414 } else { 1000 };
            let nd = d + if both { len } else { len * BLOCKED_FACTOR };
            let j = (n.y * w + n.x) as usize;
            if nd < best[j] {
                best[j] = nd;
                heap.push(Reverse((nd, j)));
            }
        }
    }
    best.iter().map(|&b| (b as f64 / 1000.0) as f32).collect()
}

#[test]
fn geodesic_field_is_exactly_a_heap_dijkstra() {
    // Overlapping obstacles, margins touching the edges, two airports: the bucket queue must give
    // the same distance in every cell, bit for bit.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    for _ in 0..4 {
        let (w, h) = (97u32, 61u32);
        let obstacles = (0..9)
            .map(|_| Obstacle {
                centre: DVec2::new(rng.random_range(0.0..97.0), rng.random_range(0.0..61.0)),
                radius: rng.random_range(2.0..9.0),
            })
            .collect();
        let airports = vec![DVec2::new(0.5, 0.5), DVec2::new(96.5, 30.5)];
        let world = empty_world(w, h, airports.clone(), obstacles);
        let g = GeodesicField::new(&world, 3.0);
        let want = heap_geodesic(&g, &airports);
        let same = g
            .dist
            .iter()
            .zip(&want)
            .filter(|(a, b)| a.to_bits() == b.to_bits())
            .count();
        assert_eq!(same, want.len(), "cells differing from the heap Dijkstra");
    }
}

#[test]
fn geodesic_sweeps_equal_dijkstra_in_a_serpentine_and_past_their_cap() {
    // Walls of overlapping discs with gaps at alternating ends: the shortest paths snake, so the
    // raster sweeps need many passes. Sweeps to convergence, sweeps capped below that (falling
    // back to Dijkstra) and Dijkstra alone must all equal the heap Dijkstra bit for bit.
    let (w, h) = (120u32, 90u32);
    let mut obstacles = Vec::new();
    for (k, y) in [15.0, 35.0, 55.0, 75.0].into_iter().enumerate() {
        let (x0, x1) = if k % 2 == 0 {
            (0.0, 95.0)
        } else {
            (25.0, 120.0)
        };
        let mut x = x0;
        while x <= x1 {
            obstacles.push(Obstacle {
                centre: DVec2::new(x, y),
                radius: 3.0,
            });
            x += 4.0;
        }
    }
    let airports = vec![DVec2::new(2.5, 2.5)];
    let world = empty_world(w, h, airports.clone(), obstacles);
    let reference = GeodesicField::with_max_sweeps(&world, 2.0, 0);
    let want = heap_geodesic(&reference, &airports);
    for max_sweeps in [0, 1, 3, 64, 1000] {
        let g = GeodesicField::with_max_sweeps(&world, 2.0, max_sweeps);
        let differing = g
            .dist
            .iter()
            .zip(&want)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        assert_eq!(
            differing, 0,
            "cells differing with at most {max_sweeps} sweeps"
        );
    }
    // The snake is real: the far corner is much further than it looks.
    let far = reference.at(IVec2::new(119, 89));
    assert!(
        far > 2.0 * octile(IVec2::new(119, 89), IVec2::new(2, 2)),
        "G = {far}"
    );
}

#[test]
fn geodesic_goes_around_an_obstacle_and_descent_reaches_the_airport() {
    let (w, h) = (60u32, 60u32);
    let airport = DVec2::new(0.5, 0.5);
    let obstacle = Obstacle {
        centre: DVec2::new(20.0, 20.0),
        radius: 6.0,
    };
    let world = empty_world(w, h, vec![airport], vec![obstacle]);
    let r_safe = 4.0;
    let g = GeodesicField::new(&world, r_safe);
    // (40,40) sees the airport only through the obstacle.
    let c = IVec2::new(40, 40);
    let straight = DVec2::new(40.5, 40.5).distance(airport);
    assert!(
        g.at(c) > straight + 0.5,
        "G = {} vs straight {straight}",
        g.at(c)
    );
    assert!(g.at(c) > octile(c, IVec2::ZERO) + 0.5);
    // Cells unaffected by the obstacle keep the octile distance.
    assert_close!(g.at(IVec2::new(50, 0)), 50.0, 1e-3);

    let reach = obstacle.radius + r_safe;
    let mut starts = vec![
        c,
        IVec2::new(59, 59),
        IVec2::new(30, 25),
        IVec2::new(25, 30),
    ];
    for i in 0..16 {
        let a = std::f64::consts::TAU * f64::from(i) / 16.0;
        let p = obstacle.centre + DVec2::new(libm::cos(a), libm::sin(a)) * (reach + 2.0);
        starts.push(IVec2::new(p.x.floor() as i32, p.y.floor() as i32));
    }
    for s in starts {
        let mut cell = s;
        let mut seen = std::collections::HashSet::new();
        let mut steps = 0;
        while let Some(d) = g.descent(cell) {
            assert!(seen.insert(cell), "loop at {cell} from {s}");
            let next = cell + d;
            assert!(
                g.at(next) < g.at(cell),
                "G not decreasing at {cell} -> {next} from {s}"
            );
            let centre = DVec2::new(f64::from(next.x) + 0.5, f64::from(next.y) + 0.5);
            assert!(
                obstacle.boundary_distance(centre) >= r_safe,
                "path from {s} enters the margin at {next}"
            );
            cell = next;
            steps += 1;
            assert!(steps < 10_000);
        }
        assert_eq!(
            cell,
            IVec2::ZERO,
            "descent from {s} stopped at {cell}, G = {}",
            g.at(cell)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Pheromone lazy rise and coverage.

#[test]
fn pheromone_lazy_rise_by_hand() {
    let mut m = PheromoneMap::new(10, 0.1, 1.0, 0.0005);
    let mut c = CoverageMap::new(10);
    // Starts at (0.1 + 1.0) / 2 = 0.55, then min(1, 0.55 + 0.0005 n).
    for (n, v) in [
        (0u32, 0.55),
        (1, 0.5505),
        (100, 0.6),
        (899, 0.9995),
        (900, 1.0),
        (5000, 1.0),
    ] {
        assert_close!(f64::from(m.get(&c, 3, n)), v, 1e-6);
    }
    // A search at step 100 with factor 0.5: (0.55 + 0.05) * 0.5 = 0.3, then it rises from there.
    m.scale_span(&mut c, 2, &[0.5, 1.0], 100);
    assert_close!(f64::from(m.get(&c, 2, 100)), 0.3, 1e-6);
    assert_close!(f64::from(m.get(&c, 2, 300)), 0.4, 1e-6);
    assert_close!(f64::from(m.get(&c, 3, 100)), 0.6, 1e-6);
    assert_close!(f64::from(m.get(&c, 3, 200)), 0.65, 1e-6);
    // Clamped at aco_min: 0.6 * 0.01 = 0.006 -> 0.1.
    m.scale_span(&mut c, 5, &[0.01], 100);
    assert_close!(f64::from(m.get(&c, 5, 100)), 0.1, 1e-7);
    assert_close!(f64::from(m.get(&c, 5, 110)), 0.105, 1e-6);
    // Clamped at aco_max before the factor: 1.0 * 0.9 at step 2000.
    m.scale_span(&mut c, 7, &[0.9], 2000);
    assert_close!(f64::from(m.get(&c, 7, 2000)), 0.9, 1e-6);
    // Untouched cells stay at the eager value.
    assert_close!(f64::from(m.get(&c, 0, 2000)), 1.0, 1e-7);
    // The searches are the coverage: cells 2, 3, 5 and 7, each at its last search's step.
    assert_eq!(c.count(), 4);
    let steps: Vec<u32> = (0..10).map(|i| c.last_search(i)).collect();
    assert_eq!(steps, [0, 0, 100, 100, 0, 100, 0, 2000, 0, 0]);
}

#[test]
fn pheromone_lazy_matches_eager_reference() {
    let (cells, min, max, rise) = (300usize, 0.1, 1.0, 0.002);
    let mut lazy = PheromoneMap::new(cells, min, max, rise);
    let mut cov = CoverageMap::new(cells);
    let mut eager = vec![(min + max) / 2.0; cells];
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(99);
    let mut unsearched_seen = 0;
    for k in 1..=1500u32 {
        for v in eager.iter_mut() {
            *v = (*v + rise).min(max);
        }
        for _ in 0..rng.random_range(0..4usize) {
            let start = rng.random_range(0..cells);
            let n = rng.random_range(1..=(cells - start).min(40));
            let factors: Vec<f32> = (0..n).map(|_| rng.random_range(0.5f32..1.0)).collect();
            lazy.scale_span(&mut cov, start, &factors, k);
            for (j, f) in factors.iter().enumerate() {
                let v = &mut eager[start + j];
                *v = (*v * f64::from(*f)).max(min);
            }
        }
        if k % 7 == 0 || k > 1490 {
            for (i, e) in eager.iter().enumerate() {
                let l = f64::from(lazy.get(&cov, i, k));
                assert!(
                    (l - e).abs() <= 2e-5,
                    "cell {i} step {k}: lazy {l}, eager {e}"
                );
                assert!((min as f32..=max as f32).contains(&lazy.get(&cov, i, k)));
                // A cell never searched reads the same without its value.
                if !cov.is_searched(i) {
                    unsearched_seen += 1;
                    assert_eq!(
                        lazy.unsearched(k).to_bits(),
                        lazy.get(&cov, i, k).to_bits(),
                        "cell {i} step {k}"
                    );
                }
            }
        }
    }
    assert!(unsearched_seen > 0);
}

#[test]
fn an_unsearched_cell_reads_the_same_without_its_value() {
    // Cells 0..4 searched at step 10; the others never, read up to and past the cap
    // (0.55 + 0.002 k reaches 1.0 at k = 225).
    let (min, max, rise) = (0.1, 1.0, 0.002);
    let mut m = PheromoneMap::new(8, min, max, rise);
    let mut cov = CoverageMap::new(8);
    m.scale_span(&mut cov, 0, &[0.5; 4], 10);
    for k in [1u32, 10, 11, 100, 224, 225, 226, 5000] {
        for i in 4..8 {
            assert_eq!(
                m.unsearched(k).to_bits(),
                m.get(&cov, i, k).to_bits(),
                "step {k}"
            );
        }
        let by_hand = (0.55f32 + 0.002f32 * k as f32).min(1.0);
        assert_eq!(m.unsearched(k), by_hand, "step {k}");
    }
    // A searched cell's value is its own, not the unsearched one.
    assert_ne!(m.get(&cov, 0, 11), m.unsearched(11));
}

#[test]
fn coverage_counts_each_searched_cell_once() {
    let mut m = PheromoneMap::new(300, 0.1, 1.0, 0.001);
    let mut c = CoverageMap::new(300);
    let ones = [1.0f32; 300];
    let mut search = |c: &mut CoverageMap, start: usize, n: usize, k: u32| {
        m.scale_span(c, start, &ones[..n], k);
    };
    search(&mut c, 60, 10, 1);
    assert_eq!(c.count(), 10);
    // 62..132 overlaps 60..70: union 60..132 = 72 cells.
    search(&mut c, 62, 70, 2);
    assert_eq!(c.count(), 72);
    search(&mut c, 128, 64, 3);
    assert_eq!(c.count(), 72 + (192 - 132));
    search(&mut c, 0, 0, 4);
    assert_eq!(c.count(), 132);
    search(&mut c, 0, 300, 5);
    assert_eq!(c.count(), 300);
    assert_close!(c.rate(), 1.0, 0.0);

    // Random spans against a plain reference, through the sensing loop's fused update too.
    let mut m = PheromoneMap::new(1000, 0.1, 1.0, 0.001);
    let mut c = CoverageMap::new(1000);
    let mut log_p = vec![0.0f32; 1000];
    let mut reference = vec![0u32; 1000];
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    for k in 1..=2000u32 {
        let start = rng.random_range(0..1000usize);
        let n = rng.random_range(0..=(1000 - start).min(150));
        let f = vec![0.9f32; n];
        if k % 2 == 0 {
            m.scale_span(&mut c, start, &f, k);
        } else {
            m.scale_span_and_search(&mut c, start, &f, k, &mut log_p[start..], &f);
        }
        reference[start..start + n].fill(k);
        assert_eq!(
            c.count(),
            reference.iter().filter(|&&s| s > 0).count() as u64
        );
    }
    for (i, &r) in reference.iter().enumerate() {
        assert_eq!(c.is_searched(i), r > 0, "cell {i}");
        assert_eq!(c.last_search(i), r, "cell {i}");
    }
    assert_close!(c.rate(), c.count() as f64 / 1000.0, 1e-15);
}

#[test]
#[should_panic(expected = "from step 1")]
fn a_search_at_step_0_is_refused() {
    let mut m = PheromoneMap::new(10, 0.1, 1.0, 0.001);
    m.scale_span(&mut CoverageMap::new(10), 0, &[0.5], 0);
}

// ---------------------------------------------------------------------------------------------
// Section 7b: the literal profile.

#[test]
fn literal_profile_switches_every_departure_back() {
    let lit = Scenario {
        profile: Profile::Literal,
        ..Scenario::default()
    };
    assert_eq!(
        Switches::resolve(&lit),
        Switches {
            hard_constraints: false,
            return_path: ReturnPath::Straight,
            e_reserve: 0.0,
            edge_repulsion: false,
            log_space: false,
            eigen_clamp: false,
            connected_check: false,
        }
    );
    assert_eq!(
        Switches::resolve(&Scenario::default()),
        Switches {
            hard_constraints: true,
            return_path: ReturnPath::Geodesic,
            e_reserve: 10.0,
            edge_repulsion: true,
            log_space: true,
            eigen_clamp: true,
            connected_check: true,
        }
    );
    // The same through the file format, with explicit fields overriding the profile.
    let text = r#"Scenario(
        profile: literal,
        uavs: (e_reserve: 3.5, return_path: geodesic),
        decision: (hard_constraints: true),
        apf: (edge_repulsion: true),
        prior: (log_space: true),
        world: generated(connected_check: true),
    )"#;
    let s = parse_scenario(text, Path::new("t.ron")).expect("valid");
    assert_eq!(s.profile, Profile::Literal);
    assert_eq!(
        Switches::resolve(&s),
        Switches {
            hard_constraints: true,
            return_path: ReturnPath::Geodesic,
            e_reserve: 3.5,
            edge_repulsion: true,
            log_space: true,
            eigen_clamp: false,
            connected_check: true,
        }
    );
    // And overrides the other way under the default profile.
    let text =
        "Scenario(uavs: (e_reserve: 0.0, return_path: straight), prior: (eigen_clamp: false))";
    let s = parse_scenario(text, Path::new("t.ron")).expect("valid");
    let sw = Switches::resolve(&s);
    assert_eq!(sw.e_reserve, 0.0);
    assert_eq!(sw.return_path, ReturnPath::Straight);
    assert!(!sw.eigen_clamp);
    assert!(sw.hard_constraints && sw.log_space && sw.edge_repulsion && sw.connected_check);
    assert_eq!(Params::from_scenario(&s).switches, sw);
}

// ---------------------------------------------------------------------------------------------
// Section 2 at mission level: S_e, landing and loss.

const TINY: &str = r#"Scenario(
    name: "tiny",
    seed: 3,
    map: (width: 60, height: 60),
    uavs: (count: 2, resource: 150.0),
    sensing: (r_uav: 10.0),
    world: explicit(
        targets: [(centre: (30.0, 30.0), radius: (5.0, 5.0), speed: 0.3)],
        obstacles: [],
    ),
)"#;

fn step_to_end(prepared: &std::sync::Arc<PreparedWorld>) -> bevy_app::App {
    let mut app = bevy_app::App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared.clone(), &swarmsearch::methods::Mtpm)
            .in_schedule(Update),
    );
    app.finish();
    app.cleanup();
    let mut n = 0;
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
        n += 1;
        assert!(n < 100_000);
    }
    app
}

fn uavs(app: &mut bevy_app::App) -> Vec<Uav> {
    let world = app.world_mut();
    let mut q = world.query::<(&swarmsearch::agents::UavId, &Uav)>();
    let mut v: Vec<_> = q.iter(world).map(|(id, u)| (id.0, u.clone())).collect();
    v.sort_by_key(|(id, _)| *id);
    v.into_iter().map(|(_, u)| u).collect()
}

#[test]
fn small_resource_every_uav_returns_and_lands() {
    let s = parse_scenario(TINY, Path::new("t.ron")).expect("valid");
    let prepared = PreparedWorld::new(&s, s.seed).expect("explicit world");
    let out = run_mission(&prepared, &swarmsearch::methods::Mtpm, Recording::default());
    assert!(!out.summary.timed_out);
    assert_eq!(out.summary.uavs, 2);
    assert_eq!(out.summary.landed, 2);
    assert_eq!(out.summary.lost, 0);
    assert_eq!(out.record.landings.len(), 2);
    // Each landing is within land_radius (1.5) of an airport.
    for e in &out.record.landings {
        let p = DVec2::new(e.x, e.y);
        let d = prepared
            .world
            .airports
            .iter()
            .map(|a| a.distance(p))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= 1.5, "landed {d} from the nearest airport");
    }
    // The tracks end landed, and after "landed" never move.
    for uav in 0..2 {
        let rows: Vec<_> = out.record.tracks.iter().filter(|r| r.uav == uav).collect();
        assert_eq!(rows.last().unwrap().mode, "landed");
        let first = rows.iter().position(|r| r.mode == "landed").unwrap();
        assert!(
            rows[..first].iter().any(|r| r.mode == "returning"),
            "UAV {uav} never returned"
        );
        for r in &rows[first..] {
            assert_eq!((r.x, r.y, r.mode), (rows[first].x, rows[first].y, "landed"));
        }
    }
    // The components: landed, resource >= 0, resource + flown = E_uav.
    let mut app = step_to_end(&prepared);
    let us = uavs(&mut app);
    for u in &us {
        assert_eq!(u.mode, UavMode::Landed);
        assert!(u.resource >= 0.0, "resource {}", u.resource);
        assert_close!(u.resource + u.flown, 150.0, 1e-9);
    }
    let steps = app.world().resource::<Mission>().step();
    assert_eq!(steps, out.summary.steps, "library runs are deterministic");
}

#[test]
fn return_rule_fires_at_the_threshold() {
    // S_e with the geodesic distance: after every step a Searching UAV has
    // e > lambda_E G + e_reserve, and the step it turns it has e <= that (or all are captured).
    let s = parse_scenario(TINY, Path::new("t.ron")).expect("valid");
    let prepared = PreparedWorld::new(&s, s.seed).expect("explicit world");
    let g = prepared.geodesic.as_ref().expect("geodesic by default");
    let p = &prepared.params;
    let mut app = bevy_app::App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared.clone(), &swarmsearch::methods::Mtpm)
            .in_schedule(Update),
    );
    app.finish();
    app.cleanup();
    let mut before = uavs(&mut app);
    let mut turned = 0;
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
        let after = uavs(&mut app);
        let all_captured = {
            let world = app.world_mut();
            let mut q = world.query::<&swarmsearch::agents::Target>();
            q.iter(world).all(|t| t.captured.is_some())
        };
        for (b, a) in before.iter().zip(&after) {
            let threshold = p.lambda_e * g.at(a.cell) + 10.0;
            if a.mode == UavMode::Searching {
                assert!(
                    a.resource > threshold,
                    "searching with e = {} <= {threshold}",
                    a.resource
                );
            }
            if b.mode == UavMode::Searching && a.mode == UavMode::Returning {
                turned += 1;
                assert!(
                    all_captured || a.resource <= threshold,
                    "turned with e = {} > {threshold}",
                    a.resource
                );
            }
        }
        before = after;
    }
    assert_eq!(turned, 2);
}

/// lambda_E = 0, e_reserve 0, a straight return and 100 cells of flight: S_e only fires at
/// e <= 0, too late. The target is 140 cells from every airport: it cannot be captured.
fn no_return_rule(hard_constraints: bool) -> std::sync::Arc<PreparedWorld> {
    let text = format!(
        r#"Scenario(
        name: "no-return-rule",
        seed: 4,
        map: (width: 200, height: 200),
        uavs: (count: 4, resource: 100.0, lambda_e: 0.0, e_reserve: 0.0, return_path: straight),
        decision: (hard_constraints: {hard_constraints}),
        sensing: (r_uav: 10.0),
        world: explicit(
            targets: [(centre: (100.0, 100.0), radius: (8.0, 8.0), speed: 0.3)],
            obstacles: [],
        ),
    )"#
    );
    let s = parse_scenario(&text, Path::new("t.ron")).expect("valid");
    PreparedWorld::new(&s, s.seed).expect("explicit world")
}

#[test]
fn without_return_rule_uavs_are_lost_and_stay_put() {
    // Without hard constraints (with them the core's reserve rule brings them home: below).
    let prepared = no_return_rule(false);
    assert!(prepared.geodesic.is_none());
    let out = run_mission(&prepared, &swarmsearch::methods::Mtpm, Recording::default());
    assert!(!out.summary.timed_out);
    assert_eq!(out.summary.captured, 0);
    assert_eq!(out.summary.lost, 4);
    assert_eq!(out.summary.landed, 0);
    assert_eq!(out.record.lost.len(), 4);
    // 100 cells of flight take between 100 / sqrt 2 and 100 steps (+1 for the loss itself).
    assert!(
        (71..=101).contains(&out.summary.steps),
        "steps {}",
        out.summary.steps
    );
    for uav in 0..4 {
        let rows: Vec<_> = out.record.tracks.iter().filter(|r| r.uav == uav).collect();
        let first = rows.iter().position(|r| r.mode == "lost").expect("lost");
        for r in &rows[first..] {
            assert_eq!(
                (r.x, r.y, r.mode),
                (rows[first].x, rows[first].y, "lost"),
                "UAV {uav} moved after loss"
            );
        }
        // It stopped far from every airport.
        let p = DVec2::new(rows[first].x, rows[first].y);
        let d = prepared
            .world
            .airports
            .iter()
            .map(|a| a.distance(p))
            .fold(f64::INFINITY, f64::min);
        assert!(d > 20.0, "UAV {uav} lost {d} from an airport");
    }
    let mut app = step_to_end(&prepared);
    for u in uavs(&mut app) {
        assert_eq!(u.mode, UavMode::Lost);
        assert!(
            u.resource >= 0.0 && u.resource < SQRT_2,
            "resource {}",
            u.resource
        );
    }
}

/// The core's reserve rule holds whatever S_e's constants say: with lambda_E = 0 and no reserve,
/// under hard constraints, every UAV is sent home in time and lands with at least the rule's
/// margin left (docs/MODEL-NOTES.md, "The reserve rule").
#[test]
fn the_reserve_rule_brings_every_uav_home_when_s_e_would_not() {
    let prepared = no_return_rule(true);
    let out = run_mission(&prepared, &swarmsearch::methods::Mtpm, Recording::default());
    assert_eq!(out.summary.lost, 0);
    assert_eq!(out.summary.landed, 4);
    let mut app = step_to_end(&prepared);
    for u in uavs(&mut app) {
        assert_eq!(u.mode, UavMode::Landed);
        // The rule's margin (32 cells) is left, and not much more: the rule sent it home as late
        // as it allows, having flown more than half its resource out and back (S_e alone, at
        // e <= 0, never sent it home).
        let margin = swarmsearch::systems::reserve::RETURN_MARGIN;
        assert!(u.resource >= margin - 1e-9, "landed with {}", u.resource);
        assert!(u.resource < margin + 4.0, "landed with {}", u.resource);
        assert!(u.flown > 50.0, "flew {}", u.flown);
    }
}

#[test]
fn candidate_set_uav_trap_falls_back_to_the_move_farthest_from_the_other_uav() {
    // No obstacle; another UAV at (52.5, 48.5). From (50, 50) heading +x the moves (1,1),
    // (1,0), (1,-1) end at (51.5, 51.5), (51.5, 50.5), (51.5, 49.5): distances sqrt(1 + 9) =
    // 3.16, sqrt(1 + 4) = 2.24, sqrt(1 + 1) = 1.41 from it, all < R_safe = 4. The fallback takes
    // the farthest, (1,1), where clearance alone (infinite for all) would take the smallest
    // turn, (1,0).
    let others = [DVec2::new(52.5, 48.5)];
    let c = constraints(&[], &others, true);
    assert_eq!(
        candidate_set(IVec2::new(50, 50), 0.0, &c),
        CandidateSet::Fallback(IVec2::new(1, 1))
    );
}
