//! The scene schema as serde sees it. Range checks run inside deserialization (`try_from`
//! newtypes), so ron and toml point their errors at the offending value.

use glam::{DVec2, DVec3};
use serde::Deserialize;

use nimbus_base::style::{Layout, Rgb};
use nimbus_geom::timeline::Ease;

/// Exactly two values, `(a, b)` in RON or `[a, b]` in TOML. A serde tuple reads the first two
/// elements of a longer TOML array and drops the rest silently; this refuses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pair<T>(pub T, pub T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Pair<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Two<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for Two<T> {
            type Value = Pair<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a pair of two values")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Pair<T>, A::Error> {
                use serde::de::Error;
                let a = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(0, &self))?;
                let b = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(1, &self))?;
                let mut n = 2;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n > 2 {
                    return Err(A::Error::custom(format!(
                        "expected 2 values, got {n}: the extra ones would be ignored"
                    )));
                }
                Ok(Pair(a, b))
            }
        }
        d.deserialize_tuple(2, Two(std::marker::PhantomData))
    }
}

/// The largest coordinate a scene may use: squares of the coordinates (in the maps and their
/// products) stay far from overflowing a double.
pub(super) const MAX_COORDINATE: f64 = 1e12;

/// A finite point: `(x, y)` in RON, `[x, y]` in TOML.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "Pair<f64>")]
pub(super) struct Point(pub DVec2);

