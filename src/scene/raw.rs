//! The scene schema as serde sees it. Range checks run inside deserialization (`try_from`
//! newtypes), so ron and toml point their errors at the offending value.

use glam::{DVec2, DVec3};
use serde::Deserialize;

use super::diagnostic::{suggest, with_hint};
use crate::style::{Layout, Rgb};
use crate::timeline::Ease;

/// A finite point: `(x, y)` in RON, `[x, y]` in TOML.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "(f64, f64)")]
pub struct Point(pub DVec2);

impl TryFrom<(f64, f64)> for Point {
    type Error = String;
    fn try_from((x, y): (f64, f64)) -> Result<Self, String> {
        if x.is_finite() && y.is_finite() {
            Ok(Point(DVec2::new(x, y)))
        } else {
            Err(format!(
                "coordinates must be finite numbers, got ({x}, {y})"
            ))
        }
    }
}

/// A control point with two or three finite coordinates: `(x, y)` / `(x, y, z)` in RON,
/// `[x, y]` / `[x, y, z]` in TOML. A scene's points must all have the same number (checked by
/// the validator, which knows the whole scene).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The point (z = 0 for a 2-D point).
    pub at: DVec3,
    /// 2 or 3.
    pub dims: u8,
}

impl<'de> Deserialize<'de> for CurvePoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Coords;
        impl<'de> serde::de::Visitor<'de> for Coords {
            type Value = CurvePoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a point with 2 or 3 coordinates, (x, y) or (x, y, z)")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<CurvePoint, A::Error> {
                let mut c = Vec::with_capacity(3);
                while let Some(v) = seq.next_element::<f64>()? {
                    if c.len() == 3 {
                        return Err(serde::de::Error::custom(
                            "a point has 2 or 3 coordinates, got more",
                        ));
                    }
                    c.push(v);
                }
                if c.len() < 2 {
                    return Err(serde::de::Error::custom(format!(
                        "a point has 2 or 3 coordinates, got {}",
                        c.len()
                    )));
                }
                if c.iter().any(|v| !v.is_finite()) {
                    return Err(serde::de::Error::custom(format!(
                        "coordinates must be finite numbers, got {c:?}"
                    )));
                }
                Ok(CurvePoint {
                    at: DVec3::new(c[0], c[1], c.get(2).copied().unwrap_or(0.0)),
                    dims: c.len() as u8,
                })
            }
        }
        d.deserialize_tuple(3, Coords)
    }
}

/// A finite 3-D point: `(x, y, z)` in RON, `[x, y, z]` in TOML (a camera target).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "(f64, f64, f64)")]
pub struct Point3(pub DVec3);

impl TryFrom<(f64, f64, f64)> for Point3 {
    type Error = String;
    fn try_from((x, y, z): (f64, f64, f64)) -> Result<Self, String> {
        let p = DVec3::new(x, y, z);
        if p.is_finite() {
            Ok(Point3(p))
        } else {
            Err(format!(
                "coordinates must be finite numbers, got ({x}, {y}, {z})"
            ))
        }
    }
}

/// Three (quadratic) or four (cubic) control points: `[(x, y), (x, y), (x, y)]` in RON,
/// `[[x, y], ...]` in TOML.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "Vec<CurvePoint>")]
pub struct Control(pub Vec<CurvePoint>);

impl TryFrom<Vec<CurvePoint>> for Control {
    type Error = String;
    fn try_from(v: Vec<CurvePoint>) -> Result<Self, String> {
        match v.len() {
            3 | 4 => Ok(Control(v)),
            n => Err(format!(
                "a Bézier curve needs 3 control points (quadratic) or 4 (cubic), got {n}"
            )),
        }
    }
}

