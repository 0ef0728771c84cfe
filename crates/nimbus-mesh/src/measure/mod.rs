//! Dental topography measures as the R package molaR 6.0 computes them: Dirichlet normal
//! energy ([`dne`]), relief index ([`rfi`]), orientation patch count ([`opc`], with its rotated
//! mean OPCR), average slope ([`slope`]) and area-relative curvature ([`arc`]).
//!
//! By default every measure reproduces molaR's numbers, quirks included (see
//! `docs/measure.md`); [`Fixes`] switches on corrected variants of the quirks that are plain
//! errors. Everything takes a [`Surface`] (a mesh with its shared per-face data) and returns
//! plain values; [`measure`] runs the selected measures on one mesh.

mod alpha_hull;
pub mod arc;
pub mod dne;
mod error;
pub mod opc;
pub mod rfi;
pub mod slope;
mod surface;

use crate::mesh::Mesh;

pub use alpha_hull::HullError;
pub use arc::Arc;
pub use dne::{Dne, DneParams, KappaRule, LoneVertexNormal, OutlierScope};
pub use error::MeasureError;
pub use opc::{Opc, Opcr, PatchRule};
pub use rfi::Rfi;
pub use slope::{Slope, SlopeRounding};
pub use surface::{BoundaryDiscard, SizeRule, Surface};

nimbus_base::names::named_enum!(
    /// The six measures, in their JSON and CSV order.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum MeasureName("measure") {
        /// Dirichlet normal energy.
        Dne = "dne",
        /// Relief index.
        Rfi = "rfi",
        /// Orientation patch count.
        Opc = "opc",
        /// OPC averaged over rotations.
        Opcr = "opcr",
        /// Average slope.
        Slope = "slope",
        /// Area-relative curvature.
        Arc = "arc",
    }
);

impl MeasureName {
    /// All six, in order.
    pub const ALL: [MeasureName; 6] = [
        MeasureName::Dne,
        MeasureName::Rfi,
        MeasureName::Opc,
        MeasureName::Opcr,
        MeasureName::Slope,
        MeasureName::Arc,
    ];
}

/// Corrected variants of molaR's quirks; all off by default (molaR's numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Fixes {
    /// `S` from the true centroid size, not molaR's position-dependent one.
    pub size: SizeRule,
    /// Kappa over the three edges, not molaR's (a, b) twice and (b, c) never.
    pub kappa: KappaRule,
    /// A vertex with one face gets that face's normal, not zero.
    pub lone_normal: LoneVertexNormal,
    /// Slopes not rounded to whole degrees.
    pub slope: SlopeRounding,
}

impl Fixes {
    /// The names of the fixes: `size`, `kappa`, `lone-normal`, `slope`, or `all`.
    pub const NAMES: [&'static str; 5] = ["size", "kappa", "lone-normal", "slope", "all"];

    /// The fixes named in `names` (any of [`Fixes::NAMES`]); molaR's behaviour elsewhere.
    ///
    /// # Errors
    /// [`MeasureError::UnknownFix`] for the first unknown name.
    pub fn named(names: &[String]) -> Result<Fixes, MeasureError> {
        if let Some(bad) = names.iter().find(|n| !Self::NAMES.contains(&n.as_str())) {
            return Err(MeasureError::UnknownFix { name: bad.clone() });
        }
        let on = |name: &str| names.iter().any(|n| n == name || n == "all");
        Ok(Fixes {
            size: if on("size") {
                SizeRule::Centroid
            } else {
                SizeRule::Molar
            },
            kappa: if on("kappa") {
                KappaRule::ThreeEdges
            } else {
                KappaRule::Molar
            },
            lone_normal: if on("lone-normal") {
                LoneVertexNormal::Face
            } else {
                LoneVertexNormal::Zero
            },
            slope: if on("slope") {
                SlopeRounding::Exact
            } else {
                SlopeRounding::Degrees
            },
        })
    }
}

/// The most OPCR rotations: a full turn in whole degrees (molaR's default is 8; each
/// rotation is a whole OPC pass).
pub const MAX_STEPS: u32 = 360;

/// The parameters of every measure, defaulting as molaR 6.0's code does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// DNE: percentage of the highest energies dropped (0.1).
    pub outliers: f64,
    /// DNE: the convex/concave threshold on kappa (0).
    pub kappa: f64,
    /// DNE and ARC: which boundary faces are zeroed (vertex).
    pub boundary: BoundaryDiscard,
    /// DNE: where the outlier quantile is taken (combined, molaR's `oex = 'c'`).
    pub scope: OutlierScope,
    /// RFI: the α-hull's disc radius in molaR's scaled units (0.075; its help says 0.06).
    pub alpha: f64,
    /// OPC and OPCR: which patches count.
    pub patches: PatchRule,
    /// OPC: rotation of the normals in degrees (0).
    pub rotation: f64,
    /// OPCR: number of rotations (8; at most [`MAX_STEPS`]).
    pub steps: u32,
    /// OPCR: degrees between rotations (5.625).
    pub step_size: f64,
    /// ARC: the quantiles outside which values are zeroed (0.01, 0.99).
    pub arc_range: (f64, f64),
    /// Corrected variants.
    pub fixes: Fixes,
}

