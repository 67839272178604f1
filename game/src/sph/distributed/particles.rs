//! One fluid particle's share of the state a step carries past its
//! `integrate` ([`Moved`]), bit for bit, as the ranks send it to each
//! other: the particles that cross a slab face, the ghosts of a halo, and
//! (with its pressure) the particles rank 0 gathers for a frame.

use ocl::prm::Float4;

use crate::sph::{GHOST_ID, Model, Moved};

/// What the next step needs of one fluid particle, and its pressure for a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    /// xyz and, in w, the mass its neighbours see.
    pub position: [f32; 4],
    pub velocity: [f32; 4],
    /// With the `GHOST_ID` bit for another rank's particle.
    pub id: u32,
    pub density: f32,
    /// The fused interaction's (0 otherwise).
    pub density_rate: f32,
    /// For a frame only (0 in an exchange: the next step makes it anew).
    pub pressure: f32,
}

/// 32-bit words of one [`Particle`] on the wire.
pub const WORDS: usize = 12;

impl Particle {
    pub fn is_ghost(&self) -> bool {
        self.id & GHOST_ID != 0
    }

    /// The particle as a ghost: a neighbour only, on a rank that does not own it.
    pub fn as_ghost(mut self) -> Self {
        self.id |= GHOST_ID;
        self
    }

    pub fn coordinate(&self, axis: usize) -> f64 {
        self.position[axis] as f64
    }

    pub fn write_words(&self, out: &mut Vec<u32>) {
        out.extend(self.position.map(f32::to_bits));
        out.extend(self.velocity.map(f32::to_bits));
        out.push(self.id);
        out.extend([self.density, self.density_rate, self.pressure].map(f32::to_bits));
    }

    /// The particle of `WORDS` words.
    pub fn from_words(w: &[u32]) -> Self {
        let f = |i: usize| f32::from_bits(w[i]);
        let f4 = |i: usize| [f(i), f(i + 1), f(i + 2), f(i + 3)];
        Self { position: f4(0), velocity: f4(4), id: w[8], density: f(9), density_rate: f(10), pressure: f(11) }
    }
}

/// The particles of a list of words (`WORDS` each).
pub fn decode(words: &[u32]) -> Vec<Particle> {
    words.chunks_exact(WORDS).map(Particle::from_words).collect()
}

pub fn encode<'a>(particles: impl IntoIterator<Item = &'a Particle>) -> Vec<u32> {
    let mut words = Vec::new();
    for p in particles {
        p.write_words(&mut words);
    }
    words
}

/// Whether the model carries a density rate per particle (the fused
/// interaction), or a one-entry placeholder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarriedFields {
    pub fused: bool,
}

impl CarriedFields {
    pub fn of(model: &Model) -> Self {
        Self { fused: model.fused() }
    }

    /// The particles of a moved state (all of them, ghosts too), with
    /// their pressures when given.
    pub fn split(&self, m: &Moved, pressure: Option<&[f32]>) -> Vec<Particle> {
        let f4 = |v: &Float4| [v[0], v[1], v[2], v[3]];
        (0..m.position.len())
            .map(|i| Particle {
                position: f4(&m.position[i]),
                velocity: f4(&m.velocity[i]),
                id: m.particle_id[i],
                density: m.density[i],
                density_rate: if self.fused { m.density_rate[i] } else { 0.0 },
                pressure: pressure.map_or(0.0, |p| p[i]),
            })
            .collect()
    }

    /// The moved state of `particles` (the density rate a placeholder
    /// without the fused interaction, as its buffer is).
    pub fn join(&self, particles: &[Particle]) -> Moved {
        let f4 = |v: [f32; 4]| Float4::new(v[0], v[1], v[2], v[3]);
        Moved {
            position: particles.iter().map(|p| f4(p.position)).collect(),
            velocity: particles.iter().map(|p| f4(p.velocity)).collect(),
            particle_id: particles.iter().map(|p| p.id).collect(),
            density: particles.iter().map(|p| p.density).collect(),
            density_rate: if self.fused { particles.iter().map(|p| p.density_rate).collect() } else { vec![0.0] },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particle(i: u32) -> Particle {
        let x = i as f32;
        Particle {
            position: [x, -x, 0.5 * x, 0.027],
            velocity: [1.0 / (x + 1.0), 2.0, f32::MIN_POSITIVE, 0.0],
            id: i,
            density: 1000.0 + x,
            density_rate: x * 3.0,
            pressure: -x,
        }
    }

    #[test]
    fn particles_go_through_words_bit_for_bit() {
        let ps: Vec<Particle> = (0..5).map(particle).collect();
        let words = encode(&ps);
        assert_eq!(words.len(), 5 * WORDS);
        assert_eq!(decode(&words), ps);
        let ghost = ps[3].as_ghost();
        assert!(ghost.is_ghost() && !ps[3].is_ghost());
        assert_eq!(ghost.id & !GHOST_ID, 3);
    }

    #[test]
    fn a_moved_state_splits_into_particles_and_joins_back() {
        for fused in [false, true] {
            let fields = CarriedFields { fused };
            let ps: Vec<Particle> = (0..4)
                .map(particle)
                .map(|p| Particle { density_rate: if fused { p.density_rate } else { 0.0 }, pressure: 0.0, ..p })
                .collect();
            let joined = fields.join(&ps);
            assert_eq!(joined.position.len(), 4);
            assert_eq!(joined.density_rate.len(), if fused { 4 } else { 1 });
            assert_eq!(fields.split(&joined, None), ps, "fused {fused}");
            let pressure = [1.0, 2.0, 3.0, 4.0];
            assert_eq!(fields.split(&joined, Some(&pressure))[2].pressure, 3.0);
        }
    }
}
