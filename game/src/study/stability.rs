//! Where each model goes unstable: for each row of a map (a speed of
//! sound, or a viscosity), the largest fixed time step, as a multiple of
//! the CFL step, at which a case's scene still runs to the end. A row is
//! searched, not swept: it marches along a geometric grid of time steps
//! from where the row before found its boundary until the outcome changes,
//! then bisects the bracket in log dt ([`search_row`]). Stability is taken
//! to be monotone in dt: cells below a stable one are stable, cells above
//! an unstable one unstable, and neither is run.

use indicatif::ProgressBar;

use engine::compute::OpenCLSystem;

use super::{ModelKind, Variant};
use crate::output::Outcome;
use crate::scene::Scene;
use crate::validation::{CaseRun, ValidationError, run_with_probes, run_without_energy_check};

/// The time steps of the grid, as multiples of dt_CFL: doubling from a
/// quarter to 32.
pub const DT_MULTIPLES: [f64; 8] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
/// The speeds of sound of the rows, as multiples of sqrt(2 g H) (the
/// thesis model's stiffness k = c0^2).
pub const SOUND_MULTIPLES: [f64; 6] = [1.0, 2.0, 5.0, 10.0, 20.0, 40.0];
/// DFSPH's density tolerances, the rows of its maps.
pub const DFSPH_TOLERANCES: [f64; 3] = [1e-2, 1e-3, 1e-4];
/// The dynamic viscosities (Pa s) of the thesis model's viscosity rows.
pub const VISCOSITIES: [f64; 5] = [0.01, 0.1, 0.5, 2.0, 8.0];
/// How often a row's bracket [largest stable, smallest unstable] is halved in log dt.
pub const BISECTIONS: u32 = 2;

/// One run of a map.
#[derive(Clone, Debug)]
pub struct StabilityCell {
    /// The fixed time step, a multiple of dt_CFL.
    pub dt_multiple: f64,
    /// Whether `dt_multiple` is one of the grid's (else a bisection's).
    pub on_grid: bool,
    pub outcome: Outcome,
    pub steps: u64,
    pub simulated_seconds: f64,
    pub wall_seconds: f64,
    /// max(rho / rho0 - 1) over the fluid at 50 samples of the run.
    pub max_compression: f64,
}

impl StabilityCell {
    /// Ran to the end (a recovered run did too).
    pub fn is_stable(&self) -> bool {
        !matches!(self.outcome, Outcome::Unstable { .. })
    }
}

/// What a row's search found: the largest time step that ran to the end
/// and the smallest that did not (`None`: none tried).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowBoundary {
    pub largest_stable: Option<f64>,
    pub smallest_unstable: Option<f64>,
}

/// One map: a case's scene of one model, run for `until` simulated seconds.
#[derive(Clone, Debug)]
pub struct StabilityMap {
    pub case: String,
    pub model: ModelKind,
    pub base: Scene,
    pub until: f64,
}

impl StabilityMap {
    /// Runs the scene with `row`'s changes and a fixed step of
    /// `dt_multiple` dt_CFL. An unstable run is a result, not an error.
    pub fn run(
        &self,
        cl: &OpenCLSystem,
        row: &Variant,
        dt_multiple: f64,
        on_grid: bool,
        progress: &ProgressBar,
    ) -> Result<StabilityCell, ValidationError> {
        let variant = Variant { fixed_dt_multiple: Some(dt_multiple), ..*row };
        let base = &self.base;
        let scene = variant.apply(base).map_err(|issue| ValidationError::Scene { scene: base.name.clone(), issue })?;
        let (run, _) = run_with_probes(cl, &scene, Vec::new(), self.until / 50.0, self.until, progress)?;
        Ok(StabilityCell {
            dt_multiple,
            on_grid,
            outcome: run.outcome,
            steps: run.steps,
            simulated_seconds: run.simulated_seconds,
            wall_seconds: run.wall_seconds,
            max_compression: run.max_compression,
        })
    }
}

impl StabilityMap {
    /// Runs a cell again for `until` simulated seconds, with the watch's
    /// energy check off: whether the run it stopped goes on to fail by NaN,
    /// runaway compression or escape (a true alarm), or stays bounded to
    /// the end (a false one).
    pub fn recheck(
        &self,
        cl: &OpenCLSystem,
        row: &Variant,
        dt_multiple: f64,
        until: f64,
        progress: &ProgressBar,
    ) -> Result<CaseRun, ValidationError> {
        let variant = Variant { fixed_dt_multiple: Some(dt_multiple), ..*row };
        let base = &self.base;
        let scene = variant.apply(base).map_err(|issue| ValidationError::Scene { scene: base.name.clone(), issue })?;
        run_without_energy_check(cl, &scene, until / 50.0, until, progress)
    }
}