/// The one place the numeric defaults are written: [`DneParams::default`], `nimbus measure`'s
/// flags and a scene's measure jobs all read them from here (the enums' defaults are their
/// `#[default]` variants, the patch rule's [`PatchRule::default`]).
impl Default for Params {
    fn default() -> Self {
        Params {
            outliers: 0.1,
            kappa: 0.0,
            boundary: BoundaryDiscard::default(),
            scope: OutlierScope::default(),
            alpha: 0.075,
            patches: PatchRule::default(),
            rotation: 0.0,
            steps: 8,
            step_size: 5.625,
            arc_range: (0.01, 0.99),
            fixes: Fixes::default(),
        }
    }
}

impl Params {
    /// DNE's share of the parameters.
    pub fn dne(&self) -> DneParams {
        DneParams {
            outliers: self.outliers,
            kappa: self.kappa,
            boundary: self.boundary,
            scope: self.scope,
            kappa_rule: self.fixes.kappa,
            lone_normal: self.fixes.lone_normal,
        }
    }

    /// Checks ranges a user can get wrong.
    ///
    /// # Errors
    /// [`MeasureError::NotFinite`], [`MeasureError::OutOfRange`] or [`MeasureError::TooFew`],
    /// naming the parameter ([`MeasureError::parameter`]).
    pub fn validate(&self) -> Result<(), MeasureError> {
        let finite = |name: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(MeasureError::NotFinite { name, value })
            }
        };
        finite("outliers", self.outliers)?;
        finite("kappa", self.kappa)?;
        finite("alpha", self.alpha)?;
        finite("min-area", self.patches.min_area)?;
        finite("step-size", self.step_size)?;
        finite("rotation", self.rotation)?;
        if !(0.0..100.0).contains(&self.outliers) {
            return Err(MeasureError::OutOfRange {
                name: "outliers",
                value: self.outliers,
                expected: "is a percentage in [0, 100)",
            });
        }
        if self.alpha <= 0.0 {
            return Err(MeasureError::OutOfRange {
                name: "alpha",
                value: self.alpha,
                expected: "must be positive",
            });
        }
        if !(0.0..1.0).contains(&self.patches.min_area) {
            return Err(MeasureError::OutOfRange {
                name: "min-area",
                value: self.patches.min_area,
                expected: "is a fraction of the surface area in [0, 1)",
            });
        }
        if self.steps == 0 {
            return Err(MeasureError::TooFew {
                name: "steps",
                min: 1,
            });
        }
        if self.steps > MAX_STEPS {
            return Err(MeasureError::OutOfRange {
                name: "steps",
                value: f64::from(self.steps),
                expected: "must be 1..=360 rotations (molaR's default is 8)",
            });
        }
        // Angles beyond a turn lose their degrees to rounding (1e308 degrees is no angle).
        if self.rotation.abs() > 360.0 {
            return Err(MeasureError::OutOfRange {
                name: "rotation",
                value: self.rotation,
                expected: "must be an angle in degrees in [-360, 360]",
            });
        }
        if !(self.step_size > 0.0 && self.step_size <= 360.0) {
            return Err(MeasureError::OutOfRange {
                name: "step-size",
                value: self.step_size,
                expected: "must be an angle in degrees in (0, 360]",
            });
        }
        Ok(())
    }
}

