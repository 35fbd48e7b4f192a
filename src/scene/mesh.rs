//! `[[meshes]]`: triangles given inline (`vertices`, `indices`, `normals`) or read from
//! an OBJ model (`obj`, see `obj.rs`), placed by `scale`, `rotate` and `translate`, and
//! validated into the scene's triangles with every error located at its value.

use glam::{DMat3, DVec3};
use toml::Spanned;

use super::file::{MaterialTable, MeshFile, ScaleFile, Validator};
use super::*;

/// Where a mesh goes: `p -> linear p + translate`, normals by the inverse transpose.
struct Placement {
    linear: DMat3,
    normals: DMat3,
    translate: DVec3,
}

impl Placement {
    fn point(&self, p: DVec3) -> DVec3 {
        self.linear * p + self.translate
    }

    fn normal(&self, n: DVec3) -> DVec3 {
        (self.normals * n).normalize_or_zero()
    }
}

impl Validator<'_> {
    /// Appends the mesh's triangles.
    pub(super) fn mesh(
        &mut self,
        mesh: &Spanned<MeshFile>,
        table: &mut MaterialTable,
        triangles: &mut Vec<Triangle>,
    ) -> Result<(), SceneError> {
        let m = mesh.get_ref();
        let placement = self.placement(m)?;
        let inline = !m.vertices.is_empty() || !m.indices.is_empty() || m.normals.is_some();
        match &m.obj {
            Some(obj) if inline => Err(self.error(
                obj.span(),
                SceneErrorKind::MeshSource("give either `obj` or inline `vertices` and `indices`, not both"),
            )),
            Some(obj) => self.obj_mesh(m, obj, &placement, table, triangles),
            None if m.vertices.is_empty() || m.indices.is_empty() => Err(self.error(
                mesh.span(),
                SceneErrorKind::MeshSource("a mesh needs `obj = \"model.obj\"`, or `vertices` and `indices`"),
            )),
            None => self.inline_mesh(m, &placement, table, triangles),
        }
    }

    fn placement(&self, m: &MeshFile) -> Result<Placement, SceneError> {
        let scale = match &m.scale {
            None => DVec3::ONE,
            Some(s) => {
                let axes = match s.get_ref() {
                    ScaleFile::Uniform(k) => DVec3::splat(*k),
                    ScaleFile::Axes(a) => DVec3::from_array(*a),
                };
                for value in axes.to_array() {
                    self.finite(value, s.span(), "mesh scale")?;
                    if value == 0.0 {
                        return Err(self.error(
                            s.span(),
                            SceneErrorKind::NotPositive { what: "mesh scale (its size)", value },
                        ));
                    }
                }
                axes
            }
        };
        let degrees = match &m.rotate {
            Some(r) => self.point(r, "mesh rotate")?,
            None => DVec3::ZERO,
        };
        let translate = match &m.translate {
            Some(t) => self.point(t, "mesh translate")?,
            None => DVec3::ZERO,
        };
        let r = degrees * (std::f64::consts::PI / 180.0);
        let rotation =
            DMat3::from_rotation_z(r.z) * DMat3::from_rotation_y(r.y) * DMat3::from_rotation_x(r.x);
        let linear = rotation * DMat3::from_diagonal(scale);
        Ok(Placement { linear, normals: linear.inverse().transpose(), translate })
    }

    fn inline_mesh(
        &mut self,
        m: &MeshFile,
        placement: &Placement,
        table: &mut MaterialTable,
        triangles: &mut Vec<Triangle>,
    ) -> Result<(), SceneError> {
        let vertices = m
            .vertices
            .iter()
            .map(|v| Ok(placement.point(self.point(v, "mesh vertex")?)))
            .collect::<Result<Vec<_>, SceneError>>()?;
        let normals = match &m.normals {
            Some(ns) => {
                if ns.get_ref().len() != vertices.len() {
                    return Err(self.error(
                        ns.span(),
                        SceneErrorKind::NormalCountMismatch {
                            vertex_count: vertices.len(),
                            normal_count: ns.get_ref().len(),
                        },
                    ));
                }
                Some(ns.get_ref().iter().map(|n| Ok(placement.normal(self.normal(n)?))).collect::<Result<
                    Vec<_>,
                    SceneError,
                >>(
                )?)
            }
            None => None,
        };
        let material = self.material(&m.color, &m.material, table)?;
        for corner_indices in &m.indices {
            let mut corners = [0usize; 3];
            for (slot, index) in corners.iter_mut().zip(corner_indices) {
                let i = *index.get_ref();
                if i < 0 || i as u64 >= vertices.len() as u64 {
                    return Err(self.error(
                        index.span(),
                        SceneErrorKind::IndexOutOfRange { index: i, vertex_count: vertices.len() },
                    ));
                }
                *slot = i as usize;
            }
            triangles.push(Triangle {
                vertices: corners.map(|i| vertices[i]),
                normals: normals.as_ref().map(|ns| corners.map(|i| ns[i])),
                material,
            });
        }
        Ok(())
    }

    fn obj_mesh(
        &mut self,
        m: &MeshFile,
        obj: &Spanned<String>,
        placement: &Placement,
        table: &mut MaterialTable,
        triangles: &mut Vec<Triangle>,
    ) -> Result<(), SceneError> {
        let path = self.directory.join(obj.get_ref());
        self.models.push(path.clone());
        let model = obj::load(&path).map_err(|e| self.error(obj.span(), SceneErrorKind::Obj(e)))?;
        for warning in &model.warnings {
            log::warn!("{warning}");
        }
        // The scene's `color` or `material` wins; else each face's `Kd`; else grey.
        let chosen = (m.color.is_some() || m.material.is_some())
            .then(|| self.material(&m.color, &m.material, table))
            .transpose()?;
        let mut kd_materials: Vec<Option<u32>> = vec![None; model.diffuse.len()];
        let span = obj.span();
        for t in &model.triangles {
            let material = match (chosen, t.material) {
                (Some(chosen), _) => chosen,
                (None, Some(k)) => match kd_materials[k] {
                    Some(index) => index,
                    None => {
                        let color = model.diffuse[k];
                        if color.cmplt(DVec3::ZERO).any() || !color.is_finite() {
                            return Err(self.error(
                                span.clone(),
                                SceneErrorKind::NegativeColor {
                                    what: "model Kd colour",
                                    value: color.min_element(),
                                },
                            ));
                        }
                        table.materials.push(Material::diffuse(color));
                        let index = table.materials.len() as u32 - 1;
                        kd_materials[k] = Some(index);
                        index
                    }
                },
                (None, None) => self.material(&None, &None, table)?,
            };
            let vertices = t.vertices.map(|p| placement.point(p));
            for p in vertices {
                for x in p.to_array() {
                    self.finite(x, span.clone(), "model vertex")?;
                    self.f32_range(x, span.clone(), "model vertex")?;
                }
            }
            let normals = t.normals.map(|ns| ns.map(|n| placement.normal(n)));
            triangles.push(Triangle { vertices, normals, material });
        }
        Ok(())
    }
}
