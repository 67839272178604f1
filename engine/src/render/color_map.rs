//! The colour map that turns a particle scalar into a colour.

use glium::backend::Facade;
use glium::texture::Texture1d;

use super::RenderError;

/// A diverging blue -> white -> red ramp over `t` in [0, 1]: blue (0, 0, 1)
/// at 0, white at 0.5, red (1, 0, 0) at 1, linear in between; `t` outside
/// [0, 1] is clamped. The renderer samples it from a texture made here, so
/// this function is the one definition of the map.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ColorMap;

impl ColorMap {
    /// Texels in the texture the shader samples (linearly, between texel centres).
    pub const TEXELS: usize = 256;

    /// The colour at `t`, each channel in [0, 1].
    pub fn rgb(&self, t: f32) -> [f32; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        if t < 0.5 {
            let s = 2.0 * t;
            [s, s, 1.0]
        } else {
            let s = 2.0 * (1.0 - t);
            [1.0, s, s]
        }
    }

    /// The map as an RGBA8 texture; texel `i` holds `rgb(i / (TEXELS - 1))`.
    pub fn texture(&self, facade: &(impl Facade + ?Sized)) -> Result<Texture1d, RenderError> {
        let texels: Vec<(u8, u8, u8, u8)> = (0..Self::TEXELS)
            .map(|i| {
                let [r, g, b] = self.rgb(i as f32 / (Self::TEXELS - 1) as f32).map(to_byte);
                (r, g, b, 255)
            })
            .collect();
        Ok(Texture1d::new(facade, texels)?)
    }
}

fn to_byte(channel: f32) -> u8 {
    (channel * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_blue_white_red_and_clamps() {
        let map = ColorMap;
        assert_eq!(map.rgb(0.0), [0.0, 0.0, 1.0]);
        assert_eq!(map.rgb(0.25), [0.5, 0.5, 1.0]);
        assert_eq!(map.rgb(0.5), [1.0, 1.0, 1.0]);
        assert_eq!(map.rgb(1.0), [1.0, 0.0, 0.0]);
        assert_eq!(map.rgb(-3.0), map.rgb(0.0));
        assert_eq!(map.rgb(7.0), map.rgb(1.0));
        assert_eq!(map.rgb(f32::NAN), map.rgb(0.0));
    }
}
