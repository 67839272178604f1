//! A run over several devices by domain decomposition: the domain cut
//! into slabs along one axis, one per rank, each rank stepping its slab's
//! particles with a halo of its neighbours' as ghosts (`Rank`), the ranks
//! talking through a [`Transport`].

#[cfg(feature = "mpi")]
pub mod mpi_transport;
mod particles;
mod rank;
mod slabs;
mod transport;

pub use particles::{CarriedFields, Particle};
pub use rank::{DistributedError, REBALANCE_STEPS, Rank, halo_needed};
pub use slabs::{SlabError, Slabs, split_axis};
pub use transport::{PATIENCE, Reduce, Transport, TransportError, u64_of, u64_words};

/// The ranks a launcher started this process among, if it was: `mpirun`
/// (Open MPI) or another PMI launcher sets the world size in the environment.
pub fn launched_ranks() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"].iter().find_map(|name| std::env::var(name).ok()?.parse().ok())
}

#[cfg(test)]
mod tests;