/// One measure's outcome: its values, or why it could not be computed on this mesh
/// (`{"error": "..."}` in JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Outcome<T> {
    /// The measure's values.
    Value(T),
    /// Why it failed.
    Failed {
        /// The message.
        error: String,
    },
}

impl<T> Outcome<T> {
    /// The error becomes its message: `Outcome` is output data, serialized as written.
    fn from_result(r: Result<T, MeasureError>) -> Self {
        match r {
            Ok(v) => Outcome::Value(v),
            Err(e) => Outcome::Failed {
                error: e.to_string(),
            },
        }
    }

    /// The values, when computed.
    pub fn value(&self) -> Option<&T> {
        match self {
            Outcome::Value(v) => Some(v),
            Outcome::Failed { .. } => None,
        }
    }
}

/// The selected measures of one mesh (absent keys were not asked for).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Measures {
    /// DNE.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dne: Option<Outcome<Dne>>,
    /// RFI.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rfi: Option<Outcome<Rfi>>,
    /// OPC.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub opc: Option<Outcome<Opc>>,
    /// OPCR.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub opcr: Option<Outcome<Opcr>>,
    /// Slope.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slope: Option<Outcome<Slope>>,
    /// ARC.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arc: Option<Outcome<Arc>>,
}

/// Runs the measures in `which` on `surface`.
pub fn measure(surface: &Surface<'_>, params: &Params, which: &[MeasureName]) -> Measures {
    let mut m = Measures::default();
    for &name in which {
        match name {
            MeasureName::Dne => {
                let r = dne::dne(surface, &params.dne()).map(|d| d.summary);
                m.dne = Some(Outcome::from_result(r));
            }
            MeasureName::Rfi => {
                let r = rfi::rfi(surface, params.alpha).map(|r| r.summary);
                m.rfi = Some(Outcome::from_result(r));
            }
            MeasureName::Opc => {
                let r = opc::opc(surface, params.rotation, &params.patches).map(|o| o.summary);
                m.opc = Some(Outcome::from_result(r));
            }
            MeasureName::Opcr => {
                let r = opc::opcr(surface, params.steps, params.step_size, &params.patches);
                m.opcr = Some(Outcome::from_result(r));
            }
            MeasureName::Slope => {
                let r = slope::slope(surface, params.fixes.slope).map(|s| s.summary);
                m.slope = Some(Outcome::from_result(r));
            }
            MeasureName::Arc => {
                let a = arc::arc(surface, params.boundary, params.arc_range).summary;
                m.arc = Some(Outcome::Value(a));
            }
        }
    }
    m
}

/// A mesh made ready for measuring the way molaR's cleaning does: zero-area faces dropped
/// (and the vertices only they used).
#[derive(Debug, Clone)]
pub struct Cleaned {
    /// The mesh to measure.
    pub mesh: Mesh,
    /// How many zero-area faces were dropped.
    pub zero_area_faces: usize,
}

/// Drops zero-area faces.
///
/// # Errors
/// [`MeasureError::ZeroArea`] when no face has area.
pub fn clean(mesh: &Mesh) -> Result<Cleaned, MeasureError> {
    let areas = crate::mesh::face_areas(mesh);
    let keep: Vec<[u32; 3]> = mesh
        .faces()
        .iter()
        .zip(&areas)
        .filter(|(_, a)| **a > 0.0)
        .map(|(f, _)| *f)
        .collect();
    let dropped = mesh.face_count() - keep.len();
    if keep.is_empty() {
        return Err(MeasureError::ZeroArea {
            faces: mesh.face_count(),
        });
    }
    if dropped == 0 {
        return Ok(Cleaned {
            mesh: mesh.clone(),
            zero_area_faces: 0,
        });
    }
    let mut index = vec![u32::MAX; mesh.vertex_count()];
    let mut positions = Vec::new();
    let faces = keep
        .iter()
        .map(|f| {
            f.map(|v| {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = positions.len() as u32;
                    positions.push(mesh.positions()[v as usize]);
                }
                index[v as usize]
            })
        })
        .collect();
    let mesh = Mesh::new(positions, faces)?;
    Ok(Cleaned {
        mesh,
        zero_area_faces: dropped,
    })
}

