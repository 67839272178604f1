//! `sph validate convergence`: every validation case over its ladder of
//! resolutions (`Case::ladder`), the improved model; per case a log-log
//! chart of each quantity's error (or change, `Judged::SelfConvergence`)
//! against the spacing with its observed order, and `convergence.csv`.

use std::fmt::Write as _;

use engine::compute::OpenCLSystem;

use super::run::progress_bar;
use super::validate::{CaseScene, ValidateArgs};
use super::verbosity::say;
use crate::error::GameError;
use crate::output::{Outcome, OutputError, write_bytes};
use crate::plot::{Axes, ChartText, Series, SeriesStyle, line_chart};
use crate::sph::Stop;
use crate::validation::{self, Case, CaseConvergence, Judged, ModelKind};

const CSV_HEADER: &str = "case,quantity,unit,judged,resolution,spacing_m,value,charted,outcome";

/// Runs the ladders; false if a run was unstable (its rung is left out of
/// the orders and charts).
pub fn convergence(cl: &OpenCLSystem, args: &ValidateArgs) -> Result<bool, GameError> {
    let dir = args.out.join("convergence");
    std::fs::create_dir_all(&dir).map_err(OutputError::at(&dir))?;
    let footer = super::made_on(&cl.device().label());
    let mut csv = format!("{CSV_HEADER}\n");
    let mut table = String::new();
    let mut all_stable = true;
    for case in Case::ALL {
        let base = CaseScene::load(&args.scenes, case, ModelKind::Improved)?;
        let ladder = case.ladder();
        let mut result = CaseConvergence::new(case);
        let mut rows = Vec::new();
        let levels = if args.quick { 2 } else { args.levels as usize };
        for &resolution in &ladder.resolutions[..levels] {
            let scene = base.at(resolution)?;
            let spacing = scene.spacing;
            let progress = progress_bar(Stop::Time(ladder.until));
            progress.set_message(format!("convergence: {case} at {resolution}"));
            let runs = match case {
                Case::DamBreak => {
                    let r = validation::dam_break(cl, &scene, ladder.until, &progress)?;
                    result.add_dam_break(spacing, &r);
                    vec![r.run]
                }
                Case::Hydrostatic => {
                    let r = validation::hydrostatic(cl, &scene, ladder.until, &progress)?;
                    result.add_hydrostatic(spacing, &r);
                    vec![r.run]
                }
                Case::TaylorGreen => {
                    let r = validation::taylor_green(cl, &scene, ladder.until, &progress)?;
                    result.add_taylor_green(spacing, &r);
                    vec![r.run]
                }
                Case::Spheric2 => {
                    let r = validation::spheric(cl, &scene, ladder.until, &progress)?;
                    result.add_spheric(spacing, &r);
                    vec![r.run]
                }
                Case::Sloshing => {
                    let r = validation::sloshing(cl, &scene, ladder.until, &progress)?;
                    result.add_sloshing(spacing, &r);
                    vec![r.run]
                }
                Case::WaveMaker => {
                    let mut runs = Vec::new();
                    for kh in validation::wave_maker::WAVE_NUMBERS {
                        let flume = validation::flume_at(&scene, kh, validation::Paddle::Piston)?;
                        runs.push(validation::wave_maker(cl, &flume, kh, ladder.until, &progress)?);
                    }
                    result.add_wave_maker(spacing, &runs);
                    runs.into_iter().map(|r| r.run).collect()
                }
            };
            progress.finish_and_clear();
            // a rung of several runs (the wave maker's kh) fails with its first failed run
            let failed =
                runs.iter().map(|r| &r.outcome).find(|o| !matches!(o, Outcome::Stable | Outcome::Recovered { .. }));
            let outcome = match failed {
                None => "stable".to_string(),
                Some(other) => {
                    all_stable = false;
                    // a failed run's values say nothing about convergence
                    result.drop_last();
                    match other {
                        Outcome::Unstable { step, time, .. } => format!("unstable at step {step} (t = {time:.4} s)"),
                        other => other.word().to_string(),
                    }
                }
            };
            let _ = writeln!(
                table,
                "{case} at {resolution} (dp = {spacing:.4} m, {} fluid): {outcome}, {:.1} wall s",
                runs.iter().map(|r| r.particles).max().unwrap_or(0),
                runs.iter().map(|r| r.wall_seconds).sum::<f64>()
            );
            rows.push((resolution, spacing, outcome));
        }
        for q in &result.quantities {
            let charted = q.charted();
            for (k, &(spacing, value)) in q.values.iter().enumerate() {
                let (resolution, _, outcome) = rows.iter().find(|r| r.1 == spacing).cloned().unwrap_or_default();
                let shown = charted.get(k).map_or(String::new(), |p| super::csv_value(p.1));
                let judged = match q.judged {
                    Judged::Error => "error",
                    Judged::SelfConvergence => "change",
                };
                let _ = writeln!(
                    csv,
                    "{case},\"{}\",{},{judged},{resolution},{spacing},{},{shown},{outcome}",
                    q.name,
                    q.unit,
                    super::csv_value(value)
                );
            }
            let finest = q.finest().map_or("-".to_string(), |v| match q.judged {
                Judged::Error => super::percent(v),
                Judged::SelfConvergence => format!("{v:.4} {}", q.unit),
            });
            let what = if q.judged == Judged::Error { "error at the finest" } else { "last change" };
            let _ = writeln!(table, "  {}: observed order {:.2}, {what} {finest}", q.name, q.order());
        }
        chart(&dir, case, &result, &footer)?;
        // each case's results are kept as soon as it is done (a long ladder may be stopped)
        write_bytes(&dir.join("convergence.csv"), csv.as_bytes())?;
        print!("{table}");
        table.clear();
    }
    say!("wrote {}", dir.display());
    Ok(all_stable)
}

/// `DIR/CASE.png`: each quantity's error or relative change against the spacing, log-log.
fn chart(dir: &std::path::Path, case: Case, result: &CaseConvergence, footer: &str) -> Result<(), GameError> {
    let series: Vec<Series> = result
        .quantities
        .iter()
        .map(|q| Series {
            name: format!("{} (order {:.2})", q.name, q.order()),
            points: q.relative(),
            style: SeriesStyle::Line,
        })
        .collect();
    let y_label = if result.quantities.iter().any(|q| q.judged == Judged::SelfConvergence) {
        "change to the next finer spacing, over the finest value"
    } else {
        "|relative error|"
    };
    let text = ChartText {
        title: format!("Convergence: {case}"),
        x_label: "particle spacing dp (m)".into(),
        y_label: y_label.into(),
        footer: footer.into(),
    };
    line_chart(&dir.join(format!("{case}.png")), &text, &series, Axes::LogLog)?;
    Ok(())
}
