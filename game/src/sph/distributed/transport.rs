//! What the ranks of a distributed run say to each other: each rank swaps
//! words with the ranks of the slabs beside it, and all ranks reduce a few
//! numbers together and gather their particles on the first rank, all of
//! it messages from one rank to another. MPI carries them between
//! processes (`mpi_transport`, feature `mpi`); the tests run ranks as
//! threads of one process (`Threads`).

use std::time::Duration;

use thiserror::Error;

#[derive(Debug, Error)]
pub enum TransportError {
    #[error("rank {peer} sent nothing within {seconds:.0} s while ranks were {doing}: it has stopped or hangs")]
    Timeout { peer: usize, doing: &'static str, seconds: f64 },
    #[error("rank {peer} has stopped while ranks were {doing}")]
    Gone { peer: usize, doing: &'static str },
    #[error("MPI: {0}")]
    Mpi(String),
}

/// How the ranks' values combine in [`Transport::all_reduce`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reduce {
    Min,
    Max,
    Sum,
}

impl Reduce {
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Reduce::Min => a.min(b),
            Reduce::Max => a.max(b),
            Reduce::Sum => a + b,
        }
    }
}

/// How long a rank waits for another before it says that one has stopped.
pub const PATIENCE: Duration = Duration::from_secs(120);

/// A 64-bit value as two words, low first ([`u64_of`] puts it back).
pub fn u64_words(value: u64) -> [u32; 2] {
    [value as u32, (value >> 32) as u32]
}

pub fn u64_of(low: u32, high: u32) -> u64 {
    u64::from(low) | (u64::from(high) << 32)
}

