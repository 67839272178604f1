//! One fluid particle's share of the state a step carries ([`Carried`]),
//! bit for bit, as the ranks send it to each other: the particles that
//! cross a slab face and the ghosts of a halo.

use ocl::prm::Float4;

use crate::sph::{Carried, GHOST_ID, Model, StepRecord};

/// Everything the next step needs of one fluid particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub position: [f32; 4],
    pub velocity: [f32; 4],
    /// With the `GHOST_ID` bit for another rank's particle.
    pub id: u32,
    pub density: f32,
    pub acceleration: [f32; 4],
    pub pressure: f32,
    /// The fused interaction's (0 otherwise).
    pub density_rate: f32,
    pub predicted_pressure: f32,
    /// Particle shifting's (0 otherwise).
    pub shift: [f32; 4],
}

/// 32-bit words of one [`Particle`] on the wire.
pub const WORDS: usize = 21;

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
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        out.extend(bits(&self.position));
        out.extend(bits(&self.velocity));
        out.push(self.id);
        out.push(self.density.to_bits());
        out.extend(bits(&self.acceleration));
        out.extend([self.pressure, self.density_rate, self.predicted_pressure].map(f32::to_bits));
        out.extend(bits(&self.shift));
    }

    /// The particle of `WORDS` words.
    pub fn from_words(w: &[u32]) -> Self {
        let f = |i: usize| f32::from_bits(w[i]);
        let f4 = |i: usize| [f(i), f(i + 1), f(i + 2), f(i + 3)];
        Self {
            position: f4(0),
            velocity: f4(4),
            id: w[8],
            density: f(9),
            acceleration: f4(10),
            pressure: f(14),
            density_rate: f(15),
            predicted_pressure: f(16),
            shift: f4(17),
        }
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

/// Which of the per-particle arrays the model carries (the others are
/// one-entry placeholders).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarriedFields {
    pub fused: bool,
    pub shifting: bool,
}

impl CarriedFields {
    pub fn of(model: &Model) -> Self {
        Self { fused: model.fused(), shifting: model.shifting.is_on() }
    }

    /// The particles of a carried state (all of them, ghosts too).
    pub fn split(&self, c: &Carried) -> Vec<Particle> {
        let f4 = |v: &Float4| [v[0], v[1], v[2], v[3]];
        (0..c.position.len())
            .map(|i| Particle {
                position: f4(&c.position[i]),
                velocity: f4(&c.velocity[i]),
                id: c.particle_id[i],
                density: c.density[i],
                acceleration: f4(&c.acceleration[i]),
                pressure: c.pressure[i],
                density_rate: if self.fused { c.density_rate[i] } else { 0.0 },
                predicted_pressure: if self.fused { c.predicted_pressure[i] } else { 0.0 },
                shift: if self.shifting { f4(&c.shift[i]) } else { [0.0; 4] },
            })
            .collect()
    }

    /// The carried state of `particles` with `record`: the arrays the
    /// model does not use are one-entry placeholders, as its buffers are
    /// (DFSPH, which carries its stiffness by id, does not run distributed).
    pub fn join(&self, particles: &[Particle], record: StepRecord) -> Carried {
        let f4 = |v: [f32; 4]| Float4::new(v[0], v[1], v[2], v[3]);
        let per = |on: bool, value: &dyn Fn(&Particle) -> f32| {
            if on { particles.iter().map(value).collect() } else { vec![0.0] }
        };
        Carried {
            position: particles.iter().map(|p| f4(p.position)).collect(),
            velocity: particles.iter().map(|p| f4(p.velocity)).collect(),
            particle_id: particles.iter().map(|p| p.id).collect(),
            density: particles.iter().map(|p| p.density).collect(),
            acceleration: particles.iter().map(|p| f4(p.acceleration)).collect(),
            pressure: particles.iter().map(|p| p.pressure).collect(),
            density_rate: per(self.fused, &|p| p.density_rate),
            predicted_pressure: per(self.fused, &|p| p.predicted_pressure),
            shift: if self.shifting { particles.iter().map(|p| f4(p.shift)).collect() } else { vec![f4([0.0; 4])] },
            carried_stiffness: vec![0.0],
            record,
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
            velocity: [1.0 / (x + 1.0), 2.0, -3.0, 0.0],
            id: i,
            density: 1000.0 + x,
            acceleration: [f32::MIN_POSITIVE, -9.81, x * 1e-9, 0.0],
            pressure: -x,
            density_rate: x * 3.0,
            predicted_pressure: x * 7.0,
            shift: [x, x, x, 1.0],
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
    fn a_carried_state_splits_into_particles_and_joins_back() {
        for (fused, shifting) in [(false, false), (true, false), (true, true), (false, true)] {
            let fields = CarriedFields { fused, shifting };
            let ps: Vec<Particle> = (0..4)
                .map(particle)
                .map(|mut p| {
                    if !fused {
                        (p.density_rate, p.predicted_pressure) = (0.0, 0.0);
                    }
                    if !shifting {
                        p.shift = [0.0; 4];
                    }
                    p
                })
                .collect();
            let joined = fields.join(&ps, StepRecord { steps: 3, ..StepRecord::start() });
            assert_eq!(joined.position.len(), 4);
            assert_eq!(joined.density_rate.len(), if fused { 4 } else { 1 });
            assert_eq!(joined.shift.len(), if shifting { 4 } else { 1 });
            assert_eq!(joined.record.steps, 3);
            assert_eq!(fields.split(&joined), ps, "fused {fused}, shifting {shifting}");
        }
    }
}
