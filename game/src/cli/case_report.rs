//! What `sph validate` writes of one case: the per-run table
//! (`errors.csv`), the series (`series.csv`), the charts and the printed
//! lines, filled run by run.

use std::fmt::Write as _;
use std::path::Path;

use indicatif::ProgressBar;

use engine::compute::OpenCLSystem;

use super::verbosity::say;
use super::{csv_value, percent};
use crate::error::GameError;
use crate::output::{Outcome, write_bytes};
use crate::plot::{Axes, ChartText, PlotError, Series, SeriesStyle, line_chart};
use crate::scene::Scene;
use crate::validation::{self, Case, CaseRun, Paddle, experiment, wave_maker};

/// A run's row in a case's table: everything but the case's own errors.
fn run_columns(model: &str, resolution: f64, run: &CaseRun) -> String {
    let outcome = match &run.outcome {
        Outcome::Stable => "stable".to_string(),
        Outcome::Recovered { retries } => format!("recovered after {retries} retries"),
        Outcome::Unstable { step, time, .. } => format!("unstable at step {step} (t = {time:.4} s)"),
        Outcome::Interrupted { step, time } => format!("interrupted at step {step} (t = {time:.4} s)"),
        Outcome::Error { cause } => format!("error: {cause}"),
    };
    format!(
        "{model},{resolution},{},{},{},{},{:.2},{:.3},{:.4e},{outcome}",
        run.spacing,
        run.particles,
        run.boundary_particles,
        run.steps,
        run.wall_seconds,
        run.wall_per_simulated_second(),
        run.particle_steps_per_second()
    )
}

/// The sloshing chart's line of linear potential theory.
const LINEAR_THEORY: &str = "linear potential theory";

const RUN_HEADER: &str = "model,resolution,spacing,particles,boundary_particles,steps,wall_s,wall_s_per_simulated_s,particle_steps_per_s,outcome";

/// What a case accumulates over its runs: CSV text, plot series and the
/// printed table.
pub(super) struct CaseReport {
    case: Case,
    /// The charts' footer: what made them.
    footer: String,
    /// The per-run table (errors.csv).
    rows: String,
    /// The series of all runs (one CSV, long format).
    series_csv: String,
    /// Plot series by chart file name.
    charts: Vec<(&'static str, ChartText, Vec<Series>, bool)>,
    pub(super) table: String,
    pub(super) stable: bool,
    /// The wave maker's kh (`--kh`; [`wave_maker::WAVE_NUMBERS`] by default).
    pub(super) wave_numbers: Vec<f64>,
    /// The wave maker's paddle (`--paddle`).
    paddle: Paddle,
}

impl CaseReport {
    pub(super) fn new(case: Case, footer: String) -> Self {
        let (errors_header, series_header) = match case {
            Case::DamBreak => {
                ("mean_front_error,points,fitted_delay_T,error_with_fitted_delay", "model,resolution,T,Z")
            }
            Case::Hydrostatic => (
                "surface_m,p_mid_error,p_bottom_error,max_density_error,interior_density_error,max_speed_over_sqrt_gH,escaped",
                "model,resolution,time,p_mid_pa,p_bottom_pa,surface_m",
            ),
            Case::TaylorGreen => {
                ("reynolds,analytic_rate,fitted_rate,rate_error", "model,resolution,time,energy_ratio")
            }
            Case::Spheric2 => ("peaks", "model,resolution,time,probe,value"),
            Case::Sloshing => (
                "natural_frequency,fitted_frequency,frequency_error,linear_peak_m,elevation_error",
                "model,resolution,time,eta_m,linear_eta_m",
            ),
            Case::WaveMaker => {
                ("kh,period_s,stroke_m,biesel,ratio,error,probe_heights_m", "model,resolution,kh,time,probe,eta_m")
            }
        };
        let mut report = Self {
            case,
            footer,
            rows: format!("{RUN_HEADER},{errors_header}\n"),
            series_csv: format!("{series_header}\n"),
            charts: Vec::new(),
            table: String::new(),
            stable: true,
            wave_numbers: wave_maker::WAVE_NUMBERS.to_vec(),
            paddle: Paddle::default(),
        };
        report.start_charts();
        report
    }

    /// The report of the wave maker with `paddle` (its charts say which).
    pub(super) fn with_paddle(mut self, paddle: Paddle) -> Self {
        self.paddle = paddle;
        self.charts.clear();
        self.start_charts();
        self
    }