impl TryFrom<Pair<f64>> for Point {
    type Error = String;
    fn try_from(Pair(x, y): Pair<f64>) -> Result<Self, String> {
        if x.is_finite() && y.is_finite() && x.abs().max(y.abs()) > MAX_COORDINATE {
            Err(format!(
                "coordinates must be at most {MAX_COORDINATE:e} in size (the maps' products \
                 would overflow), got ({x:e}, {y:e}); scale the scene down"
            ))
        } else if x.is_finite() && y.is_finite() {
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
pub(super) struct CurvePoint {
    /// The point (z = 0 for a 2-D point).
    pub(crate) at: DVec3,
    /// 2 or 3.
    pub(crate) dims: u8,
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
                if c.iter().any(|v| v.abs() > MAX_COORDINATE) {
                    return Err(serde::de::Error::custom(format!(
                        "coordinates must be at most {MAX_COORDINATE:e} in size (the maps' \
                         products would overflow), got {c:?}; scale the scene down"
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

/// A finite 3-D point: `(x, y, z)` in RON, `[x, y, z]` in TOML (a camera target): exactly three
/// coordinates, within the bounds of a control point's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "CurvePoint")]
pub(super) struct Point3(pub DVec3);

impl TryFrom<CurvePoint> for Point3 {
    type Error = String;
    fn try_from(p: CurvePoint) -> Result<Self, String> {
        if p.dims == 3 {
            Ok(Point3(p.at))
        } else {
            Err(format!(
                "a 3-D point needs 3 coordinates (x, y, z), got {}",
                p.dims
            ))
        }
    }
}

/// Three (quadratic) or four (cubic) control points: `[(x, y), (x, y), (x, y)]` in RON,
/// `[[x, y], ...]` in TOML.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "Vec<CurvePoint>")]
pub(super) struct Control(pub Vec<CurvePoint>);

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
        pub(super) struct $name(pub(super) f64);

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
    /// A curve's relative weight: a probability ratio far from the limits of a double.
    Weight, |v| (1e-9..=1e9).contains(&v), "must be a number between 1e-9 and 1e9 (weights are relative)"
);
checked_f64!(
    /// A finite number >= 0.
    NonNegative, |v| v.is_finite() && v >= 0.0, "must be a finite number >= 0"
);
checked_f64!(
    /// A density-filter radius in output pixels: 0..=MAX_FILTER_RADIUS (256).
    FilterRadius, |v| (0.0..=nimbus_base::style::MAX_FILTER_RADIUS).contains(&v),
    "a density-filter radius must be 0..=256 output pixels"
);
checked_f64!(
    /// A frame rate: MIN_FPS..=MAX_FPS frames per second (ffmpeg is handed the rate as a
    /// decimal number, and a million frames per second is far past any display).
    Fps, |v| (MIN_FPS..=MAX_FPS).contains(&v),
    "fps must be a positive number between 0.001 and 1000000 frames per second"
);
checked_f64!(
    /// A length in world units (a view's or an orthographic camera's width, a camera's
    /// distance): positive and at most 10 times the largest coordinate, past which the cloud
    /// is less than a pixel and the picture is silently empty.
    WorldLength, |v| v.is_finite() && v > 0.0 && v <= 10.0 * MAX_COORDINATE,
    "a length in world units must be positive and at most 1e13 (coordinates are at most 1e12)"
);
checked_f64!(
    /// A number in [0, 1].
    Unit, |v| (0.0..=1.0).contains(&v), "must lie in [0, 1]"
);
checked_f64!(
    /// The blend s of a curve's colour maps: in (0, 1].
    Blend, |v| v > 0.0 && v <= 1.0, "blend must lie in (0, 1] (1: a point takes the colour of the last map; small: a long colour memory)"
);

nimbus_base::names::named_enum!(
    /// Which tone map a scene names (its parameters are separate fields).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ToneKind("tone map") {
        /// Every hit pixel lit.
        Points = "points",
        /// Linear brightening from a dim floor.
        Density = "density",
        /// Log density.
        Log = "log",
    }
);

/// `#rrggbb`, `#rgb` or a CSS colour name.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "String")]
pub(super) struct Colour(pub Rgb);

impl TryFrom<String> for Colour {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        Rgb::parse(&s).map(Colour).ok_or_else(|| {
            let names = nimbus_base::style::CSS_COLOURS.iter().map(|(n, _)| *n);
            nimbus_base::names::with_hint(
                format!("a colour is #rrggbb, #rgb or a CSS name such as `black`, got `{s}`"),
                nimbus_base::names::suggest(&s, names),
            )
        })
    }
}

/// Two colours, for a curve's maps w1 and w2: `["#ff0000", "#0000ff"]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "Vec<Colour>")]
pub(super) struct ColourPair(pub(super) [Rgb; 2]);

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
pub(super) struct Depth(pub(super) u8);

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
#[serde(try_from = "Pair<u32>")]
pub(super) struct Size(pub u32, pub u32);

/// The slowest frame rate a scene may give: one frame in 1000 s.
pub const MIN_FPS: f64 = 1e-3;
/// The fastest frame rate a scene may give.
pub const MAX_FPS: f64 = 1e6;

/// The most chaos-game points a frame may take (`render.points`, `--iterations`): 1e13 points
/// run about 23 hours on one core at 120 M points/s, far beyond any real frame.
pub const MAX_POINTS: u64 = 10_000_000_000_000;

/// The narrowest perspective field of view, in degrees (a 2000 mm telephoto sees about 1).
pub const MIN_FOV: f64 = 0.1;

/// Largest accepted side of a canvas.
pub const MAX_SIDE: u32 = 16_384;

/// A canvas size or a point count outside what nimbus renders, in a scene or on the command
/// line (the same limits for both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitError {
    /// A side outside `1..=MAX_SIDE`.
    #[error("canvas size must be 1..={MAX_SIDE} pixels on each side, got {width}x{height}")]
    Size {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
    },
    /// No points.
    #[error("points must be at least 1")]
    NoPoints,
    /// More than [`MAX_POINTS`].
    #[error("points must be at most 1e13 per frame (about 30 hours on one core), got {0}")]
    TooManyPoints(u64),
}

/// The one check of a canvas size, for scene files and `--size` alike.
///
/// # Errors
/// [`LimitError::Size`] when a side is outside `1..=MAX_SIDE`.
pub fn check_size(w: u32, h: u32) -> Result<(), LimitError> {
    if (1..=MAX_SIDE).contains(&w) && (1..=MAX_SIDE).contains(&h) {
        Ok(())
    } else {
        Err(LimitError::Size {
            width: w,
            height: h,
        })
    }
}

/// The one check of a point count, for `render.points` and `--iterations` alike.
///
/// # Errors
/// [`LimitError::NoPoints`] for zero points, [`LimitError::TooManyPoints`] above
/// [`MAX_POINTS`].
pub fn check_points(points: u64) -> Result<(), LimitError> {
    if points == 0 {
        Err(LimitError::NoPoints)
    } else if points > MAX_POINTS {
        Err(LimitError::TooManyPoints(points))
    } else {
        Ok(())
    }
}

impl TryFrom<Pair<u32>> for Size {
    type Error = String;
    fn try_from(Pair(w, h): Pair<u32>) -> Result<Self, String> {
        check_size(w, h)
            .map(|()| Size(w, h))
            .map_err(|e| e.to_string())
    }
}

/// Supersampling factor per axis, 1..=8.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "u32")]
pub(super) struct Supersample(pub u32);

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
pub(super) struct RawScene {
    /// Output image.
    #[serde(default)]
    pub(crate) canvas: RawCanvas,
    /// World window.
    #[serde(default)]
    pub(crate) view: RawView,
    /// Chaos game and tone map.
    #[serde(default)]
    pub(crate) render: RawRender,
    /// Frame rate and duration.
    #[serde(default)]
    pub(crate) timeline: RawTimeline,
    /// The curves.
    #[serde(default)]
    pub(crate) curves: Vec<RawCurve>,
    /// Mesh segmentation jobs (see [`super::job`]) and measure jobs (see
    /// [`super::measure_job`]).
    #[serde(default)]
    pub(crate) jobs: Vec<super::measure_job::JobEntry>,
    /// The camera of a 3-D scene.
    pub(crate) camera: Option<RawCamera>,
    /// Light the cloud as a volume.
    pub(crate) light: Option<super::light::RawLight>,
    /// Lean the cloud by a wind's shear.
    pub(crate) wind: Option<super::wind::RawWind>,
}

checked_f64!(
    /// A field of view in degrees: 0 (orthographic), or from MIN_FOV up to, not including, 179.
    /// Narrower perspective views stand the eye so far off that the projection's precision
    /// collapses the picture (below about 1e-3 degrees it went blank).
    FieldOfView, |v| v == 0.0 || (MIN_FOV..179.0).contains(&v),
    "fov must be 0 (orthographic) or lie in [0.1, 179) degrees"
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

checked_f64!(
    /// A phase lobe's asymmetry g: strictly between -1 and 1.
    Asymmetry, |v| v > -1.0 && v < 1.0, "a phase lobe's asymmetry must lie strictly between -1 and 1 (0 scatters evenly, 0.8 strongly forward)"
);
checked_f64!(
    /// The smoothing of a lit volume, voxels: 0..=32.
    Smoothing, |v| (0.0..=32.0).contains(&v), "smoothing must lie in [0, 32] voxels"
);
checked_f64!(
    /// The roughness of turbulence: each octave's amplitude over the one before, (0, 1).
    Roughness, |v| v > 0.0 && v < 1.0, "turbulence.roughness must lie strictly between 0 and 1 (each octave's amplitude over the one before: 0.5 smooth, 0.78 the default, 0.9 very rough)"
);
checked_f64!(
    /// How strongly turbulence erodes a lit density: [0, 4].
    Erosion, |v| (0.0..=4.0).contains(&v), "turbulence.amount must lie in [0, 4] (0: none; about 1: the edges break up; 3: the core too)"
);
checked_f64!(
    /// A finite number >= 0 and at most 1e9 (an intensity, an extinction).
    Amount, |v| (0.0..=1e9).contains(&v), "must be a number in [0, 1e9]"
);

checked_f64!(
    /// A wind's shear: the horizontal lean per unit of height, at most 100 either way.
    Shear, |v| (-100.0..=100.0).contains(&v), "wind.shear must lie in [-100, 100] (the lean in world units per unit of height)"
);

/// Defines a u32 newtype whose range is checked during deserialization.
macro_rules! checked_u32 {
    ($(#[$doc:meta])* $name:ident, $range:expr, $what:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
        #[serde(try_from = "u32")]
        pub(super) struct $name(pub(super) u32);

        impl TryFrom<u32> for $name {
            type Error = String;
            fn try_from(v: u32) -> Result<Self, String> {
                if $range.contains(&v) {
                    Ok($name(v))
                } else {
                    Err(format!(concat!($what, ", got {}"), v))
                }
            }
        }
    };
}

checked_u32!(
    /// A lit volume's longest side in voxels.
    VolumeSide, 8..=1024, "light.volume must be 8..=1024 voxels along the longest side"
);
checked_u32!(
    /// A curve's scattered copies.
    ScatterCopies, 1..=64, "scatter.copies must be 1..=64"
);
checked_u32!(
    /// Scattering octaves.
    Octaves, 1..=8, "light.octaves must be 1..=8 (1: single scattering only)"
);

/// `camera`: a state, its keyframes and a revolution.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    /// The point at the image centre.
    pub(crate) target: Option<Point3>,
    /// Degrees around +z (0 looks from -y).
    pub(crate) azimuth: Option<Finite>,
    /// Degrees above the x-y plane.
    pub(crate) elevation: Option<Elevation>,
    /// Distance from the target to the eye.
    pub(crate) distance: Option<WorldLength>,
    /// Horizontal field of view in degrees (0: orthographic).
    pub(crate) fov: Option<FieldOfView>,
    /// Orthographic: world units across the image.
    pub(crate) width: Option<WorldLength>,
    /// Distance over which a point's weight halves.
    pub(crate) fog: Option<Positive>,
    /// Seconds per turn of the azimuth, over the whole animation.
    pub(crate) revolution: Option<Revolution>,
    /// Keyframes of the camera's fields.
    #[serde(default)]
    pub(crate) keyframes: Vec<RawCameraKey>,
}

/// One camera keyframe.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCameraKey {
    /// Time in seconds.
    pub(crate) time: NonNegative,
    /// The point at the image centre.
    pub(crate) target: Option<Point3>,
    /// Degrees around +z.
    pub(crate) azimuth: Option<Finite>,
    /// Degrees above the x-y plane.
    pub(crate) elevation: Option<Elevation>,
    /// Distance from the target to the eye.
    pub(crate) distance: Option<WorldLength>,
    /// Horizontal field of view in degrees.
    pub(crate) fov: Option<FieldOfView>,
    /// Orthographic width.
    pub(crate) width: Option<WorldLength>,
    /// Fog halving distance.
    pub(crate) fog: Option<Positive>,
    /// Interpolation into this keyframe.
    pub(crate) ease: Option<Ease>,
}

/// `canvas`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCanvas {
    /// Output size in pixels.
    pub(crate) size: Option<Size>,
    /// Background colour.
    pub(crate) background: Option<Colour>,
    /// Foreground colour.
    pub(crate) foreground: Option<Colour>,
    /// Supersampling factor.
    pub(crate) supersample: Option<Supersample>,
    /// Layout.
    pub(crate) layout: Option<Layout>,
    /// RGBA PNGs whose alpha is the brightness (for compositing).
    pub(crate) transparent: Option<bool>,
    /// Bits per PNG channel.
    pub(crate) depth: Option<Depth>,
}

/// `view`: give `centre` + `width`, or `min` + `max`, or neither for a window fitted to the
/// attractor (`margin` applies to that fit).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawView {
    /// Window centre.
    #[serde(alias = "center")]
    pub(crate) centre: Option<Point>,
    /// Window width in world units (height follows the aspect).
    pub(crate) width: Option<WorldLength>,
    /// Lower-left corner.
    pub(crate) min: Option<Point>,
    /// Upper-right corner.
    pub(crate) max: Option<Point>,
    /// Margin of the automatic fit, as a fraction of the attractor's size.
    pub(crate) margin: Option<NonNegative>,
}

/// `render`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRender {
    /// Chaos-game points per frame.
    pub(crate) points: Option<u64>,
    /// Random seed.
    pub(crate) seed: Option<u64>,
    /// Tone map name.
    pub(crate) tone: Option<ToneKind>,
    /// Log tone map: exposure.
    pub(crate) exposure: Option<Positive>,
    /// Log tone map: gamma.
    pub(crate) gamma: Option<Positive>,
    /// Density tone map: brightness of a single hit.
    pub(crate) floor: Option<Unit>,
    /// Density tone map: count at full brightness.
    pub(crate) saturation: Option<u32>,
    /// Steps each walker discards before plotting.
    pub(crate) warmup: Option<u32>,
    /// Log tone map: 1 keeps colours saturated, 0 applies the gamma per channel.
    pub(crate) vibrancy: Option<Unit>,
    /// Density estimation: spread sparse pixels' hits with a kernel that shrinks with density.
    pub(crate) density_filter: Option<RawDensityFilter>,
}

/// `render.density_filter`: radius = max(min_radius, max_radius / hits ^ curve), in output
/// pixels.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDensityFilter {
    /// The radius of a pixel hit once.
    pub(super) max_radius: Option<FilterRadius>,
    /// The smallest radius.
    pub(super) min_radius: Option<FilterRadius>,
    /// How fast the radius shrinks with the hit count.
    pub(super) curve: Option<NonNegative>,
}