/// The runs the energy check stopped that are run again: `count` of
/// `stopped`, spread evenly over it (all of them when there are no more).
pub fn alarm_sample<T: Clone>(stopped: &[T], count: usize) -> Vec<T> {
    if stopped.len() <= count {
        return stopped.to_vec();
    }
    (0..count).map(|i| stopped[i * stopped.len() / count].clone()).collect()
}

/// Searches one row over `grid` (ascending dt multiples), starting at
/// column `start`: from a stable cell it marches up until a run fails, from
/// an unstable one down until a run holds, then halves the bracket
/// `bisections` times at its geometric middle. `run(dt, on_grid)` runs one
/// cell. Returns the cells run, in order, and the boundary found.
pub fn search_row<E>(
    grid: &[f64],
    start: usize,
    bisections: u32,
    mut run: impl FnMut(f64, bool) -> Result<StabilityCell, E>,
) -> Result<(Vec<StabilityCell>, RowBoundary), E> {
    let mut cells = Vec::new();
    let mut boundary = RowBoundary::default();
    if grid.is_empty() {
        return Ok((cells, boundary));
    }
    let mut column = start.min(grid.len() - 1);
    let mut try_cell = |dt: f64, on_grid: bool, cells: &mut Vec<StabilityCell>| -> Result<bool, E> {
        let cell = run(dt, on_grid)?;
        let stable = cell.is_stable();
        cells.push(cell);
        Ok(stable)
    };
    if try_cell(grid[column], true, &mut cells)? {
        boundary.largest_stable = Some(grid[column]);
        while column + 1 < grid.len() {
            column += 1;
            if try_cell(grid[column], true, &mut cells)? {
                boundary.largest_stable = Some(grid[column]);
            } else {
                boundary.smallest_unstable = Some(grid[column]);
                break;
            }
        }
    } else {
        boundary.smallest_unstable = Some(grid[column]);
        while column > 0 {
            column -= 1;
            if try_cell(grid[column], true, &mut cells)? {
                boundary.largest_stable = Some(grid[column]);
                break;
            }
            boundary.smallest_unstable = Some(grid[column]);
        }
    }
    if let RowBoundary { largest_stable: Some(mut low), smallest_unstable: Some(mut high) } = boundary {
        for _ in 0..bisections {
            let middle = (low * high).sqrt();
            if try_cell(middle, false, &mut cells)? {
                low = middle;
            } else {
                high = middle;
            }
        }
        boundary = RowBoundary { largest_stable: Some(low), smallest_unstable: Some(high) };
    }
    Ok((cells, boundary))
}

/// The column of the grid where a row's search should start: the largest
/// stable grid step the row before found (its boundary moves little from
/// row to row), or the first column.
pub fn next_start(grid: &[f64], boundary: &RowBoundary) -> usize {
    boundary.largest_stable.map_or(0, |dt| grid.iter().rposition(|&g| g <= dt).unwrap_or(0))
}