/// Whether most face normals point down (−z), as molaR's orientation guess would flag.
pub fn faces_mostly_down(surface: &Surface<'_>) -> bool {
    let down = surface.normals().iter().filter(|n| n.z < 0.0).count();
    2 * down > surface.normals().len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    // Users read these texts in the CLI's stderr, in `{"error": "..."}` and in CSV cells, and
    // tests of the binary match them: a typed error must not reword them.
    #[test]
    fn errors_keep_their_texts() {
        let bad = |edit: fn(&mut Params)| {
            let mut p = Params::default();
            edit(&mut p);
            p.validate().map_err(|e| (e.to_string(), e.parameter()))
        };
        assert_eq!(
            bad(|p| p.outliers = 100.0),
            Err((
                "outliers is a percentage in [0, 100), not 100".to_string(),
                Some("outliers")
            ))
        );
        assert_eq!(
            bad(|p| p.step_size = f64::NAN),
            Err((
                "step-size must be a finite number, not NaN".to_string(),
                Some("step-size")
            ))
        );
        assert_eq!(
            bad(|p| p.alpha = -0.5),
            Err((
                "alpha must be positive, not -0.5".to_string(),
                Some("alpha")
            ))
        );
        assert_eq!(
            bad(|p| p.patches.min_area = 1.5),
            Err((
                "min-area is a fraction of the surface area in [0, 1), not 1.5".to_string(),
                Some("min-area")
            ))
        );
        assert_eq!(
            bad(|p| p.steps = 0),
            Err(("steps must be at least 1".to_string(), Some("steps")))
        );
        assert_eq!(
            bad(|p| p.steps = u32::MAX),
            Err((
                "steps must be 1..=360 rotations (molaR's default is 8), not 4294967295"
                    .to_string(),
                Some("steps")
            ))
        );
        for (edit, name) in [
            (
                (|p: &mut Params| p.rotation = 1e308) as fn(&mut Params),
                "rotation",
            ),
            (|p| p.rotation = -361.0, "rotation"),
            (|p| p.step_size = 1e308, "step-size"),
            (|p| p.step_size = 0.0, "step-size"),
        ] {
            assert_eq!(bad(edit).map_err(|e| e.1), Err(Some(name)));
        }
        assert_eq!(bad(|p| p.steps = MAX_STEPS), Ok(()));
        assert_eq!(bad(|p| p.rotation = -360.0), Ok(()));
        assert_eq!(bad(|_| {}), Ok(()));

        let fixes = Fixes::named(&["size".into(), "sise".into()]).map_err(|e| e.to_string());
        assert_eq!(
            fixes,
            Err("\"sise\": expected size, kappa, lone-normal, slope, all".to_string())
        );

        // Three collinear vertices: the one face has no area.
        let flat = Mesh::new(vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X], vec![[0, 1, 2]])
            .map_err(|e| e.to_string());
        let cleaned = flat.map(|m| clean(&m).map(|_| ()).map_err(|e| e.to_string()));
        assert_eq!(cleaned, Ok(Err("all 1 faces have zero area".to_string())));

        // A wrapped error shows its source's text unchanged.
        let hull = MeasureError::from(alpha_hull::HullError::Trimmed);
        assert_eq!(
            hull.to_string(),
            "alpha adjustment required (an arc of the alpha hull would be trimmed)"
        );
        assert!(std::error::Error::source(&hull).is_some());
        assert_eq!(hull.parameter(), None);
    }
}