/// Defines a float newtype whose range is checked during deserialization.
macro_rules! checked_f64 {
    ($(#[$doc:meta])* $name:ident, $ok:expr, $what:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
        #[serde(try_from = "f64")]
        pub struct $name(pub f64);

        impl TryFrom<f64> for $name {
            type Error = String;
            fn try_from(v: f64) -> Result<Self, String> {
                let ok: fn(f64) -> bool = $ok;
                if ok(v) {
                    Ok($name(v))
                } else {
                    Err(format!(concat!($what, ", got {}"), v))
                }
            }
        }
    };
}

checked_f64!(
    /// The split parameter u of a curve: strictly between 0 and 1.
    Split, |v| v > 0.0 && v < 1.0, "u must lie strictly between 0 and 1"
);
checked_f64!(
    /// A positive finite number.
    Positive, |v| v.is_finite() && v > 0.0, "must be a positive finite number"
);
checked_f64!(
    /// A finite number >= 0.
    NonNegative, |v| v.is_finite() && v >= 0.0, "must be a finite number >= 0"
);
checked_f64!(
    /// A number in [0, 1].
    Unit, |v| (0.0..=1.0).contains(&v), "must lie in [0, 1]"
);
checked_f64!(
    /// The blend s of a curve's colour maps: in (0, 1].
    Blend, |v| v > 0.0 && v <= 1.0, "blend must lie in (0, 1] (1: a point takes the colour of the last map; small: a long colour memory)"
);

/// Defines a string-valued enum parsed case-sensitively from a fixed list of names, with a
/// "did you mean" for typos.
macro_rules! named {
    ($(#[$doc:meta])* $name:ident => $target:ty, $what:literal, { $($text:literal => $value:expr),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
        #[serde(try_from = "String")]
        pub struct $name(pub $target);

        impl $name {
            /// The accepted names.
            pub const NAMES: &'static [&'static str] = &[$($text),+];
        }

        impl TryFrom<String> for $name {
            type Error = String;
            fn try_from(s: String) -> Result<Self, String> {
                match s.as_str() {
                    $($text => Ok($name($value)),)+
                    _ => Err(with_hint(
                        format!(concat!("unknown ", $what, " `{}`, expected one of {}"), s,
                            Self::NAMES.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")),
                        suggest(&s, Self::NAMES.iter().copied()),
                    )),
                }
            }
        }
    };
}

named!(
    /// `"cloud"` or `"side-by-side"`.
    LayoutName => Layout, "layout", { "cloud" => Layout::Cloud, "side-by-side" => Layout::SideBySide }
);
named!(
    /// `"points"`, `"density"` or `"log"`.
    ToneName => ToneKind, "tone map", { "points" => ToneKind::Points, "density" => ToneKind::Density, "log" => ToneKind::Log }
);
named!(
    /// An interpolation mode name.
    EaseName => Ease, "interpolation", {
        "step" => Ease::Step, "linear" => Ease::Linear, "ease-in-out" => Ease::EaseInOut, "smooth" => Ease::Smooth
    }
);

/// Which tone map a scene names (its parameters are separate fields).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToneKind {
    /// Every hit pixel lit.
    Points,
    /// Linear brightening from a dim floor.
    Density,
    /// Log density.
    Log,
}

/// `#rrggbb` or `#rgb`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "String")]
pub struct Colour(pub Rgb);

impl TryFrom<String> for Colour {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        Rgb::parse_hex(&s)
            .map(Colour)
            .ok_or_else(|| format!("colour must be written #rrggbb or #rgb, got `{s}`"))
    }
}

/// Two colours, for a curve's maps w1 and w2: `["#ff0000", "#0000ff"]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "Vec<Colour>")]
pub struct ColourPair(pub [Rgb; 2]);

impl TryFrom<Vec<Colour>> for ColourPair {
    type Error = String;
    fn try_from(v: Vec<Colour>) -> Result<Self, String> {
        match v.as_slice() {
            [a, b] => Ok(ColourPair([a.0, b.0])),
            _ => Err(format!(
                "`colours` takes two colours, for the curve's maps w1 and w2, got {}",
                v.len()
            )),
        }
    }
}

/// Bits per PNG channel: 8 or 16.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "u32")]
pub struct Depth(pub u8);

impl TryFrom<u32> for Depth {
    type Error = String;
    fn try_from(v: u32) -> Result<Self, String> {
        match v {
            8 => Ok(Depth(8)),
            16 => Ok(Depth(16)),
            _ => Err(format!("canvas depth must be 8 or 16 bits, got {v}")),
        }
    }
}

/// Output size in pixels, each side 1..=16384: `(w, h)` in RON, `[w, h]` in TOML.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "(u32, u32)")]
pub struct Size(pub u32, pub u32);

