use std::path::Path;

use image::{Rgb, RgbImage};

use super::OutputError;
use crate::scene::Aabb;
use crate::sph::Frame;

/// A quick look without a GPU window: the fluid seen along -z (x right,
/// y up), each particle a dot coloured by speed from blue (still) to red
/// (`max_speed` and above), the domain outlined. Headless runs write it as
/// `preview.png` where no OpenGL device exists (else the GL renderer does).
pub fn write_preview(path: &Path, frame: &Frame, domain: &Aabb, max_speed: f64) -> Result<(), OutputError> {
    let size = domain.size();
    let width = 800u32;
    let scale = (width - 20) as f64 / size[0];
    let height = ((size[1] * scale) as u32 + 20).clamp(40, 1600);
    let mut img = RgbImage::from_pixel(width, height, Rgb([250, 250, 250]));
    let to_px = |x: f64, y: f64| {
        ((10.0 + (x - domain.min[0]) * scale) as i64, (height as f64 - 10.0 - (y - domain.min[1]) * scale) as i64)
    };
    let (x0, y0) = to_px(domain.min[0], domain.min[1]);
    let (x1, y1) = to_px(domain.max[0], domain.max[1]);
    for x in x0..=x1 {
        put(&mut img, x, y0, Rgb([60, 60, 60]));
        put(&mut img, x, y1, Rgb([60, 60, 60]));
    }
    for y in y1..=y0 {
        put(&mut img, x0, y, Rgb([60, 60, 60]));
        put(&mut img, x1, y, Rgb([60, 60, 60]));
    }
    for (p, v) in frame.position.iter().zip(&frame.velocity) {
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let t = (speed / max_speed.max(1e-9)).clamp(0.0, 1.0);
        let colour = Rgb([
            (40.0 + 215.0 * t) as u8,
            (90.0 + 60.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
            (230.0 * (1.0 - t)) as u8,
        ]);
        let (px, py) = to_px(p[0], p[1]);
        for dy in -1..=1 {
            for dx in -1..=1 {
                put(&mut img, px + dx, py + dy, colour);
            }
        }
    }
    img.save(path).map_err(|e| OutputError { path: path.to_path_buf(), source: std::io::Error::other(e) })
}

fn put(img: &mut RgbImage, x: i64, y: i64, colour: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, colour);
    }
}
