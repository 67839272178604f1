//! A run over several devices by domain decomposition: the domain cut
//! into slabs along one axis, one per rank, each rank stepping its slab's
//! particles with a halo of its neighbours' as ghosts (`Rank`), the ranks
//! talking through a [`Transport`].

mod particles;
mod rank;
mod slabs;
mod transport;

pub use particles::{CarriedFields, Particle};
pub use rank::{DistributedError, REBALANCE_STEPS, Rank, halo_needed};
pub use slabs::{SlabError, Slabs, split_axis};
pub use transport::{PATIENCE, Reduce, Transport, TransportError};

#[cfg(test)]
mod tests;