/// Largest accepted side of a canvas.
pub const MAX_SIDE: u32 = 16_384;

impl TryFrom<(u32, u32)> for Size {
    type Error = String;
    fn try_from((w, h): (u32, u32)) -> Result<Self, String> {
        if (1..=MAX_SIDE).contains(&w) && (1..=MAX_SIDE).contains(&h) {
            Ok(Size(w, h))
        } else {
            Err(format!(
                "canvas size must be 1..={MAX_SIDE} pixels on each side, got {w}x{h}"
            ))
        }
    }
}

/// Supersampling factor per axis, 1..=8.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "u32")]
pub struct Supersample(pub u32);

impl TryFrom<u32> for Supersample {
    type Error = String;
    fn try_from(v: u32) -> Result<Self, String> {
        if (1..=8).contains(&v) {
            Ok(Supersample(v))
        } else {
            Err(format!("supersample must be 1..=8, got {v}"))
        }
    }
}

/// The whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename = "Scene", deny_unknown_fields)]
pub struct RawScene {
    /// Output image.
    #[serde(default)]
    pub canvas: RawCanvas,
    /// World window.
    #[serde(default)]
    pub view: RawView,
    /// Chaos game and tone map.
    #[serde(default)]
    pub render: RawRender,
    /// Frame rate and duration.
    #[serde(default)]
    pub timeline: RawTimeline,
    /// The curves.
    #[serde(default)]
    pub curves: Vec<RawCurve>,
    /// Mesh segmentation jobs (reserved; see the segmentation docs).
    #[serde(default)]
    pub jobs: Vec<RawJob>,
    /// The camera of a 3-D scene.
    pub camera: Option<RawCamera>,
}

checked_f64!(
    /// A field of view in degrees: 0 (orthographic) up to, not including, 179.
    FieldOfView, |v| (0.0..179.0).contains(&v), "fov must lie in [0, 179) degrees (0 is orthographic)"
);
checked_f64!(
    /// An elevation in degrees, -90..=90.
    Elevation, |v| (-90.0..=90.0).contains(&v), "elevation must lie in [-90, 90] degrees"
);
checked_f64!(
    /// A finite number.
    Finite, |v| v.is_finite(), "must be a finite number"
);
checked_f64!(
    /// A finite non-zero number (seconds per turn; negative turns the other way).
    Revolution, |v| v.is_finite() && v != 0.0, "revolution must be a finite, non-zero number of seconds per turn"
);

/// `camera`: a state, its keyframes and a revolution.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    /// The point at the image centre.
    pub target: Option<Point3>,
    /// Degrees around +z (0 looks from -y).
    pub azimuth: Option<Finite>,
    /// Degrees above the x-y plane.
    pub elevation: Option<Elevation>,
    /// Distance from the target to the eye.
    pub distance: Option<Positive>,
    /// Horizontal field of view in degrees (0: orthographic).
    pub fov: Option<FieldOfView>,
    /// Orthographic: world units across the image.
    pub width: Option<Positive>,
    /// Distance over which a point's weight halves.
    pub fog: Option<Positive>,
    /// Seconds per turn of the azimuth, over the whole animation.
    pub revolution: Option<Revolution>,
    /// Keyframes of the camera's fields.
    #[serde(default)]
    pub keyframes: Vec<RawCameraKey>,
}

/// One camera keyframe.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCameraKey {
    /// Time in seconds.
    pub time: NonNegative,
    /// The point at the image centre.
    pub target: Option<Point3>,
    /// Degrees around +z.
    pub azimuth: Option<Finite>,
    /// Degrees above the x-y plane.
    pub elevation: Option<Elevation>,
    /// Distance from the target to the eye.
    pub distance: Option<Positive>,
    /// Horizontal field of view in degrees.
    pub fov: Option<FieldOfView>,
    /// Orthographic width.
    pub width: Option<Positive>,
    /// Fog halving distance.
    pub fog: Option<Positive>,
    /// Interpolation into this keyframe.
    pub ease: Option<EaseName>,
}

