//! A run's whole state in one file, so that it can go on later exactly as
//! if it had never stopped: the device's carried state (`Carried`), the
//! host's clock, back-off and health, and the caller's own state (frames
//! written, probe rows) as opaque bytes. The file names the scene it
//! belongs to by a fingerprint and ends with a checksum; either failing
//! refuses it.
//!
//! Layout (little-endian): `SPHCKPT3`, the fingerprint (u64), the host
//! state (the cause a series of halvings began with as a tag and its
//! figures), each array as a length (u64) and its values, the step record's
//! words, the caller's bytes, then FNV-1a 64 of everything before it.

use ocl::prm::Float4;
use thiserror::Error;

use super::{Carried, Cause, Health, Passed, StepRecord};
use crate::scene::Scene;

const MAGIC: &[u8; 8] = b"SPHCKPT3";

#[derive(Debug, Error)]
pub enum CheckpointError {
    #[error("the checkpoint is damaged: {0}")]
    Corrupt(String),
    #[error(
        "the checkpoint belongs to another scene (or other --spacing/--dt/--cfl): saved for {saved:016x}, this is {now:016x}"
    )]
    OtherScene { saved: u64, now: u64 },
}

/// The host's side of a run at the checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct HostState {
    pub time: f64,
    pub steps: u64,
    pub last_dt: f64,
    pub retries: u32,
    pub halvings: f64,
    /// What failed the batch that began the last series of halvings (kept
    /// after it ended; none before the first), for the report if a series
    /// under way runs out.
    pub halvings_began_with: Option<Cause>,
    pub health: Health,
    pub passed: Passed,
}

/// A run, saved.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    pub fingerprint: u64,
    pub host: HostState,
    pub device: Carried,
    /// The caller's samplers' state.
    pub samplers: Vec<u8>,
}

/// FNV-1a, 64 bits (Fowler, Noll & Vo): the scene's fingerprint and the
/// file's checksum.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| (hash ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The fingerprint of the scene a run was made from: everything it says.
pub fn fingerprint(scene: &Scene) -> u64 {
    fnv1a(format!("{scene:?}").as_bytes())
}

/// Little-endian writing into a byte vector.
#[derive(Default)]
pub struct Encoder(pub Vec<u8>);