    fn start_charts(&mut self) {
        let footer = self.footer.clone();
        let text = |title: &str, x: &str, y: &str| ChartText {
            title: title.into(),
            x_label: x.into(),
            y_label: y.into(),
            footer: footer.clone(),
        };
        self.charts = match self.case {
            Case::DamBreak => {
                let experiment = Series {
                    name: "Martin & Moyce 1952 (a = 2.25 in)".into(),
                    points: experiment::martin_moyce(experiment::MARTIN_MOYCE_A225),
                    style: SeriesStyle::Markers,
                };
                vec![(
                    "front.png",
                    text("Dam break: surge front", "T = t sqrt(2g/a)", "Z = z/a"),
                    vec![experiment],
                    false,
                )]
            }
            Case::Hydrostatic => vec![(
                "pressure.png",
                text("Hydrostatic tank: probe pressure over rho0 g d", "t (s)", "p / (rho0 g d)"),
                vec![Series { name: "hydrostatic".into(), points: vec![(0.0, 1.0)], style: SeriesStyle::Line }],
                false,
            )],
            Case::TaylorGreen => vec![(
                "energy.png",
                text("Taylor-Green vortex, Re = 100: kinetic energy", "t (s)", "E / E0"),
                vec![],
                true,
            )],
            Case::Spheric2 => vec![
                ("pressure.png", text("SPHERIC test 2: pressure on the box", "t (s)", "p (Pa)"), vec![], false),
                ("heights.png", text("SPHERIC test 2: water heights", "t (s)", "h (m)"), vec![], false),
            ],
            Case::Sloshing => vec![(
                "elevation.png",
                text("Sloshing tank: elevation 5% of L from the wall", "t (s)", "eta (m)"),
                vec![],
                false,
            )],
            Case::WaveMaker => {
                let paddle = self.paddle;
                let curve = (0..=60).map(|k| 0.25 + 2.0 * k as f64 / 60.0).map(|kh| (kh, paddle.transfer(kh)));
                let title = |what: &str| format!("{} wave maker: {what}", paddle.label());
                vec![
                    (
                        "transfer.png",
                        text(&title("wave height over stroke"), "kh", "H / S"),
                        vec![Series { name: "Biesel".into(), points: curve.collect(), style: SeriesStyle::Line }],
                        false,
                    ),
                    ("elevation.png", text(&title("elevation 3h from the paddle"), "t (s)", "eta (m)"), vec![], false),
                ]
            }
        };
    }

