//! Style types shared by the scene, the renderers and the encoders: colours, the frame layout
//! and the tone map. Plain data; the renderers give them meaning.

mod css_names;

pub use css_names::{CSS_COLOURS, css_colour};

/// An sRGB colour with 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub [u8; 3]);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb([0, 0, 0]);
    /// White.
    pub const WHITE: Rgb = Rgb([255, 255, 255]);

    /// Parses `#rrggbb` or `#rgb`.
    pub fn parse_hex(s: &str) -> Option<Rgb> {
        let hex = s.strip_prefix('#')?;
        let digit = |i: usize, len: usize| u8::from_str_radix(hex.get(i..i + len)?, 16).ok();
        match hex.len() {
            6 => Some(Rgb([digit(0, 2)?, digit(2, 2)?, digit(4, 2)?])),
            3 => {
                let d = |i| digit(i, 1).map(|v| v * 17);
                Some(Rgb([d(0)?, d(1)?, d(2)?]))
            }
            _ => None,
        }
    }

    /// Parses `#rrggbb`, `#rgb` or a CSS colour name (`black`, `steelblue`; any case).
    pub fn parse(s: &str) -> Option<Rgb> {
        let s = s.trim();
        Rgb::parse_hex(s).or_else(|| css_colour(s).map(Rgb))
    }

    /// Whether all three channels are equal.
    pub fn is_grey(&self) -> bool {
        self.0[0] == self.0[1] && self.0[1] == self.0[2]
    }

    /// `#rrggbb`.
    pub fn to_hex(&self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0[0], self.0[1], self.0[2])
    }

    /// The colour in linear-light RGB, each channel in [0, 1] (the sRGB transfer curve undone).
    pub fn to_linear(&self) -> [f64; 3] {
        self.0.map(|c| srgb_to_linear(f64::from(c) / 255.0))
    }

    /// The sRGB colour nearest to a linear-light colour (channels clamped into [0, 1]).
    /// `Rgb::from_linear(c.to_linear()) == c` for every colour.
    pub fn from_linear(l: [f64; 3]) -> Rgb {
        Rgb(l.map(|v| (linear_to_srgb(v) * 255.0 + 0.5) as u8))
    }
}

/// The sRGB transfer curve undone: an encoded value in [0, 1] to linear light.
pub fn srgb_to_linear(v: f64) -> f64 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.04045 {
        v / 12.92
    } else {
        libm::pow((v + 0.055) / 1.055, 2.4)
    }
}

/// The sRGB transfer curve: linear light in [0, 1] to an encoded value in [0, 1].
pub fn linear_to_srgb(l: f64) -> f64 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * libm::pow(l, 1.0 / 2.4) - 0.055
    }
}

crate::names::named_enum!(
    /// How a frame is laid out.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Layout("layout") {
        /// The cloud fills the image.
        #[default]
        Cloud = "cloud",
        /// Curves panel on the left half, cloud on the right half.
        SideBySide = "side-by-side",
    }
);

/// How hit counts become brightness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToneMap {
    /// Every hit pixel at full brightness on the background: the paper's pictures.
    Points,
    /// The shading the paper proposes: a hit pixel starts dim (`floor`) and brightens linearly
    /// with each further hit up to full brightness at `saturation` hits (default: the white
    /// point, the 99.5th percentile of the counts of hit pixels).
    Density {
        /// Brightness of a pixel hit once, in [0, 1].
        floor: f64,
        /// Count at which brightness reaches 1; `None` picks the white point.
        saturation: Option<u32>,
    },
    /// Log density, the fractal-flame convention:
    /// `(exposure * ln(1 + c) / ln(1 + white)) ^ (1 / gamma)`, clamped to [0, 1], where `white`
    /// is the white point.
    Log {
        /// Brightness multiplier before the gamma.
        exposure: f64,
        /// Display gamma (> 0).
        gamma: f64,
    },
}

impl Default for ToneMap {
    fn default() -> Self {
        ToneMap::Log {
            exposure: 1.0,
            gamma: 2.2,
        }
    }
}

/// The largest density-filter radius, in output pixels: flam3's default is 9, and a kernel
/// this wide already blurs a 512-pixel picture to a few blobs. Scenes refuse more; the
/// renderer treats a larger radius as this one.
pub const MAX_FILTER_RADIUS: f64 = 256.0;

/// `render.density_filter`: density estimation (see `render::density_filter`): each pixel's
/// hits are spread over radius = max(min_radius, max_radius / hits ^ curve) output pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityFilter {
    /// Radius (output pixels) of a pixel hit once.
    pub max_radius: f64,
    /// Smallest radius (output pixels).
    pub min_radius: f64,
    /// Exponent of the shrinking with the hit count.
    pub curve: f64,
}

impl Default for DensityFilter {
    /// flam3's defaults: radius 9 down to 0, curve 0.4.
    fn default() -> Self {
        Self {
            max_radius: 9.0,
            min_radius: 0.0,
            curve: 0.4,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_colours_parse() {
        assert_eq!(Rgb::parse_hex("#ff8000"), Some(Rgb([255, 128, 0])));
        assert_eq!(Rgb::parse_hex("#fff"), Some(Rgb::WHITE));
        assert_eq!(Rgb::parse_hex("ff8000"), None);
        assert_eq!(Rgb::parse_hex("#ggg"), None);
        assert_eq!(Rgb([1, 2, 255]).to_hex(), "#0102ff");
    }

    #[test]
    fn every_byte_survives_the_trip_through_linear_light() {
        for v in 0..=255u8 {
            let c = Rgb([v, 255 - v, v / 3]);
            assert_eq!(Rgb::from_linear(c.to_linear()), c);
        }
        // Mid-grey #808080 is about 0.216 in linear light, not 0.5.
        assert!((Rgb([128; 3]).to_linear()[0] - 0.2158605).abs() < 1e-6);
    }
}