/// The ranks of one run and what they exchange. Every rank calls the same
/// methods in the same order, so the messages between two ranks arrive in
/// the order they were sent and need no names.
pub trait Transport {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;
    /// Sends `words` to rank `peer` (it may wait until they are received).
    fn send(&self, peer: usize, words: Vec<u32>, doing: &'static str) -> Result<(), TransportError>;
    /// The next words rank `peer` sent this one, waited for at most the
    /// transport's patience.
    fn receive(&self, peer: usize, doing: &'static str) -> Result<Vec<u32>, TransportError>;
    /// Sends `to_lower` to rank - 1 and `to_upper` to rank + 1 (the first
    /// and the last rank send nothing past the ends) and returns what those
    /// two sent this rank: (from the lower, from the upper). Both at once,
    /// so that no two neighbours wait for each other.
    fn swap(&self, to_lower: Vec<u32>, to_upper: Vec<u32>) -> Result<(Vec<u32>, Vec<u32>), TransportError>;

    /// The values of every rank combined element by element, on every rank:
    /// through rank 0, in rank order, so every run combines them alike.
    fn all_reduce(&self, values: &[f64], op: Reduce) -> Result<Vec<f64>, TransportError> {
        let doing = "reducing the step's health";
        let words = |values: &[f64]| -> Vec<u32> { values.iter().flat_map(|v| u64_words(v.to_bits())).collect() };
        let values_of = |words: Vec<u32>| -> Vec<f64> {
            words.chunks_exact(2).map(|w| f64::from_bits(u64_of(w[0], w[1]))).collect()
        };
        if self.rank() != 0 {
            self.send(0, words(values), doing)?;
            return Ok(values_of(self.receive(0, doing)?));
        }
        let mut total = values.to_vec();
        for peer in 1..self.size() {
            for (t, v) in total.iter_mut().zip(values_of(self.receive(peer, doing)?)) {
                *t = op.apply(*t, v);
            }
        }
        for peer in 1..self.size() {
            self.send(peer, words(&total), doing)?;
        }
        Ok(total)
    }

    /// Every rank's words, in rank order, on rank 0 (`None` on the others).
    fn gather(&self, words: Vec<u32>) -> Result<Option<Vec<Vec<u32>>>, TransportError> {
        let doing = "gathering particles";
        if self.rank() != 0 {
            self.send(0, words, doing)?;
            return Ok(None);
        }
        let mut all = vec![words];
        for peer in 1..self.size() {
            all.push(self.receive(peer, doing)?);
        }
        Ok(Some(all))
    }
}

/// Ranks as threads of one process, over channels: each call waits at
/// most the patience given for another rank.
#[cfg(test)]
pub struct Threads {
    rank: usize,
    to: Vec<std::sync::mpsc::Sender<Vec<u32>>>,
    from: Vec<std::sync::mpsc::Receiver<Vec<u32>>>,
    patience: Duration,
}

#[cfg(test)]
impl Threads {
    /// `size` connected ranks, one to hand to each thread.
    pub fn ranks(size: usize, patience: Duration) -> Vec<Threads> {
        // senders[from][to], receivers[to][from]
        let mut senders: Vec<Vec<_>> = (0..size).map(|_| Vec::new()).collect();
        let mut receivers: Vec<Vec<_>> = (0..size).map(|_| Vec::new()).collect();
        for from_senders in senders.iter_mut() {
            for to_receivers in receivers.iter_mut() {
                let (sender, receiver) = std::sync::mpsc::channel();
                from_senders.push(sender);
                to_receivers.push(receiver);
            }
        }
        senders
            .into_iter()
            .zip(receivers)
            .enumerate()
            .map(|(rank, (to, from))| Threads { rank, to, from, patience })
            .collect()
    }
}

#[cfg(test)]
impl Transport for Threads {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.to.len()
    }

    fn send(&self, peer: usize, words: Vec<u32>, doing: &'static str) -> Result<(), TransportError> {
        self.to[peer].send(words).map_err(|_| TransportError::Gone { peer, doing })
    }

    fn receive(&self, peer: usize, doing: &'static str) -> Result<Vec<u32>, TransportError> {
        use std::sync::mpsc::RecvTimeoutError;
        self.from[peer].recv_timeout(self.patience).map_err(|e| match e {
            RecvTimeoutError::Timeout => TransportError::Timeout { peer, doing, seconds: self.patience.as_secs_f64() },
            RecvTimeoutError::Disconnected => TransportError::Gone { peer, doing },
        })
    }

    /// Channels never wait for their receiver: send both, then receive.
    fn swap(&self, to_lower: Vec<u32>, to_upper: Vec<u32>) -> Result<(Vec<u32>, Vec<u32>), TransportError> {
        let doing = "swapping particles with their neighbours";
        let (lower, upper) = (self.rank.checked_sub(1), Some(self.rank + 1).filter(|&r| r < self.size()));
        if let Some(peer) = lower {
            self.send(peer, to_lower, doing)?;
        }
        if let Some(peer) = upper {
            self.send(peer, to_upper, doing)?;
        }
        let from_lower = lower.map(|peer| self.receive(peer, doing)).transpose()?.unwrap_or_default();
        let from_upper = upper.map(|peer| self.receive(peer, doing)).transpose()?.unwrap_or_default();
        Ok((from_lower, from_upper))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_threads<R: Send + 'static>(size: usize, f: impl Fn(Threads) -> R + Send + Sync + Copy + 'static) -> Vec<R> {
        let handles: Vec<_> = Threads::ranks(size, Duration::from_secs(5))
            .into_iter()
            .map(|t| std::thread::spawn(move || f(t)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    }

    #[test]
    fn neighbours_swap_words_and_all_ranks_reduce_and_gather() {
        let got = on_threads(3, |t| {
            let r = t.rank() as u32;
            let swapped = t.swap(vec![r, 10], vec![r, 20]).unwrap();
            let sum = t.all_reduce(&[r as f64, 1.0], Reduce::Sum).unwrap();
            let min = t.all_reduce(&[r as f64], Reduce::Min).unwrap();
            let max = t.all_reduce(&[r as f64], Reduce::Max).unwrap();
            let gathered = t.gather(vec![r; r as usize + 1]).unwrap();
            (swapped, sum, min, max, gathered)
        });
        assert_eq!(got[0].0, (vec![], vec![1, 10]));
        assert_eq!(got[1].0, (vec![0, 20], vec![2, 10]));
        assert_eq!(got[2].0, (vec![1, 20], vec![]));
        for (_, sum, min, max, _) in &got {
            assert_eq!((sum.clone(), min.clone(), max.clone()), (vec![3.0, 3.0], vec![0.0], vec![2.0]));
        }
        assert_eq!(got[0].4, Some(vec![vec![0], vec![1, 1], vec![2, 2, 2]]));
        assert_eq!(got[1].4, None);
    }

    #[test]
    fn a_rank_that_stops_is_reported_by_the_others_without_hanging() {
        let got = on_threads(2, |t| if t.rank() == 1 { None } else { Some(t.swap(vec![], vec![1]).map(|_| ())) });
        let err = got[0].as_ref().unwrap().as_ref().unwrap_err();
        assert!(err.to_string().starts_with("rank 1 has stopped"), "{err}");
    }
}
