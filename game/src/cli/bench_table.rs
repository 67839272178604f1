//! One timed row of `sph bench` and its two printed forms: the table on
//! the terminal and the CSV.

use std::fmt::Write as _;

use super::bench::SearchChoice;
use crate::sph::{SolverStats, Stage, StageTimings};

/// One size and search, timed.
pub(super) struct Row {
    pub(super) search: SearchChoice,
    pub(super) fluid: usize,
    pub(super) boundary: usize,
    pub(super) spacing: f64,
    pub(super) timings: StageTimings,
    pub(super) wall_ms: f64,
    pub(super) bytes: u64,
    /// Of `bytes`, the retry snapshot's where it is on the device (it goes
    /// to host memory where the device has no room for it).
    pub(super) snapshot_bytes: u64,
    pub(super) overflow: u32,
    /// DFSPH's iterations over the timed steps.
    pub(super) solver: Option<SolverStats>,
}

impl Row {
    pub(super) fn particles(&self) -> usize {
        self.fluid + self.boundary
    }

    /// Wall time not spent in kernels: launches, the checks, the host.
    fn host_ms(&self) -> f64 {
        (self.wall_ms - self.timings.total_per_step()).max(0.0)
    }

    fn fluid_rate(&self) -> f64 {
        self.fluid as f64 / (self.wall_ms * 1e-3)
    }

    fn bytes_per_particle(&self) -> f64 {
        self.bytes as f64 / self.particles() as f64
    }

    /// Bytes per particle with the retry snapshot in host memory: the least the run needs.
    fn least_bytes_per_particle(&self) -> f64 {
        (self.bytes - self.snapshot_bytes) as f64 / self.particles() as f64
    }

    /// The row's totals after its stages, in the columns' order: kernel,
    /// wall and host ms a step, fluid particle-steps a second, bytes a
    /// particle and the least of them.
    fn totals(&self) -> [f64; 6] {
        [
            self.timings.total_per_step(),
            self.wall_ms,
            self.host_ms(),
            self.fluid_rate(),
            self.bytes_per_particle(),
            self.least_bytes_per_particle(),
        ]
    }
}

pub(super) fn header() -> String {
    let mut header = format!("{:<20} {:>9} {:>9} {:>9}", "search", "fluid", "boundary", "spacing");
    for stage in Stage::ALL {
        header += &format!(" {:>9}", short(stage));
    }
    header
        + &format!(
            " {:>9} {:>9} {:>9} {:>11} {:>7} {:>9}",
            "kernel ms", "wall ms", "host ms", "fluid p-s/s", "B/part", "B/p least"
        )
}

pub(super) fn line(row: &Row) -> String {
    let mut line = format!("{:<20} {:>9} {:>9} {:>9.5}", row.search.name(), row.fluid, row.boundary, row.spacing);
    for stage in Stage::ALL {
        line += &format!(" {:>9.3}", row.timings.per_step(stage));
    }
    let [kernel, wall, host, rate, bytes, least] = row.totals();
    line + &format!(" {kernel:>9.3} {wall:>9.3} {host:>9.3} {rate:>11.3e} {bytes:>7.1} {least:>9.1}")
}

pub(super) fn csv(rows: &[Row]) -> String {
    let mut text = String::from("search,fluid,boundary,spacing");
    for stage in Stage::ALL {
        text += &format!(",{}_ms", stage.name());
    }
    text += ",kernel_ms,wall_ms,host_ms,fluid_particle_steps_per_s,bytes_per_particle,least_bytes_per_particle\n";
    for row in rows {
        let _ = write!(text, "{},{},{},{}", row.search.name(), row.fluid, row.boundary, row.spacing);
        for stage in Stage::ALL {
            let _ = write!(text, ",{:.5}", row.timings.per_step(stage));
        }
        let [kernel, wall, host, rate, bytes, least] = row.totals();
        let _ = writeln!(text, ",{kernel:.5},{wall:.5},{host:.5},{rate:.4e},{bytes:.1},{least:.1}");
    }
    text
}

fn short(stage: Stage) -> &'static str {
    match stage {
        Stage::HashParticles => "hash",
        Stage::Sort => "sort",
        Stage::SortPostPass => "reorder",
        Stage::FindIndex => "index",
        Stage::IndexPostPass => "idx_post",
        Stage::NeighbourMap => "neighbour",
        Stage::DensityRate => "rate",
        Stage::DensityPressure => "density",
        Stage::Acceleration => "accel",
        Stage::Interaction => "interact",
        Stage::Health => "health",
        Stage::Snapshot => "snapshot",
        Stage::Integrate => "integrate",
        Stage::Shift => "shift",
        Stage::DfsphFactor => "factor",
        Stage::DivergenceSolve => "div_solve",
        Stage::DensitySolve => "rho_solve",
        Stage::Bodies => "bodies",
    }
}
