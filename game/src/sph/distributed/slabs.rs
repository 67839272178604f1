//! The domain cut into slabs along one axis, one slab per rank: which rank
//! owns a position, and where the faces go so that the ranks hold about as
//! many particles each.

use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum SlabError {
    #[error(
        "the domain cannot be cut into slabs: every axis is periodic, and a slab needs a non-periodic axis to cut along"
    )]
    NoAxis,
    #[error(
        "{ranks} ranks need {needed:.4} m along axis {axis} (a slab at least as thick as its halo, {halo:.4} m), \
         but the domain is {length:.4} m long there: run with at most {most} ranks"
    )]
    TooThin { ranks: usize, axis: char, halo: f64, needed: f64, length: f64, most: usize },
}

/// Slab faces along `axis`: rank r owns `[faces[r - 1], faces[r])`, the
/// first rank everything below `faces[0]` and the last everything from the
/// last face up.
#[derive(Clone, Debug, PartialEq)]
pub struct Slabs {
    axis: usize,
    faces: Vec<f64>,
}

/// The axis to cut along: the longest of the domain's non-periodic axes.
pub fn split_axis(size: [f64; 3], periodic: [bool; 3], dimensions: usize) -> Result<usize, SlabError> {
    (0..dimensions)
        .filter(|&a| !periodic[a])
        .max_by(|&a, &b| size[a].total_cmp(&size[b]).then(b.cmp(&a)))
        .ok_or(SlabError::NoAxis)
}

impl Slabs {
    /// `ranks` slabs of `[min, max)` along `axis`, each at least `halo`
    /// thick, with about as many of the `counts` in each: `counts[k]` is
    /// how many particles lie in the k-th of equal bins over `[min, max)`.
    /// Faces fall on bin edges.
    pub fn balanced(
        axis: usize,
        (min, max): (f64, f64),
        counts: &[u64],
        ranks: usize,
        halo: f64,
    ) -> Result<Self, SlabError> {
        let length = max - min;
        if ranks as f64 * halo > length {
            let most = ((length / halo).floor() as usize).max(1);
            let needed = ranks as f64 * halo;
            let axis = ['x', 'y', 'z'][axis];
            return Err(SlabError::TooThin { ranks, axis, halo, needed, length, most });
        }
        let bins = counts.len().max(1);
        let edge = |k: usize| min + length * k as f64 / bins as f64;
        let total: u64 = counts.iter().sum();
        let mut faces = Vec::with_capacity(ranks.saturating_sub(1));
        let (mut below, mut bin) = (0u64, 0usize);
        for r in 1..ranks {
            // the first bin edge with r / ranks of the particles below it
            let share = (total as f64 * r as f64 / ranks as f64).round() as u64;
            while bin < counts.len() && below + counts[bin] <= share {
                below += counts[bin];
                bin += 1;
            }
            faces.push(edge(bin));
        }
        // every slab at least a halo thick: faces pushed apart, left to right, then right to left
        let mut lowest = min + halo;
        for face in faces.iter_mut() {
            *face = face.max(lowest);
            lowest = *face + halo;
        }
        let mut highest = max - halo;
        for face in faces.iter_mut().rev() {
            *face = face.min(highest);
            highest = *face - halo;
        }
        Ok(Self { axis, faces })
    }

    /// Equal slabs of `[min, max)` (for a scene not yet laid out).
    pub fn even(axis: usize, range: (f64, f64), ranks: usize, halo: f64) -> Result<Self, SlabError> {
        Self::balanced(axis, range, &vec![1; ranks], ranks, halo)
    }

    pub fn axis(&self) -> usize {
        self.axis
    }

    pub fn ranks(&self) -> usize {
        self.faces.len() + 1
    }

    /// The rank that owns a particle at `position`.
    pub fn owner(&self, position: [f32; 3]) -> usize {
        let x = position[self.axis] as f64;
        self.faces.partition_point(|&face| face <= x)
    }

    /// The face below rank `rank`'s slab (none for the first rank).
    pub fn lower_face(&self, rank: usize) -> Option<f64> {
        rank.checked_sub(1).map(|r| self.faces[r])
    }

    /// The face above rank `rank`'s slab (none for the last rank).
    pub fn upper_face(&self, rank: usize) -> Option<f64> {
        self.faces.get(rank).copied()
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    use super::*;

    #[test]
    fn the_longest_axis_that_is_not_periodic_is_cut() {
        assert_eq!(split_axis([4.0, 1.0, 2.0], [false; 3], 3), Ok(0));
        assert_eq!(split_axis([4.0, 1.0, 2.0], [true, false, false], 3), Ok(2));
        // a 2D scene's z is not an axis
        assert_eq!(split_axis([1.0, 0.5, 9.0], [false; 3], 2), Ok(0));
        assert_eq!(split_axis([1.0, 1.0, 1.0], [true, true, false], 2), Err(SlabError::NoAxis));
    }

    #[test]
    fn balanced_slabs_hold_about_as_many_particles_each() {
        let mut rng = StdRng::seed_from_u64(7);
        // a column piled on the left: most particles in the first quarter
        let xs: Vec<f64> = (0..20_000).map(|_| rng.random::<f64>().powi(2) * 4.0).collect();
        let bins = 400;
        let mut counts = vec![0u64; bins];
        for &x in &xs {
            counts[((x / 4.0 * bins as f64) as usize).min(bins - 1)] += 1;
        }
        for ranks in [1, 2, 3, 5] {
            let slabs = Slabs::balanced(0, (0.0, 4.0), &counts, ranks, 0.05).unwrap();
            assert_eq!(slabs.ranks(), ranks);
            let mut held = vec![0usize; ranks];
            for &x in &xs {
                held[slabs.owner([x as f32, 0.0, 0.0])] += 1;
            }
            // faces fall on bin edges: each slab within the fullest bin of its share
            let (share, fullest) = (xs.len() / ranks, *counts.iter().max().unwrap() as usize);
            for (r, &n) in held.iter().enumerate() {
                assert!(n.abs_diff(share) <= fullest, "{ranks} ranks: rank {r} holds {n}, share {share}");
            }
        }
    }

    #[test]
    fn every_slab_is_at_least_a_halo_thick_and_too_many_ranks_are_refused() {
        // all particles in one bin: the faces still keep a halo apart
        let mut counts = vec![0u64; 100];
        counts[0] = 1000;
        let slabs = Slabs::balanced(1, (0.0, 1.0), &counts, 4, 0.1).unwrap();
        let mut faces = vec![0.0];
        faces.extend((0..3).map(|r| slabs.upper_face(r).unwrap()));
        faces.push(1.0);
        for pair in faces.windows(2) {
            assert!(pair[1] - pair[0] >= 0.1 - 1e-12, "faces {faces:?}");
        }
        assert_eq!(slabs.lower_face(0), None);
        assert_eq!(slabs.upper_face(3), None);
        assert_eq!(slabs.owner([0.0, 0.95, 0.0]), 3);
        let err = Slabs::even(0, (0.0, 1.0), 11, 0.1).unwrap_err();
        assert!(err.to_string().contains("at most 10 ranks"), "{err}");
    }
}
