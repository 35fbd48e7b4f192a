//! `[[planes]]`, `[[quadrics]]` and `[[tori]]` (docs/design.md §17; their file structs
//! are in `file.rs`) validated into [`Shape`]s with every error located at its value.

use glam::DVec3;
use toml::Spanned;

use super::file::{MaterialTable, PlaneFile, QuadricFile, QuadricName, TorusFile, Validator, Vec3File};
use super::shapes::{NamedQuadric, PlaneBound, Shape, ShapeKind, basis_about};
use super::*;

impl Validator<'_> {
    /// A unit direction from a nonzero vector.
    fn direction(&self, v: &Vec3File, what: &'static str) -> Result<DVec3, SceneError> {
        let d = self.point(v, what)?;
        let n = d.normalize_or_zero();
        if n == DVec3::ZERO || !n.is_finite() {
            return Err(
                self.error(v.span(), SceneErrorKind::NotPositive { what: "direction's length", value: 0.0 })
            );
        }
        Ok(n)
    }

    pub(super) fn plane(
        &self,
        plane: &Spanned<PlaneFile>,
        table: &mut MaterialTable,
    ) -> Result<Shape, SceneError> {
        let p = plane.get_ref();
        let center = self.point(&p.point, "plane point")?;
        let normal = self.direction(&p.normal, "plane normal")?;
        let bound = match (&p.size, &p.radius) {
            (Some(_), Some(radius)) => {
                return Err(self.error(
                    radius.span(),
                    SceneErrorKind::ShapeFields(
                        "a plane is bounded by a `size` or a `radius`, not both".into(),
                    ),
                ));
            }
            (Some(size), None) => {
                let [w, h] = *size.get_ref();
                for value in [w, h] {
                    self.positive(&Spanned::new(size.span(), value), "plane size")?;
                }
                PlaneBound::Rectangle { half: [0.5 * w, 0.5 * h] }
            }
            (None, Some(radius)) => PlaneBound::Disc { radius: self.positive(radius, "plane radius")? },
            (None, None) => PlaneBound::Unbounded,
        };
        let material = self.material(&p.color, &p.material, table)?;
        Ok(Shape { kind: ShapeKind::Plane { bound }, center, axes: basis_about(normal), material })
    }

    pub(super) fn torus(
        &self,
        torus: &Spanned<TorusFile>,
        table: &mut MaterialTable,
    ) -> Result<Shape, SceneError> {
        let t = torus.get_ref();
        let center = self.point(&t.center, "torus center")?;
        let axis = match &t.axis {
            Some(a) => self.direction(a, "torus axis")?,
            None => DVec3::Y,
        };
        let major = self.positive(&t.major, "torus major radius")?;
        let minor = self.positive(&t.minor, "torus minor radius")?;
        if minor >= major {
            return Err(self.error(
                t.minor.span(),
                SceneErrorKind::ShapeFields(format!(
                    "a torus's minor radius ({minor}) must be less than its major radius ({major}): \
                     the tube may not reach the axis"
                )),
            ));
        }
        let material = self.material(&t.color, &t.material, table)?;
        Ok(Shape { kind: ShapeKind::Torus { major, minor }, center, axes: basis_about(axis), material })
    }

    pub(super) fn quadric(
        &self,
        quadric: &Spanned<QuadricFile>,
        table: &mut MaterialTable,
    ) -> Result<Shape, SceneError> {
        let q = quadric.get_ref();
        let center = match &q.center {
            Some(c) => self.point(c, "quadric center")?,
            None => DVec3::ZERO,
        };
        let axis = match &q.axis {
            Some(a) => self.direction(a, "quadric axis")?,
            None => DVec3::Z,
        };
        let mut kind = match (&q.shape, &q.coefficients) {
            (Some(_), Some(c)) => {
                return Err(self.error(
                    c.span(),
                    SceneErrorKind::ShapeFields("give a named `shape` or `coefficients`, not both".into()),
                ));
            }
            (None, None) => {
                return Err(self.error(
                    quadric.span(),
                    SceneErrorKind::ShapeFields(
                        "a quadric needs `shape = \"ellipsoid\"` (or cylinder, cone, paraboloid, \
                         hyperboloid) or the ten `coefficients`"
                            .into(),
                    ),
                ));
            }
            (None, Some(c)) => self.coefficients(q, c)?,
            (Some(name), None) => self.named_quadric(q, name)?.surface(),
        };
        if let ShapeKind::Quadric { clip, .. } = &mut kind {
            match (&q.clip_min, &q.clip_max) {
                (Some(lo), Some(hi)) => {
                    let (min, max) = (self.point(lo, "clip_min")?, self.point(hi, "clip_max")?);
                    if !min.cmplt(max).all() {
                        return Err(self.error(
                            hi.span(),
                            SceneErrorKind::ShapeFields(format!(
                                "clip_max {max} must be greater than clip_min {min} in every coordinate"
                            )),
                        ));
                    }
                    *clip = Some([min, max]);
                }
                (Some(v), None) | (None, Some(v)) => {
                    return Err(self.error(
                        v.span(),
                        SceneErrorKind::ShapeFields("a clip box needs both `clip_min` and `clip_max`".into()),
                    ));
                }
                (None, None) => {}
            }
        }
        let material = self.material(&q.color, &q.material, table)?;
        // The general form is written in world coordinates: its own are the world's, moved
        // to `center` and turned to `axis` only when the file says so.
        Ok(Shape { kind, center, axes: basis_about(axis), material })
    }

    fn coefficients(&self, q: &QuadricFile, c: &Spanned<Vec<f64>>) -> Result<ShapeKind, SceneError> {
        let named_keys = [("radii", q.radii.is_some()), ("radius", q.radius.is_some())];
        let named_keys = named_keys
            .into_iter()
            .chain([("top_radius", q.top_radius.is_some()), ("height", q.height.is_some())]);
        if let Some((key, _)) = named_keys.into_iter().find(|(_, given)| *given) {
            return Err(self.error(
                c.span(),
                SceneErrorKind::ShapeFields(format!("`{key}` sizes a named `shape`, not `coefficients`")),
            ));
        }
        let values = c.get_ref();
        let coefficients: [f64; 10] = values.as_slice().try_into().map_err(|_| {
            self.error(
                c.span(),
                SceneErrorKind::ShapeFields(format!(
                    "a quadric has ten coefficients [A, B, C, D, E, F, G, H, I, J] of \
                     A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0; got {}",
                    values.len()
                )),
            )
        })?;
        for &value in &coefficients {
            self.finite(value, c.span(), "quadric coefficient")?;
            self.f32_range(value, c.span(), "quadric coefficient")?;
        }
        if coefficients[..9].iter().all(|&x| x == 0.0) {
            return Err(self.error(
                c.span(),
                SceneErrorKind::ShapeFields("A to I are all zero: the equation describes no surface".into()),
            ));
        }
        Ok(ShapeKind::Quadric { coefficients, clip: None })
    }

    fn named_quadric(
        &self,
        q: &QuadricFile,
        name: &Spanned<QuadricName>,
    ) -> Result<NamedQuadric, SceneError> {
        let named = *name.get_ref();
        let wanted: &[&str] = match named {
            QuadricName::Ellipsoid => &["radii"],
            QuadricName::Cylinder => &["radius", "height"],
            QuadricName::Cone | QuadricName::Paraboloid => &["radius", "height"],
            QuadricName::Hyperboloid => &["radius", "top_radius", "height"],
        };
        let given = [
            ("radii", q.radii.as_ref().map(|v| v.span())),
            ("radius", q.radius.as_ref().map(|v| v.span())),
            ("top_radius", q.top_radius.as_ref().map(|v| v.span())),
            ("height", q.height.as_ref().map(|v| v.span())),
        ];
        let name_text = format!("{named:?}").to_lowercase();
        let article = if name_text.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
        let shape = format!("{article} {name_text}");
        for (key, span) in given {
            if let Some(span) = span
                && !wanted.contains(&key)
            {
                return Err(self.error(
                    span,
                    SceneErrorKind::ShapeFields(format!(
                        "`{key}` does not size {shape}; it takes {}",
                        wanted.join(", ")
                    )),
                ));
            }
        }
        let need =
            |value: &Option<Spanned<f64>>, key: &str| -> Result<f64, SceneError> {
                match value {
                    Some(v) => self.positive(v, "quadric size"),
                    None => Err(self
                        .error(name.span(), SceneErrorKind::ShapeFields(format!("a {shape} needs `{key}`")))),
                }
            };
        Ok(match named {
            QuadricName::Ellipsoid => {
                let Some(radii) = &q.radii else {
                    return Err(self.error(
                        name.span(),
                        SceneErrorKind::ShapeFields("an ellipsoid needs `radii`".into()),
                    ));
                };
                let values = self.point(radii, "ellipsoid radii")?;
                for value in values.to_array() {
                    self.positive(&Spanned::new(radii.span(), value), "ellipsoid radius")?;
                }
                NamedQuadric::Ellipsoid { radii: values.to_array() }
            }
            QuadricName::Cylinder => NamedQuadric::Cylinder {
                radius: need(&q.radius, "radius")?,
                height: q.height.as_ref().map(|h| self.positive(h, "cylinder height")).transpose()?,
            },
            QuadricName::Cone => {
                NamedQuadric::Cone { radius: need(&q.radius, "radius")?, height: need(&q.height, "height")? }
            }
            QuadricName::Paraboloid => NamedQuadric::Paraboloid {
                radius: need(&q.radius, "radius")?,
                height: need(&q.height, "height")?,
            },
            QuadricName::Hyperboloid => {
                let radius = need(&q.radius, "radius")?;
                let top_radius = need(&q.top_radius, "top_radius")?;
                if top_radius <= radius {
                    return Err(self.error(
                        q.top_radius.as_ref().map_or(name.span(), |v| v.span()),
                        SceneErrorKind::ShapeFields(format!(
                            "a hyperboloid's top_radius ({top_radius}) must be larger than its waist's radius ({radius})"
                        )),
                    ));
                }
                NamedQuadric::Hyperboloid { radius, top_radius, height: need(&q.height, "height")? }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAMERA: &str = "[camera]\nfrom = [0.0, 1.0, 5.0]\nto = [0.0, 0.0, 0.0]\n";

    fn load(body: &str) -> Result<Scene, SceneError> {
        Scene::from_toml(&format!("{CAMERA}{body}"), "shapes.toml")
    }

    /// The error's line (1-based, counting the camera's three), column and message.
    fn error(body: &str) -> (usize, usize, String) {
        let e = load(body).expect_err("refused");
        let at = e.location().expect("located").clone();
        (at.line, at.column, e.kind().map(ToString::to_string).unwrap_or_default())
    }

    #[test]
    fn planes_quadrics_and_tori_load_with_their_placement() {
        let scene = load(
            "[[planes]]\npoint = [0.0, -1.0, 0.0]\nnormal = [0.0, 2.0, 0.0]\nsize = [4.0, 2.0]\n\
             [[quadrics]]\nshape = \"cylinder\"\nradius = 0.5\nheight = 2.0\naxis = [1.0, 0.0, 0.0]\n\
             [[quadrics]]\ncoefficients = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -4.0]\n\
             clip_min = [-2.0, 0.0, -2.0]\nclip_max = [2.0, 2.0, 2.0]\n\
             [[tori]]\ncenter = [1.0, 2.0, 3.0]\nmajor = 1.0\nminor = 0.25\ncolor = [1.0, 0.0, 0.0]\n",
        )
        .unwrap();
        assert_eq!(scene.shapes.len(), 4);
        let [plane, cylinder, sphere, torus] = [0, 1, 2, 3].map(|i| scene.shapes[i]);
        assert_eq!(plane.kind, ShapeKind::Plane { bound: PlaneBound::Rectangle { half: [2.0, 1.0] } });
        assert_eq!(
            (plane.center, plane.axes[2]),
            (DVec3::new(0.0, -1.0, 0.0), DVec3::Y),
            "the normal normalised"
        );
        assert_eq!(cylinder.axes[2], DVec3::X);
        let ShapeKind::Quadric { clip: Some([lo, hi]), .. } = cylinder.kind else { panic!("{cylinder:?}") };
        assert_eq!((lo.z, hi.z), (-1.0, 1.0), "the height along the axis");
        assert_eq!(
            sphere.kind,
            ShapeKind::Quadric {
                coefficients: [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -4.0],
                clip: Some([DVec3::new(-2.0, 0.0, -2.0), DVec3::splat(2.0)])
            }
        );
        assert_eq!(sphere.axes, [DVec3::X, DVec3::Y, DVec3::Z], "the general form in world coordinates");
        assert_eq!(torus.kind, ShapeKind::Torus { major: 1.0, minor: 0.25 });
        assert_eq!(
            (torus.center, torus.axes[2]),
            (DVec3::new(1.0, 2.0, 3.0), DVec3::Y),
            "the axis up by default"
        );
        assert_eq!(scene.materials[torus.material as usize].color, DVec3::X);
        assert!(!scene.is_empty());
    }

    #[test]
    fn every_bad_shape_is_refused_at_its_value() {
        let cases: &[(&str, usize, usize, &str)] = &[
            ("[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n", 6, 10, "direction's length"),
            (
                "[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = [1.0, 1.0]\nradius = 2.0\n",
                8,
                10,
                "not both",
            ),
            (
                "[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = [1.0, -1.0]\n",
                7,
                8,
                "plane size must be positive",
            ),
            (
                "[[tori]]\ncenter = [0.0, 0.0, 0.0]\nmajor = 1.0\nminor = 1.5\n",
                7,
                9,
                "less than its major radius",
            ),
            (
                "[[tori]]\ncenter = [0.0, 0.0, 0.0]\nmajor = 0.0\nminor = 0.5\n",
                6,
                9,
                "torus major radius must be positive",
            ),
            ("[[quadrics]]\nradius = 1.0\n", 4, 1, "a quadric needs"),
            ("[[quadrics]]\nshape = \"cone\"\nradius = 1.0\n", 5, 9, "a cone needs `height`"),
            (
                "[[quadrics]]\nshape = \"ellipsoid\"\nradius = 1.0\n",
                6,
                10,
                "`radius` does not size an ellipsoid",
            ),
            ("[[quadrics]]\ncoefficients = [1.0, 2.0]\n", 5, 16, "ten coefficients"),
            (
                "[[quadrics]]\ncoefficients = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n",
                5,
                16,
                "describes no surface",
            ),
            (
                "[[quadrics]]\nshape = \"hyperboloid\"\nradius = 1.0\ntop_radius = 0.5\nheight = 1.0\n",
                7,
                14,
                "larger than its waist",
            ),
            (
                "[[quadrics]]\nshape = \"cylinder\"\nradius = 1.0\nclip_min = [0.0, 0.0, 0.0]\n",
                7,
                12,
                "both `clip_min` and `clip_max`",
            ),
            (
                "[[quadrics]]\nshape = \"cylinder\"\nradius = 1.0\nclip_min = [0.0, 0.0, 0.0]\nclip_max = [1.0, 0.0, 1.0]\n",
                8,
                12,
                "greater than clip_min",
            ),
            ("[[quadrics]]\nshape = \"torus\"\n", 5, 9, "unknown variant"),
        ];
        for &(body, line, column, words) in cases {
            let (l, c, message) = error(body);
            assert!(message.contains(words), "{body}: {message}");
            assert_eq!((l, c), (line, column), "{body}: {message}");
        }
    }
}
