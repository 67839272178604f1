//! The ranks as MPI processes (rsmpi over Open MPI): `mpirun -n K sph run ...`.
//!
//! Every exchange is point-to-point MPI messages, tagged by what they are,
//! and every receive polls with a deadline ([`PATIENCE`]), so a rank whose
//! peer stopped or hangs says so instead of waiting for ever (an MPI
//! collective has no deadline: the reductions go through rank 0 instead,
//! [`Transport::all_reduce`], 2 (K - 1) small messages each). A rank that fails aborts the job
//! ([`Mpi::abort`]), and mpirun then stops every rank.

use std::time::{Duration, Instant};

use mpi::environment::Universe;
use mpi::point_to_point::MatchedReceiveVec;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::transport::{PATIENCE, Transport, TransportError};

const SWAP_TAG: i32 = 1;
const MESSAGE_TAG: i32 = 2;

pub struct Mpi {
    // finalises MPI when dropped, after the communicator
    world: SimpleCommunicator,
    _universe: Universe,
    patience: Duration,
}

/// This process's index among the ranks of its host (for its own device).
pub fn local_rank() -> usize {
    ["OMPI_COMM_WORLD_LOCAL_RANK", "MPI_LOCALRANKID"]
        .iter()
        .find_map(|name| std::env::var(name).ok()?.parse().ok())
        .unwrap_or(0)
}

impl Mpi {
    /// Starts MPI (once per process).
    pub fn start() -> Result<Self, TransportError> {
        let universe = mpi::initialize().ok_or_else(|| TransportError::Mpi("MPI was started already".into()))?;
        Ok(Self { world: universe.world(), _universe: universe, patience: PATIENCE })
    }

    /// Stops every rank of the job (after this one said why).
    pub fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }

    fn receive_tagged(&self, peer: usize, tag: i32, doing: &'static str) -> Result<Vec<u32>, TransportError> {
        let process = self.world.process_at_rank(peer as i32);
        let (started, mut pause) = (Instant::now(), Duration::from_micros(1));
        loop {
            if let Some(matched) = process.immediate_matched_probe_with_tag(tag) {
                return Ok(matched.matched_receive_vec::<u32>().0);
            }
            if started.elapsed() > self.patience {
                return Err(TransportError::Timeout { peer, doing, seconds: self.patience.as_secs_f64() });
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(Duration::from_micros(200));
        }
    }
}

impl Transport for Mpi {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn send(&self, peer: usize, words: Vec<u32>, _doing: &'static str) -> Result<(), TransportError> {
        self.world.process_at_rank(peer as i32).send_with_tag(&words[..], MESSAGE_TAG);
        Ok(())
    }

    fn receive(&self, peer: usize, doing: &'static str) -> Result<Vec<u32>, TransportError> {
        self.receive_tagged(peer, MESSAGE_TAG, doing)
    }

    /// Both sends posted before either receive: neighbours sending large
    /// halos to each other at once do not wait for each other.
    fn swap(&self, to_lower: Vec<u32>, to_upper: Vec<u32>) -> Result<(Vec<u32>, Vec<u32>), TransportError> {
        let doing = "swapping particles with their neighbours";
        let rank = self.rank();
        let (lower, upper) = (rank.checked_sub(1), Some(rank + 1).filter(|&r| r < self.size()));
        mpi::request::scope(|scope| {
            let sends: Vec<_> = [(lower, &to_lower), (upper, &to_upper)]
                .into_iter()
                .filter_map(|(peer, words)| peer.map(|p| (p, words)))
                .map(|(peer, words)| {
                    self.world.process_at_rank(peer as i32).immediate_send_with_tag(scope, &words[..], SWAP_TAG)
                })
                .collect();
            let from_lower = lower.map(|peer| self.receive_tagged(peer, SWAP_TAG, doing)).transpose();
            let from_upper = upper.map(|peer| self.receive_tagged(peer, SWAP_TAG, doing)).transpose();
            for send in sends {
                send.wait();
            }
            Ok((from_lower?.unwrap_or_default(), from_upper?.unwrap_or_default()))
        })
    }
}
