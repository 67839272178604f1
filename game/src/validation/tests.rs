//! Small, fast versions of each validation case on PoCL. The tolerances
//! come from the full runs in docs/VALIDATION.md (each bound says which).

use std::path::Path;

use indicatif::ProgressBar;

use super::*;
use crate::output::Outcome;
use crate::scene::{Scene, load_scene};
use crate::test_device::opencl;

fn scene(file: &str, spacing: f64) -> Scene {
    load_scene(&Path::new("../data/scenes").join(file)).unwrap().at_spacing(spacing).unwrap()
}

#[test]
fn dam_break_front_follows_martin_and_moyce_within_15_percent() {
    // a/dp = 25 to T = 3
    let r = dam_break(opencl(), &scene("dam_break_2d.ron", 0.02), 3.0, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    assert!(r.front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.1), "the front only advances: {:?}", r.front);
    let end = r.front.last().unwrap();
    assert!((2.9..3.1).contains(&end.0), "{end:?}");
    assert_eq!(r.points, 4, "four experimental points up to T = 3");
    // the bound; this run is 8% off on PoCL, the full runs (T <= 6)
    // 5.7% and 7.6% at a/dp = 25 and 50 (VALIDATION.md). Without the wall's
    // Riemann pressure the front is 10-16% ahead, with summation density 30-36%.
    assert!(r.mean_error < 0.15, "mean error {}", r.mean_error);
}

#[test]
fn a_settled_tank_holds_hydrostatic_pressure_at_the_bottom() {
    // H/dp = 20 to t = 1 s
    let r = hydrostatic(opencl(), &scene("hydrostatic_tank.ron", 0.025), 1.0, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    assert_eq!(r.escaped, 0);
    let (name, _, measured, expected, error) = &r.pressures[1];
    assert_eq!(name, "p_bottom");
    assert!(error.abs() < 0.05, "bottom pressure {measured:.0} Pa against {expected:.0} Pa");
    assert!((r.surface - r.depth).abs() < 0.05 * r.depth, "surface {} of {}", r.surface, r.depth);
    assert!(r.max_speed_ratio < 0.1, "still moving: {}", r.max_speed_ratio);
}

#[test]
fn taylor_green_energy_decays_without_growing() {
    // L/dp = 25 to t = 0.3 s
    let r = taylor_green(opencl(), &scene("taylor_green.ron", 0.04), 0.3, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    assert!((r.reynolds - 100.0).abs() < 1e-9);
    let growth = r.energy.windows(2).map(|w| w[1].1 / w[0].1).fold(0.0, f64::max);
    // the particles' rearrangement at t = 0.1-0.17 s gives back stored
    // energy: +1.9% between two samples on PoCL, up to 5% in the full runs
    assert!(growth <= 1.03, "energy grew by {growth}: {:?}", r.energy);
    // `sph validate taylor-green` (to t = 1 s) is off by -2.1%, -1.1% and
    // -1.5% at L/dp = 25, 50 and 100, this run (to 0.3 s) by -2.1% (-2.4% at
    // cfl 0.15). Its window holds the strained lattice's rearrangement at
    // t = 0.1-0.17 s, which L/dp = 25 resolves worst: with the shifting
    // coefficient at 12 or 24 instead of 16 this run is +9.3% or -8.3% off.
    // 10% fails the former model (+273% here) and shifting with a
    // background pressure of 2 kPa (+32%) or 5 kPa (+84%).
    assert!(
        r.rate_error.abs() < 0.1,
        "decay rate {} against {}: {:+.1}%",
        r.fitted_rate,
        r.analytic_rate,
        100.0 * r.rate_error
    );
}

#[test]
fn spheric_probes_read_the_reservoir_and_a_dry_box() {
    // dp = 0.06 m to t = 0.25 s: the front has not reached the box yet
    let r = spheric(opencl(), &scene("spheric_test2.ron", 0.06), 0.25, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    let series = &r.run.series;
    let h4 = series.column("H4").unwrap();
    // the gauge, 0.65 m behind the dam's face, reads the column (0.54 m: nine
    // rows of 0.06 m) and then its slow fall as the collapse draws on it,
    // 0.49 m at t = 0.25 s on PoCL; never more than the column (summation
    // density's start swelled it to 0.62 m here, VALIDATION.md)
    assert!(h4.iter().all(|h| (0.45..0.56).contains(&h.1)), "reservoir gauge: {h4:?}");
    assert!(series.column("P1").unwrap().iter().all(|p| p.1 == 0.0), "the box is still dry");
    assert!(series.rows.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn a_shaken_tank_follows_linear_theory_then_sloshes_at_its_natural_frequency() {
    // L/dp = 25 to 10.5 s: three periods of shaking at 0.8 w1, then free
    let r = sloshing(opencl(), &scene("sloshing_2d.ron", 0.04), 10.5, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    assert!((r.natural_frequency - 5.3166).abs() < 1e-3, "{}", r.natural_frequency);
    // -0.65% and 7.9% on PoCL (`sph validate sloshing --quick`, VALIDATION.md);
    // the aim for the frequency is 2%. The linear peak is 43 mm.
    assert!(r.frequency_error.abs() < 0.02, "free sloshing at {} rad/s", r.fitted_frequency);
    assert!(r.elevation_error < 0.15, "elevation {:.1}% RMS off linear theory", 100.0 * r.elevation_error);
    assert!((0.035..0.05).contains(&r.linear_peak), "{}", r.linear_peak);
}

#[test]
fn a_piston_paddle_makes_waves_of_its_period_near_biesels_height() {
    // h/dp = 10, kh = 1, two periods measured at each probe
    let flume = flume_at(&scene("wave_maker_2d.ron", 0.02), 1.0, super::Paddle::Piston).unwrap();
    let r = wave_maker(opencl(), &flume, 1.0, 2.0, &ProgressBar::hidden()).unwrap();
    assert_eq!(r.run.outcome, Outcome::Stable);
    assert!((r.biesel - 0.98175).abs() < 1e-4);
    // the waves at the first probe have the paddle's period
    let eta = r.run.series.column("eta_3h").unwrap();
    let late: Vec<(f64, f64)> = eta.into_iter().filter(|p| p.0 > 2.0).collect();
    let w = 2.0 * std::f64::consts::PI / r.period;
    let fitted = metrics::fitted_frequency(&late, 0.8 * w, 1.2 * w);
    assert!((fitted / w - 1.0).abs() < 0.02, "waves at {fitted} rad/s, the paddle at {w}");
    // H/S is 16% under Biesel at this resolution (4 periods, `sph validate
    // wave-maker --resolutions 10`) and 0.9% under at h/dp = 20 (VALIDATION.md
    // 9.2): the waves are one spacing high here and lose an eighth of it in half
    // a wavelength
    assert!(r.error.abs() < 0.3, "H/S = {} against Biesel's {}", r.ratio, r.biesel);
    assert!(r.heights.iter().all(|h| h.2 > 0.5 * 0.02), "{:?}", r.heights);
}
