//! Average surface slope (molaR's `Slope`): the area-weighted mean angle between the face
//! normals and +z.

use super::MeasureError;
use super::surface::{Surface, round_half_even};

/// How each face's slope is taken before averaging.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SlopeRounding {
    /// Whole degrees, halves to even, as molaR does (the quirk).
    #[default]
    Degrees,
    /// The exact angle.
    Exact,
}

/// Slope of a mesh: the pinned JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Slope {
    /// |Σ σ_f A_f / Σ A_f| in degrees.
    pub mean: f64,
}

/// Slope with its per-face angles, for maps.
#[derive(Debug, Clone)]
pub struct SlopeFaces {
    /// The mean.
    pub summary: Slope,
    /// Each face's angle from +z in degrees (0 to 180; overhangs are not folded back).
    pub angle: Vec<f64>,
}

/// Computes the slope of `surface`.
///
/// # Errors
/// [`MeasureError::NoArea`] when the surface has no area.
pub fn slope(surface: &Surface<'_>, rounding: SlopeRounding) -> Result<SlopeFaces, MeasureError> {
    let angle: Vec<f64> = surface
        .normals()
        .iter()
        .map(|n| {
            let deg = n.z.clamp(-1.0, 1.0).acos().to_degrees();
            match rounding {
                SlopeRounding::Degrees => round_half_even(deg),
                SlopeRounding::Exact => deg,
            }
        })
        .collect();
    let area = surface.area();
    if area <= 0.0 {
        return Err(MeasureError::NoArea);
    }
    let weighted: f64 = angle.iter().zip(surface.areas()).map(|(s, a)| s * a).sum();
    Ok(SlopeFaces {
        summary: Slope {
            mean: (weighted / area).abs(),
        },
        angle,
    })
}
