//! The accuracy knobs users trade speed against (DESIGN.md §2, §4): how spheres and
//! triangles are intersected and how secondary rays leave a surface.
//!
//! Each knob becomes a pipeline-overridable constant of `shaders/raytrace.wgsl`, so the
//! variant not chosen is folded away when the pipeline is built, and the f64 reference
//! implements every variant under the same name. They are set in a scene's `[render]`
//! table, on the command line, and in the viewer's panel.

use std::fmt;

use serde::Deserialize;

/// How rays are intersected with spheres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SphereForm {
    /// The lecture's quadratic formula: loses all precision far from the sphere.
    #[default]
    Lecture,
    /// Ray Tracing Gems ch. 7: perpendicular-vector discriminant and the `q` root trick.
    Stable,
}

/// How rays are intersected with triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum TriangleForm {
    /// The lecture's Cramer's rule: cracks on shared edges.
    #[default]
    Cramer,
    /// Möller–Trumbore (1997), with its absolute determinant epsilon.
    MollerTrumbore,
    /// Woop, Benthin, Wald (2013): no cracks on shared edges or vertices.
    Watertight,
}

/// Where shadow rays start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum OffsetMethod {
    /// A fixed 1e-4 along the normal: right for scenes of size ~1 near the origin.
    #[default]
    Fixed,
    /// Wächter & Binder (Ray Tracing Gems ch. 6): a number of ulps along the normal.
    ScaleAware,
}

/// The full set of knobs of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Accuracy {
    /// Sphere intersection.
    #[serde(default)]
    pub sphere: SphereForm,
    /// Triangle intersection.
    #[serde(default)]
    pub triangle: TriangleForm,
    /// Secondary-ray origin offset.
    #[serde(default)]
    pub offset: OffsetMethod,
}

impl SphereForm {
    /// Every variant, for benchmarks and the panel.
    pub const ALL: [SphereForm; 2] = [SphereForm::Lecture, SphereForm::Stable];
}

impl TriangleForm {
    /// Every variant.
    pub const ALL: [TriangleForm; 3] =
        [TriangleForm::Cramer, TriangleForm::MollerTrumbore, TriangleForm::Watertight];
}

impl OffsetMethod {
    /// Every variant.
    pub const ALL: [OffsetMethod; 2] = [OffsetMethod::Fixed, OffsetMethod::ScaleAware];
}

impl Accuracy {
    /// The pipeline constants of `shaders/raytrace.wgsl` for these knobs.
    pub fn constants(&self) -> [(&'static str, f64); 3] {
        [
            ("SPHERE_FORM", self.sphere as u32 as f64),
            ("TRIANGLE_FORM", self.triangle as u32 as f64),
            ("OFFSET_METHOD", self.offset as u32 as f64),
        ]
    }
}

impl fmt::Display for SphereForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SphereForm::Lecture => "lecture",
            SphereForm::Stable => "stable",
        })
    }
}

impl fmt::Display for TriangleForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TriangleForm::Cramer => "cramer",
            TriangleForm::MollerTrumbore => "moller-trumbore",
            TriangleForm::Watertight => "watertight",
        })
    }
}

impl fmt::Display for OffsetMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OffsetMethod::Fixed => "fixed",
            OffsetMethod::ScaleAware => "scale-aware",
        })
    }
}

impl fmt::Display for Accuracy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sphere {}, triangle {}, offset {}", self.sphere, self.triangle, self.offset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_number_the_variants_as_the_shader_does() {
        let a = Accuracy {
            sphere: SphereForm::Stable,
            triangle: TriangleForm::Watertight,
            offset: OffsetMethod::ScaleAware,
        };
        assert_eq!(a.constants(), [("SPHERE_FORM", 1.0), ("TRIANGLE_FORM", 2.0), ("OFFSET_METHOD", 1.0)]);
        assert_eq!(
            Accuracy::default().constants(),
            [("SPHERE_FORM", 0.0), ("TRIANGLE_FORM", 0.0), ("OFFSET_METHOD", 0.0)]
        );
    }
}