/// `canvas`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCanvas {
    /// Output size in pixels.
    pub size: Option<Size>,
    /// Background colour.
    pub background: Option<Colour>,
    /// Foreground colour.
    pub foreground: Option<Colour>,
    /// Supersampling factor.
    pub supersample: Option<Supersample>,
    /// Layout.
    pub layout: Option<LayoutName>,
    /// RGBA PNGs whose alpha is the brightness (for compositing).
    pub transparent: Option<bool>,
    /// Bits per PNG channel.
    pub depth: Option<Depth>,
}

/// `view`: give `centre` + `width`, or `min` + `max`, or neither for a window fitted to the
/// attractor (`margin` applies to that fit).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawView {
    /// Window centre.
    #[serde(alias = "center")]
    pub centre: Option<Point>,
    /// Window width in world units (height follows the aspect).
    pub width: Option<Positive>,
    /// Lower-left corner.
    pub min: Option<Point>,
    /// Upper-right corner.
    pub max: Option<Point>,
    /// Margin of the automatic fit, as a fraction of the attractor's size.
    pub margin: Option<NonNegative>,
}

/// `render`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRender {
    /// Chaos-game points per frame.
    pub points: Option<u64>,
    /// Random seed.
    pub seed: Option<u64>,
    /// Tone map name.
    pub tone: Option<ToneName>,
    /// Log tone map: exposure.
    pub exposure: Option<Positive>,
    /// Log tone map: gamma.
    pub gamma: Option<Positive>,
    /// Density tone map: brightness of a single hit.
    pub floor: Option<Unit>,
    /// Density tone map: count at full brightness.
    pub saturation: Option<u32>,
    /// Steps each walker discards before plotting.
    pub warmup: Option<u32>,
    /// Log tone map: 1 keeps colours saturated, 0 applies the gamma per channel.
    pub vibrancy: Option<Unit>,
    /// Density estimation: spread sparse pixels' hits with a kernel that shrinks with density.
    pub density_filter: Option<RawDensityFilter>,
}

/// `render.density_filter`: radius = max(min_radius, max_radius / hits ^ curve), in output
/// pixels.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDensityFilter {
    /// The radius of a pixel hit once.
    pub max_radius: Option<NonNegative>,
    /// The smallest radius.
    pub min_radius: Option<NonNegative>,
    /// How fast the radius shrinks with the hit count.
    pub curve: Option<NonNegative>,
}

/// `timeline`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTimeline {
    /// Frames per second.
    pub fps: Option<Positive>,
    /// Duration in seconds (default: the last keyframe's time).
    pub duration: Option<NonNegative>,
}

/// One curve.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCurve {
    /// Unique name.
    pub name: String,
    /// Start as a copy of this curve (its state at its first keyframe).
    pub copy: Option<String>,
    /// Relative selection weight of the curve's maps.
    pub weight: Option<Positive>,
    /// The colour of both maps (until a keyframe changes it).
    #[serde(alias = "color")]
    pub colour: Option<Colour>,
    /// The colours of w1 and w2.
    #[serde(alias = "colors")]
    pub colours: Option<ColourPair>,
    /// The blend s of the colour maps.
    pub blend: Option<Blend>,
    /// Keyframes, in increasing time.
    #[serde(default)]
    pub keyframes: Vec<RawKeyframe>,
}

/// One keyframe: a time and any of the curve's properties.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawKeyframe {
    /// Time in seconds.
    pub time: NonNegative,
    /// P0.
    pub p0: Option<CurvePoint>,
    /// P1.
    pub p1: Option<CurvePoint>,
    /// P2.
    pub p2: Option<CurvePoint>,
    /// P3: makes the curve a cubic.
    pub p3: Option<CurvePoint>,
    /// All three (or, for a cubic, four) control points at once.
    pub control: Option<Control>,
    /// Split parameter.
    pub u: Option<Split>,
    /// Interpolation from the previous keyframe into this one.
    pub ease: Option<EaseName>,
    /// The colour of both maps from this keyframe on.
    #[serde(alias = "color")]
    pub colour: Option<Colour>,
    /// The colours of w1 and w2 from this keyframe on.
    #[serde(alias = "colors")]
    pub colours: Option<ColourPair>,
}

/// A mesh segmentation job: see [`super::job`].
pub use super::job::JobSpec as RawJob;