impl Encoder {
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn u32s(&mut self, v: &[u32]) {
        self.u64(v.len() as u64);
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    pub fn f32s(&mut self, v: &[f32]) {
        self.u32s(&v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    pub fn float4s(&mut self, v: &[Float4]) {
        self.f32s(&v.iter().flat_map(|f| [f[0], f[1], f[2], f[3]]).collect::<Vec<_>>());
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.0.extend_from_slice(v);
    }
    pub fn text(&mut self, v: &str) {
        self.bytes(v.as_bytes());
    }
}

/// Little-endian reading, every read bounds-checked.
pub struct Decoder<'a>(pub &'a [u8]);

impl Decoder<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], CheckpointError> {
        if self.0.len() < n {
            return Err(CheckpointError::Corrupt(format!("it ends early ({} bytes left, {n} needed)", self.0.len())));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }
    pub fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    pub fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn len(&mut self, size: usize) -> Result<usize, CheckpointError> {
        let n = self.u64()? as usize;
        if n.saturating_mul(size) > self.0.len() {
            return Err(CheckpointError::Corrupt(format!("an array of {n} values is longer than the file")));
        }
        Ok(n)
    }
    pub fn u32s(&mut self) -> Result<Vec<u32>, CheckpointError> {
        let n = self.len(4)?;
        Ok(self.take(4 * n)?.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes"))).collect())
    }
    pub fn f32s(&mut self) -> Result<Vec<f32>, CheckpointError> {
        Ok(self.u32s()?.into_iter().map(f32::from_bits).collect())
    }
    pub fn f64s(&mut self) -> Result<Vec<f64>, CheckpointError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn float4s(&mut self) -> Result<Vec<Float4>, CheckpointError> {
        let flat = self.f32s()?;
        if flat.len() % 4 != 0 {
            return Err(CheckpointError::Corrupt("a vector array is not made of fours".into()));
        }
        Ok(flat.chunks_exact(4).map(|c| Float4::new(c[0], c[1], c[2], c[3])).collect())
    }
    pub fn bytes(&mut self) -> Result<Vec<u8>, CheckpointError> {
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }
    pub fn text(&mut self) -> Result<String, CheckpointError> {
        String::from_utf8(self.bytes()?).map_err(|_| CheckpointError::Corrupt("a name is not UTF-8".into()))
    }
}

fn put_health(e: &mut Encoder, h: &Health) {
    e.f64s(&[h.max_speed, h.max_acceleration, h.max_compression, h.kinetic_energy, h.potential_energy]);
    e.u64(h.non_finite);
    e.u64(h.escaped);
}

/// A cause as its tag (0 for none) and its figures.
fn put_cause(e: &mut Encoder, cause: &Option<Cause>) {
    let (tag, figures) = match *cause {
        None => (0, vec![]),
        Some(Cause::NonFinite { particles }) => (1, vec![particles as f64]),
        Some(Cause::DensityRunaway { compression, bound }) => (2, vec![compression, bound]),
        Some(Cause::Escaped { particles }) => (3, vec![particles as f64]),
        Some(Cause::EnergyGrowth { energy, initial, allowed }) => (4, vec![energy, initial, allowed]),
        Some(Cause::Unconverged { error, tolerance, iterations }) => (5, vec![error, tolerance, iterations as f64]),
    };
    e.u64(tag);
    e.f64s(&figures);
}

fn get_cause(d: &mut Decoder) -> Result<Option<Cause>, CheckpointError> {
    let tag = d.u64()?;
    let figures = d.f64s()?;
    let cause = match (tag, &figures[..]) {
        (0, []) => None,
        (1, &[particles]) => Some(Cause::NonFinite { particles: particles as u64 }),
        (2, &[compression, bound]) => Some(Cause::DensityRunaway { compression, bound }),
        (3, &[particles]) => Some(Cause::Escaped { particles: particles as u64 }),
        (4, &[energy, initial, allowed]) => Some(Cause::EnergyGrowth { energy, initial, allowed }),
        (5, &[error, tolerance, iterations]) => {
            Some(Cause::Unconverged { error, tolerance, iterations: iterations as u32 })
        }
        _ => {
            return Err(CheckpointError::Corrupt(format!(
                "the halvings' cause has tag {tag} and {} figures",
                figures.len()
            )));
        }
    };
    Ok(cause)
}

fn get_health(d: &mut Decoder) -> Result<Health, CheckpointError> {
    let v = d.f64s()?;
    let [max_speed, max_acceleration, max_compression, kinetic_energy, potential_energy] = v[..] else {
        return Err(CheckpointError::Corrupt("the health has the wrong number of figures".into()));
    };
    Ok(Health {
        max_speed,
        max_acceleration,
        max_compression,
        kinetic_energy,
        potential_energy,
        non_finite: d.u64()?,
        escaped: d.u64()?,
    })
}

impl Checkpoint {
    pub fn encode(&self) -> Vec<u8> {
        let mut e = Encoder(MAGIC.to_vec());
        e.u64(self.fingerprint);
        let h = &self.host;
        e.f64(h.time);
        e.u64(h.steps);
        e.f64(h.last_dt);
        e.u64(h.retries as u64);
        e.f64(h.halvings);
        put_cause(&mut e, &h.halvings_began_with);
        put_health(&mut e, &h.health);
        e.u64(h.passed.steps);
        e.f64(h.passed.time);
        put_health(&mut e, &h.passed.health);
        let c = &self.device;
        e.float4s(&c.position);
        e.float4s(&c.velocity);
        e.u32s(&c.particle_id);
        e.f32s(&c.density);
        e.float4s(&c.acceleration);
        e.f32s(&c.pressure);
        e.f32s(&c.density_rate);
        e.f32s(&c.predicted_pressure);
        e.float4s(&c.shift);
        e.f32s(&c.carried_stiffness);
        e.u32s(&c.record.to_words());
        e.bytes(&self.samplers);
        let sum = fnv1a(&e.0);
        e.u64(sum);
        e.0
    }

