//! The host side of DFSPH's pressure solver (kernels/dfsph.cl; Bender &
//! Koschier 2017): the kernels of one solve, enqueued without a read
//! between its iterations. The iterations after the solve has converged
//! return at once on the device.

use engine::compute::ComputeError;

use super::kernel_args::{Binding, NamedKernel};
use super::model::HEALTH_GROUP;
use super::pipeline::Launcher;
use super::{Model, Stage, StepRecord};

/// Work-group size of `dfsph_check` (CHECK_GROUP in kernels/dfsph.cl).
const CHECK_GROUP: usize = 256;

/// Which of DFSPH's two solves (the `divergence` argument of its kernels).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solve {
    /// The predicted density to rest density (in the step, before the positions move).
    Density = 0,
    /// The velocity field divergence-free (at the state a step reached).
    Divergence = 1,
}

impl Solve {
    fn stage(self) -> Stage {
        match self {
            Solve::Density => Stage::DensitySolve,
            Solve::Divergence => Stage::DivergenceSolve,
        }
    }
}

/// The solver's kernels, bound to the pipeline's buffers.
pub struct DfsphSolver {
    begin: NamedKernel,
    stiffness: NamedKernel,
    velocity: NamedKernel,
    check: NamedKernel,
    end: NamedKernel,
    predict: NamedKernel,
    max_iterations: u32,
    /// The iterations enqueued per solve ([`budget`]).
    budgets: Budgets,
}

/// The iterations enqueued for each solve of a step: each solve by its own
/// recent need, as the divergence solve often needs one iteration where
/// the density solve needs a dozen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budgets {
    pub density: u32,
    pub divergence: u32,
}

impl Budgets {
    /// `iterations` for both solves.
    pub fn both(iterations: u32) -> Self {
        Self { density: iterations, divergence: iterations }
    }

    /// After a batch whose solves took at most `record`'s iterations, each
    /// solve's [`budget`].
    pub fn after(record: &StepRecord, max_iterations: u32) -> Self {
        Self {
            density: budget(record.density_iterations_max, max_iterations),
            divergence: budget(record.divergence_iterations_max, max_iterations),
        }
    }

    /// Twice as many for each solve: the budget a batch runs again with
    /// after one of its solves ran out (each is still capped at
    /// `max_iterations`, where a solve is no longer short but unconverged).
    pub fn doubled(self) -> Self {
        Self { density: self.density.saturating_mul(2), divergence: self.divergence.saturating_mul(2) }
    }

    fn of(self, solve: Solve) -> u32 {
        match solve {
            Solve::Density => self.density,
            Solve::Divergence => self.divergence,
        }
    }
}

/// The iterations to enqueue per solve after a batch whose solves took at
/// most `most`: a quarter as many again and two more, up to
/// `max_iterations`. A solve that needs more is marked short on the device
/// and its batch run again with twice the budget ([`Budgets::doubled`],
/// `Simulation`), so the budget only saves the launches of iterations that
/// would return at once, each three kernel launches.
pub fn budget(most: u32, max_iterations: u32) -> u32 {
    (most + most / 4 + 2).min(max_iterations)
}

impl DfsphSolver {
    /// The solver of `model`, or `None` for a weakly compressible one.
    pub fn new(
        model: &Model,
        kernel: &dyn Fn(&'static str) -> Result<NamedKernel, ComputeError>,
    ) -> Result<Option<Self>, ComputeError> {
        let crate::scene::PressureSolver::Dfsph { max_iterations, .. } = model.pressure_solver else {
            return Ok(None);
        };
        Ok(Some(Self {
            begin: kernel("dfsph_begin_solve")?,
            stiffness: kernel("dfsph_stiffness")?,
            velocity: kernel("dfsph_velocity")?,
            check: kernel("dfsph_check")?,
            end: kernel("dfsph_end_solve")?,
            predict: kernel("dfsph_predict")?,
            max_iterations,
            budgets: Budgets::both(max_iterations),
        }))
    }

    pub fn kernels(&self) -> [&NamedKernel; 6] {
        [&self.begin, &self.stiffness, &self.velocity, &self.check, &self.end, &self.predict]
    }

    /// The iterations enqueued per solve.
    pub fn budgets(&self) -> Budgets {
        self.budgets
    }

    /// Sets the iterations enqueued per solve (each at most `max_iterations`).
    pub fn set_budgets(&mut self, budgets: Budgets) {
        let fit = |n: u32| n.clamp(1, self.max_iterations);
        self.budgets = Budgets { density: fit(budgets.density), divergence: fit(budgets.divergence) };
    }

    /// Enqueues one solve over `particles` fluid particles (`groups` of
    /// HEALTH_GROUP): the warm start, its budget's iterations, and the
    /// stiffness kept for the next step.
    pub fn solve(
        &self,
        launcher: &mut Launcher,
        solve: Solve,
        particles: usize,
        groups: usize,
    ) -> Result<(), ComputeError> {
        let stage = solve.stage();
        for kernel in [&self.begin, &self.stiffness, &self.check, &self.end] {
            kernel.set_arg("divergence", Binding::Uint(solve as u32))?;
        }
        launcher.launch(stage, &self.begin, particles)?;
        launcher.launch(stage, &self.velocity, particles)?;
        for _ in 0..self.budgets.of(solve) {
            launcher.launch_sized(stage, &self.stiffness, groups * HEALTH_GROUP, HEALTH_GROUP)?;
            launcher.launch(stage, &self.velocity, particles)?;
            launcher.launch_sized(stage, &self.check, CHECK_GROUP, CHECK_GROUP)?;
        }
        launcher.launch(stage, &self.end, particles)
    }

    /// v* = v + dt a, the velocity the density solve corrects.
    pub fn predict(&self, launcher: &mut Launcher, particles: usize) -> Result<(), ComputeError> {
        launcher.launch(Stage::DensitySolve, &self.predict, particles)
    }
}

/// What DFSPH's solves took over a run, from the step records of the
/// steps it kept (a retried step's failed attempts are not counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SolverStats {
    pub steps: u64,
    /// Density solve iterations per step: mean and most.
    pub density_iterations_mean: f64,
    pub density_iterations_max: u32,
    /// Divergence solve iterations per step: mean and most.
    pub divergence_iterations_mean: f64,
    pub divergence_iterations_max: u32,
    /// Divergence solves that ended at `max_iterations` over their tolerance
    /// (an unconverged density solve fails its step instead).
    pub divergence_unconverged: u64,
    /// The last density solve's mean error, mean over the fluid of
    /// max(rho*/rho0 - 1, 0).
    pub last_density_error: f64,
}

impl SolverStats {
    /// Adds the steps of a batch's record.
    pub fn add(&mut self, record: &StepRecord) {
        let steps = record.steps as u64;
        if steps == 0 {
            return;
        }
        let mean = |old: f64, sum: u32| (old * self.steps as f64 + sum as f64) / (self.steps + steps) as f64;
        self.density_iterations_mean = mean(self.density_iterations_mean, record.density_iterations);
        self.divergence_iterations_mean = mean(self.divergence_iterations_mean, record.divergence_iterations);
        self.density_iterations_max = self.density_iterations_max.max(record.density_iterations_max);
        self.divergence_iterations_max = self.divergence_iterations_max.max(record.divergence_iterations_max);
        self.divergence_unconverged += record.divergence_unconverged as u64;
        self.last_density_error = record.density_error as f64;
        self.steps += steps;
    }
}
