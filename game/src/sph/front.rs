//! The surge front of a dam break: how far the fluid has run along x.

use std::collections::HashMap;

use super::Frame;
use crate::scene::lattice_neighbours;

/// The largest x of a fluid particle that has at least a quarter of the
/// lattice's neighbours within two spacings (2 in 2D, 8 in 3D), so a lone
/// splash or a film thinner than about a spacing ahead of the body does not
/// count (Martin & Moyce measured the front of the water body). Scaling the
/// threshold with the dimension makes a 2D run and a periodic slab of the
/// same flow measure the same front. Found with a hash grid of cells two
/// spacings wide: O(N).
pub fn surge_front(frame: &Frame, spacing: f64, dimensions: usize) -> f64 {
    let min_neighbours = lattice_neighbours(dimensions, 2.0) / 4;
    let radius = 2.0 * spacing;
    let cell = |p: &[f64; 3]| [0, 1, 2].map(|a| (p[a] / radius).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in frame.position.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i);
    }
    let mut front = f64::NEG_INFINITY;
    for (i, p) in frame.position.iter().enumerate() {
        if p[0] <= front {
            continue;
        }
        let c = cell(p);
        let mut count = 0;
        'search: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    for &j in grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]).into_iter().flatten() {
                        let q = &frame.position[j];
                        let d2: f64 = (0..3).map(|a| (p[a] - q[a]).powi(2)).sum();
                        if j != i && d2 < radius * radius {
                            count += 1;
                            if count >= min_neighbours {
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        if count >= min_neighbours {
            front = p[0];
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lone_splash_ahead_of_the_body_is_ignored() {
        let mut frame = Frame::default();
        for i in 0..20 {
            for j in 0..5 {
                frame.position.push([i as f64 * 0.1, j as f64 * 0.1, 0.0]);
            }
        }
        frame.position.push([5.0, 0.0, 0.0]);
        frame.position.push([5.05, 0.0, 0.0]);
        assert!((surge_front(&frame, 0.1, 2) - 1.9).abs() < 1e-12);
    }
}