/// Where `dt` lies along `grid`'s columns, in column units (column i's
/// centre at i), interpolated in log dt; clamped to the grid.
pub fn column_position(grid: &[f64], dt: f64) -> f64 {
    let Some(last) = grid.len().checked_sub(1) else { return 0.0 };
    match grid.windows(2).position(|w| dt <= w[1]) {
        _ if dt <= grid[0] => 0.0,
        Some(i) => i as f64 + (dt / grid[i]).ln() / (grid[i + 1] / grid[i]).ln(),
        None => last as f64,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::scene::load_scene;
    use crate::test_device::opencl;
    use crate::validation::{column_width, water_depth};

    fn map(file: &str, model: ModelKind, length_over_dp: f64, until: f64) -> StabilityMap {
        let scene = load_scene(&Path::new("../data/scenes").join(file)).unwrap();
        let length = if file.starts_with("dam") { column_width(&scene) } else { water_depth(&scene) };
        let base = scene.at_spacing(length.unwrap() / length_over_dp).unwrap();
        StabilityMap { case: file.into(), model, base, until }
    }

    #[test]
    fn the_improved_model_is_stable_up_to_the_cfl_step_at_every_sound_speed() {
        // the full map (docs/stability) is stable up to 4x; here 1x at the extremes of c0
        for file in ["dam_break_2d.ron", "hydrostatic_tank.ron"] {
            let map = map(file, ModelKind::Improved, 10.0, 0.1);
            for sound in [SOUND_MULTIPLES[1], SOUND_MULTIPLES[3]] {
                let row = Variant { sound_multiple: Some(sound), ..Variant::default() };
                let cell = map.run(opencl(), &row, 1.0, true, &ProgressBar::hidden()).unwrap();
                assert_eq!(cell.outcome, Outcome::Stable, "{file} at c0 = {sound}x");
                assert!(cell.max_compression.is_finite() && cell.simulated_seconds >= 0.1 - 1e-9);
            }
        }
    }

    #[test]
    fn the_thesis_model_at_eight_times_the_cfl_step_fails_and_says_where_without_nan() {
        let map = map("dam_break_2d_thesis.ron", ModelKind::Thesis, 10.0, 0.2);
        let row = Variant { sound_multiple: Some(10.0), ..Variant::default() };
        let cell = map.run(opencl(), &row, 8.0, true, &ProgressBar::hidden()).unwrap();
        let Outcome::Unstable { step, time, cause, .. } = &cell.outcome else {
            panic!("expected a detected failure, got {:?}", cell.outcome);
        };
        assert!(*step > 0 && *time > 0.0 && *time < 0.2 && !cause.is_empty(), "{:?}", cell.outcome);
        let json = serde_json::to_string(&cell.outcome).unwrap();
        assert!(!json.contains("NaN") && !json.contains("null"), "{json}");
        assert!(cell.max_compression.is_finite());
    }

    /// A cell whose run is stable exactly below `threshold`.
    fn fake(threshold: f64) -> impl FnMut(f64, bool) -> Result<StabilityCell, ()> {
        move |dt_multiple, on_grid| {
            let outcome = if dt_multiple < threshold {
                Outcome::Stable
            } else {
                Outcome::Unstable {
                    step: 1,
                    time: 0.0,
                    check: "energy".into(),
                    cause: String::new(),
                    worst_particle: None,
                    retries: 0,
                    halvings_began_with: None,
                }
            };
            Ok(StabilityCell {
                dt_multiple,
                on_grid,
                outcome,
                steps: 1,
                simulated_seconds: 0.0,
                wall_seconds: 0.0,
                max_compression: 0.0,
            })
        }
    }

    #[test]
    fn a_row_marches_to_its_boundary_then_bisects_it() {
        let (cells, boundary) = search_row(&DT_MULTIPLES, 2, 2, fake(3.0)).unwrap();
        let tried: Vec<(f64, bool)> = cells.iter().map(|c| (c.dt_multiple, c.on_grid)).collect();
        // up from 1x: 1 and 2 hold, 4 fails; then sqrt(8) = 2.83 holds, sqrt(2.83 * 4) = 3.36 fails
        assert_eq!(&tried[..3], &[(1.0, true), (2.0, true), (4.0, true)]);
        assert!(tried[3..].iter().all(|&(_, grid)| !grid) && tried.len() == 5);
        let (low, high) = (boundary.largest_stable.unwrap(), boundary.smallest_unstable.unwrap());
        assert!(low < 3.0 && high >= 3.0 && high / low < 2f64.powf(0.26), "{boundary:?}");
        assert_eq!(next_start(&DT_MULTIPLES, &boundary), 3, "the next row starts at 2x");

        // from an unstable start it marches down
        let (cells, boundary) = search_row(&DT_MULTIPLES, 5, 0, fake(1.5)).unwrap();
        assert_eq!(cells.iter().map(|c| c.dt_multiple).collect::<Vec<_>>(), [8.0, 4.0, 2.0, 1.0]);
        assert_eq!(boundary, RowBoundary { largest_stable: Some(1.0), smallest_unstable: Some(2.0) });

        // stable everywhere, unstable everywhere: one side of the bracket only
        let (_, all) = search_row(&DT_MULTIPLES, 0, 2, fake(100.0)).unwrap();
        assert_eq!(all, RowBoundary { largest_stable: Some(32.0), smallest_unstable: None });
        let (cells, none) = search_row(&DT_MULTIPLES, 3, 2, fake(0.1)).unwrap();
        assert_eq!((none, cells.len()), (RowBoundary { largest_stable: None, smallest_unstable: Some(0.25) }, 4));
    }

    #[test]
    fn the_alarm_sample_spreads_over_the_stopped_runs() {
        assert_eq!(alarm_sample(&[1, 2, 3], 5), [1, 2, 3]);
        assert_eq!(alarm_sample(&(0..10).collect::<Vec<_>>(), 4), [0, 2, 5, 7]);
    }

    #[test]
    fn a_time_step_has_a_place_along_the_grid() {
        assert_eq!(column_position(&DT_MULTIPLES, 1.0), 2.0);
        assert!((column_position(&DT_MULTIPLES, 2f64.sqrt()) - 2.5).abs() < 1e-12);
        assert_eq!(column_position(&DT_MULTIPLES, 0.1), 0.0);
        assert_eq!(column_position(&DT_MULTIPLES, 100.0), 7.0);
    }
}