    /// The checkpoint in `bytes`, if it is whole and made for `scene`.
    pub fn decode(bytes: &[u8], scene: &Scene) -> Result<Self, CheckpointError> {
        if bytes.len() < MAGIC.len() + 16 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(CheckpointError::Corrupt(format!(
                "it is not a checkpoint of this sph (no {} header: an older version's, or another file)",
                String::from_utf8_lossy(MAGIC)
            )));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let sum = u64::from_le_bytes(sum.try_into().expect("8 bytes"));
        if fnv1a(body) != sum {
            return Err(CheckpointError::Corrupt("its checksum does not match its contents".into()));
        }
        let mut d = Decoder(&body[MAGIC.len()..]);
        let fingerprint = d.u64()?;
        let now = self::fingerprint(scene);
        if fingerprint != now {
            return Err(CheckpointError::OtherScene { saved: fingerprint, now });
        }
        let host = HostState {
            time: d.f64()?,
            steps: d.u64()?,
            last_dt: d.f64()?,
            retries: d.u64()? as u32,
            halvings: d.f64()?,
            halvings_began_with: get_cause(&mut d)?,
            health: get_health(&mut d)?,
            passed: Passed { steps: d.u64()?, time: d.f64()?, health: get_health(&mut d)? },
        };
        let device = Carried {
            position: d.float4s()?,
            velocity: d.float4s()?,
            particle_id: d.u32s()?,
            density: d.f32s()?,
            acceleration: d.float4s()?,
            pressure: d.f32s()?,
            density_rate: d.f32s()?,
            predicted_pressure: d.f32s()?,
            shift: d.float4s()?,
            carried_stiffness: d.f32s()?,
            record: StepRecord::from_words(&d.u32s()?)
                .ok_or_else(|| CheckpointError::Corrupt("the step record has the wrong size".into()))?,
        };
        let samplers = d.bytes()?;
        if !d.0.is_empty() {
            return Err(CheckpointError::Corrupt(format!("{} bytes follow its end", d.0.len())));
        }
        Ok(Self { fingerprint, host, device, samplers })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
        crate::scene::load_scene(&path).unwrap()
    }

    fn sample(scene: &Scene) -> Checkpoint {
        let f4 = |k: f32| Float4::new(k, -k, 0.5 * k, 1.0);
        let health = Health { max_speed: 1.5, kinetic_energy: 3.0, escaped: 2, ..Health::default() };
        Checkpoint {
            fingerprint: fingerprint(scene),
            host: HostState {
                time: 0.125,
                steps: 77,
                last_dt: 1e-4,
                retries: 1,
                halvings: 0.75,
                halvings_began_with: Some(Cause::EnergyGrowth { energy: 2.5, initial: 1.0, allowed: 0.25 }),
                health,
                passed: Passed { steps: 70, time: 0.12, health },
            },
            device: Carried {
                position: vec![f4(1.0), f4(2.0)],
                velocity: vec![f4(3.0), f4(-4.0)],
                particle_id: vec![1, 0],
                density: vec![1000.5, 999.25],
                acceleration: vec![f4(0.1), f4(0.2)],
                pressure: vec![12.0, -3.0],
                density_rate: vec![0.0],
                predicted_pressure: vec![0.0],
                shift: vec![f4(0.0)],
                carried_stiffness: vec![0.5, 0.25, 0.0, 1.5],
                record: StepRecord { time_hi: 0.125, steps: 7, ..StepRecord::start() },
            },
            samplers: b"frames 3".to_vec(),
        }
    }

    #[test]
    fn a_checkpoint_reads_back_as_written() {
        let scene = scene();
        let saved = sample(&scene);
        assert_eq!(Checkpoint::decode(&saved.encode(), &scene).unwrap(), saved);
    }

    #[test]
    fn every_cause_the_halvings_began_with_reads_back() {
        let scene = scene();
        let causes = [
            None,
            Some(Cause::NonFinite { particles: 3 }),
            Some(Cause::DensityRunaway { compression: 0.31, bound: 0.2 }),
            Some(Cause::Escaped { particles: 12 }),
            Some(Cause::EnergyGrowth { energy: 2.5, initial: 1.0, allowed: 0.25 }),
            Some(Cause::Unconverged { error: 0.004, tolerance: 0.001, iterations: 1000 }),
        ];
        for cause in causes {
            let mut saved = sample(&scene);
            saved.host.halvings_began_with = cause;
            assert_eq!(Checkpoint::decode(&saved.encode(), &scene).unwrap(), saved);
        }
    }

    #[test]
    fn a_damaged_or_foreign_checkpoint_is_refused_with_the_reason() {
        let scene = scene();
        let bytes = sample(&scene).encode();
        let mut flipped = bytes.clone();
        flipped[40] ^= 1;
        assert!(Checkpoint::decode(&flipped, &scene).unwrap_err().to_string().contains("checksum"));
        assert!(Checkpoint::decode(&bytes[..bytes.len() / 2], &scene).is_err());
        assert!(Checkpoint::decode(b"not a checkpoint at all", &scene).unwrap_err().to_string().contains("SPHCKPT3"));
        let mut other = scene.clone();
        other.spacing *= 0.5;
        let err = Checkpoint::decode(&bytes, &other).unwrap_err();
        assert!(matches!(err, CheckpointError::OtherScene { .. }), "{err}");
    }
}