    pub(super) fn run(
        &mut self,
        cl: &OpenCLSystem,
        model: &str,
        resolution: f64,
        scene: &Scene,
        until: f64,
        progress: &ProgressBar,
    ) -> Result<(), GameError> {
        let label = format!("{model} {resolution}");
        let runs: Vec<(CaseRun, String)> = match self.case {
            Case::DamBreak => {
                let r = validation::dam_break(cl, scene, until, progress)?;
                for (t, z) in &r.front {
                    let _ = writeln!(self.series_csv, "{model},{resolution},{t:.4},{z:.5}");
                }
                self.charts[0].2.push(Series {
                    name: label.clone(),
                    points: r.front.clone(),
                    style: SeriesStyle::Line,
                });
                let _ = writeln!(
                    self.table,
                    "dam break {model:>8} a/dp = {resolution:>5}: mean front error {:>6} over {} points ({} fluid, {:.1} wall s){}",
                    percent(r.mean_error),
                    r.points,
                    r.run.particles,
                    r.run.wall_seconds,
                    if r.fitted_delay.is_finite() {
                        format!("; {} if released T = {:.2} later", percent(r.delayed_error), r.fitted_delay)
                    } else {
                        String::new()
                    }
                );
                let delay = format!("{},{}", csv_value(r.fitted_delay), csv_value(r.delayed_error));
                vec![(r.run, format!("{},{},{delay}", csv_value(r.mean_error), r.points))]
            }
            Case::Hydrostatic => {
                let r = validation::hydrostatic(cl, scene, until, progress)?;
                let columns: Vec<Vec<(f64, f64)>> = ["p_mid", "p_bottom", "surface"]
                    .iter()
                    .map(|n| r.run.series.column(n).unwrap_or_default())
                    .collect();
                for (k, &(t, p_mid)) in columns[0].iter().enumerate() {
                    let _ = writeln!(
                        self.series_csv,
                        "{model},{resolution},{t:.4},{p_mid:.2},{:.2},{:.5}",
                        columns[1][k].1, columns[2][k].1
                    );
                }
                let g = scene.physics.gravity[1].abs();
                for (c, (name, y, ..)) in r.pressures.iter().enumerate() {
                    let points = columns[c]
                        .iter()
                        .map(|&(t, p)| (t, p / (scene.physics.rest_density * g * (r.surface - y))))
                        .collect();
                    self.charts[0].2.push(Series { name: format!("{name} {label}"), points, style: SeriesStyle::Line });
                }
                let _ = writeln!(
                    self.table,
                    "hydrostatic H/dp = {resolution:>4}: p_mid {:+.2}%, p_bottom {:+.2}%, max |rho/rho0-1| {:.2}% (interior {:.2}%), max |v|/sqrt(gH) {:.4}, {} escaped",
                    100.0 * r.pressures[0].4,
                    100.0 * r.pressures[1].4,
                    100.0 * r.max_density_error,
                    100.0 * r.interior_density_error,
                    r.max_speed_ratio,
                    r.escaped
                );
                let errors = format!(
                    "{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{}",
                    r.surface,
                    r.pressures[0].4,
                    r.pressures[1].4,
                    r.max_density_error,
                    r.interior_density_error,
                    r.max_speed_ratio,
                    r.escaped
                );
                vec![(r.run, errors)]
            }
            Case::TaylorGreen => {
                let r = validation::taylor_green(cl, scene, until, progress)?;
                for (t, e) in &r.energy {
                    let _ = writeln!(self.series_csv, "{model},{resolution},{t:.4},{e:.6e}");
                }
                if self.charts[0].2.is_empty() {
                    let analytic =
                        (0..=100).map(|k| k as f64 * until / 100.0).map(|t| (t, (-r.analytic_rate * t).exp()));
                    self.charts[0].2.push(Series {
                        name: "exp(-16 pi^2 t / Re)".into(),
                        points: analytic.collect(),
                        style: SeriesStyle::Line,
                    });
                }
                self.charts[0].2.push(Series {
                    name: label.clone(),
                    points: r.energy.clone(),
                    style: SeriesStyle::Line,
                });
                let _ = writeln!(
                    self.table,
                    "taylor-green L/dp = {resolution:>5}: decay rate {:.4} 1/s against {:.4} (Re = {:.0}): {:+.1}%",
                    r.fitted_rate,
                    r.analytic_rate,
                    r.reynolds,
                    100.0 * r.rate_error
                );
                vec![(
                    r.run,
                    format!("{:.2},{:.6},{:.6},{:.5}", r.reynolds, r.analytic_rate, r.fitted_rate, r.rate_error),
                )]
            }
            Case::Spheric2 => {
                let r = validation::spheric(cl, scene, until, progress)?;
                let series = &r.run.series;
                for (t, row) in series.times.iter().zip(&series.rows) {
                    for (name, v) in series.names.iter().zip(row) {
                        let _ = writeln!(self.series_csv, "{model},{resolution},{t:.4},{name},{v:.5e}");
                    }
                }
                for (name, chart) in [("P1", 0), ("P3", 0), ("H2", 1), ("H4", 1)] {
                    if let Some(points) = series.column(name) {
                        self.charts[chart].2.push(Series {
                            name: format!("{name} dp = {resolution} m"),
                            points,
                            style: SeriesStyle::Line,
                        });
                    }
                }
                let peaks: Vec<String> = r.peaks.iter().map(|(n, v)| format!("{n} {v:.4e}")).collect();
                let _ = writeln!(
                    self.table,
                    "spheric2 dp = {resolution} m: {} fluid + {} boundary, {:.2} ms/step; peaks: {}",
                    r.run.particles,
                    r.run.boundary_particles,
                    1000.0 * r.run.wall_seconds / r.run.steps.max(1) as f64,
                    peaks.join(", ")
                );
                vec![(r.run, peaks.join(";"))]
            }
            Case::Sloshing => {
                let r = validation::sloshing(cl, scene, until, progress)?;
                for (&(t, eta), &(_, linear)) in r.elevation.iter().zip(&r.linear) {
                    let _ = writeln!(self.series_csv, "{model},{resolution},{t:.4},{eta:.6},{linear:.6}");
                }
                if !self.charts[0].2.iter().any(|s| s.name == LINEAR_THEORY) {
                    // the same motion at every resolution: one theory line
                    self.charts[0].2.insert(
                        0,
                        Series { name: LINEAR_THEORY.into(), points: r.linear.clone(), style: SeriesStyle::Line },
                    );
                }
                self.charts[0].2.push(Series {
                    name: label.clone(),
                    points: r.elevation.clone(),
                    style: SeriesStyle::Line,
                });
                let _ = writeln!(
                    self.table,
                    "sloshing {model:>8} L/dp = {resolution:>5}: free sloshing at {:.4} rad/s against w1 = {:.4}: {:+.2}%; elevation while shaken {:.1}% RMS of its {:.1} mm peak ({} fluid, {:.1} wall s)",
                    r.fitted_frequency,
                    r.natural_frequency,
                    100.0 * r.frequency_error,
                    100.0 * r.elevation_error,
                    1000.0 * r.linear_peak,
                    r.run.particles,
                    r.run.wall_seconds
                );
                let errors = format!(
                    "{:.6},{},{},{:.6},{}",
                    r.natural_frequency,
                    csv_value(r.fitted_frequency),
                    csv_value(r.frequency_error),
                    r.linear_peak,
                    csv_value(r.elevation_error)
                );
                vec![(r.run, errors)]
            }
            Case::WaveMaker => {
                let mut runs = Vec::new();
                let mut transfer = Vec::new();
                for kh in self.wave_numbers.clone() {
                    let flume = validation::flume_at(scene, kh, self.paddle)?;
                    progress.set_message(format!("wave maker {model} at {resolution}, kh = {kh}"));
                    let r = validation::wave_maker(cl, &flume, kh, until, progress)?;
                    let series = &r.run.series;
                    for (t, row) in series.times.iter().zip(&series.rows) {
                        for (name, v) in series.names.iter().zip(row) {
                            let _ = writeln!(self.series_csv, "{model},{resolution},{kh},{t:.4},{name},{v:.6}");
                        }
                    }
                    // one kh's elevation at each resolution: kh = 1 if it runs, else the first
                    let charted = if self.wave_numbers.contains(&1.0) { 1.0 } else { self.wave_numbers[0] };
                    if kh == charted {
                        let still = series.column("eta_3h").unwrap_or_default();
                        let level = still.first().map_or(0.0, |p| p.1);
                        let points = still.iter().map(|&(t, h)| (t, h - level)).collect();
                        let name = format!("{label}, kh = {kh}");
                        self.charts[1].2.push(Series { name, points, style: SeriesStyle::Line });
                    }
                    transfer.push((kh, r.ratio));
                    let heights: Vec<String> = r.heights.iter().map(|h| format!("{:.1}", 1000.0 * h.2)).collect();
                    let _ = writeln!(
                        self.table,
                        "wave maker ({}) h/dp = {resolution:>4} kh = {kh:.1}: H/S = {:.3} against Biesel {:.3}: {:+.1}% (H {} mm at the probes; {} fluid, {:.1} wall s)",
                        r.paddle.name(),
                        r.ratio,
                        r.biesel,
                        100.0 * r.error,
                        heights.join(", "),
                        r.run.particles,
                        r.run.wall_seconds
                    );
                    let csv_heights: Vec<String> = r.heights.iter().map(|h| csv_value(h.2)).collect();
                    let errors = format!(
                        "{kh},{:.5},{:.5},{:.5},{},{},{}",
                        r.period,
                        r.stroke,
                        r.biesel,
                        csv_value(r.ratio),
                        csv_value(r.error),
                        csv_heights.join(";")
                    );
                    runs.push((r.run, errors));
                }
                self.charts[0].2.push(Series { name: label.clone(), points: transfer, style: SeriesStyle::Markers });
                runs
            }
        };
        for (run, errors) in runs {
            if let Outcome::Unstable { step, time, cause, .. } = &run.outcome {
                self.stable = false;
                let _ = writeln!(self.table, "  unstable at step {step} (t = {time:.5} s): {cause}");
            }
            let _ = writeln!(self.rows, "{},{errors}", run_columns(model, resolution, &run));
        }
        Ok(())
    }

    pub(super) fn write(&mut self, dir: &Path) -> Result<(), GameError> {
        let write = |name: &str, text: &str| {
            let path = dir.join(name);
            write_bytes(&path, text.as_bytes())
        };
        write("errors.csv", &self.rows)?;
        write("series.csv", &self.series_csv)?;
        if self.case == Case::Hydrostatic {
            // the analytic line spans the runs
            let end = self.charts[0].2.iter().flat_map(|s| s.points.last()).map(|p| p.0).fold(0.0, f64::max);
            self.charts[0].2[0].points = vec![(0.0, 1.0), (end, 1.0)];
        }
        for (file, text, series, log_y) in &self.charts {
            match line_chart(&dir.join(file), text, series, if *log_y { Axes::LogY } else { Axes::Linear }) {
                // every run so far failed before its first sample, or none has a
                // point its axes can show: the table says why
                Err(PlotError::NoData { what, .. }) => say!("note: {file} is not drawn ({what})"),
                drawn => drawn?,
            }
        }
        Ok(())
    }
}