/// `timeline`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTimeline {
    /// Frames per second.
    pub(crate) fps: Option<Fps>,
    /// Duration in seconds (default: the last keyframe's time).
    pub(crate) duration: Option<NonNegative>,
}

/// One curve.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCurve {
    /// Unique name.
    pub(crate) name: String,
    /// Start as a copy of this curve (its state at its first keyframe).
    pub(crate) copy: Option<String>,
    /// Relative selection weight of the curve's maps.
    pub(crate) weight: Option<Weight>,
    /// The colour of both maps (until a keyframe changes it).
    #[serde(alias = "color")]
    pub(crate) colour: Option<Colour>,
    /// The colours of w1 and w2.
    #[serde(alias = "colors")]
    pub(crate) colours: Option<ColourPair>,
    /// The blend s of the colour maps.
    pub(crate) blend: Option<Blend>,
    /// Seeded, jittered copies of the curve beside it (turbulence).
    pub(crate) scatter: Option<RawScatter>,
    /// Keyframes, in increasing time.
    #[serde(default)]
    pub(crate) keyframes: Vec<RawKeyframe>,
}

/// `scatter: (copies: N, jitter: J, seed: S)` on a curve.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScatter {
    /// How many copies.
    pub(crate) copies: ScatterCopies,
    /// How far (world units) each control point of a copy may lie from the curve's.
    pub(crate) jitter: Option<NonNegative>,
    /// The copies' seed.
    pub(crate) seed: Option<u64>,
}

/// One keyframe: a time and any of the curve's properties.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawKeyframe {
    /// Time in seconds.
    pub(crate) time: NonNegative,
    /// P0.
    pub(crate) p0: Option<CurvePoint>,
    /// P1.
    pub(crate) p1: Option<CurvePoint>,
    /// P2.
    pub(crate) p2: Option<CurvePoint>,
    /// P3: makes the curve a cubic.
    pub(crate) p3: Option<CurvePoint>,
    /// All three (or, for a cubic, four) control points at once.
    pub(crate) control: Option<Control>,
    /// Split parameter.
    pub(crate) u: Option<Split>,
    /// Interpolation from the previous keyframe into this one.
    pub(crate) ease: Option<Ease>,
    /// The colour of both maps from this keyframe on.
    #[serde(alias = "color")]
    pub(crate) colour: Option<Colour>,
    /// The colours of w1 and w2 from this keyframe on.
    #[serde(alias = "colors")]
    pub(crate) colours: Option<ColourPair>,
    /// The scatter's jitter from this keyframe on.
    pub(crate) jitter: Option<NonNegative>,
}
