//! Writing the viewer's camera into a scene file's text: the view (`[camera]`, `[film]`)
//! and the path (`[[camera.keys]]`), keeping everything else in the file as it is.

use glam::DVec3;

use super::{SceneError, SceneErrorKind};
use crate::camera::Camera;
use crate::camera::keys::CameraKey;
use crate::location::Location;

/// `source` parsed for editing, or its error located in `file`.
fn parse(source: &str, file: &str) -> Result<toml_edit::DocumentMut, SceneError> {
    source.parse().map_err(|error: toml_edit::TomlError| SceneError::Invalid {
        location: Box::new(Location::from_span(file, source, error.span().unwrap_or(0..0))),
        kind: SceneErrorKind::Parse(error.message().trim_end().to_string()),
    })
}

/// Seven significant digits (f32's precision, which the GPU renders with) keep the file
/// readable after an orbit has made every coordinate irrational.
fn round(x: f64) -> f64 {
    format!("{x:.6e}").parse::<f64>().unwrap_or(x)
}

fn vec3(v: DVec3) -> toml_edit::Value {
    toml_edit::Value::Array(v.to_array().into_iter().map(round).collect())
}

/// Writes `camera` (`from`, `to`, `up`, the lens and the film) into the scene file text `source`,
/// keeping everything else in it (other keys, comments, layout) as it is. `file` names
/// the source in errors. Fails, writing nothing, when `source` is not valid TOML: the
/// user may be in the middle of editing it.
pub fn write_view(source: &str, file: &str, camera: &Camera) -> Result<String, SceneError> {
    let mut doc = parse(source, file)?;
    let film = camera.film;
    for (table, entries) in [
        ("camera", vec![("from", vec3(camera.from)), ("to", vec3(camera.to)), ("up", vec3(camera.up))]),
        (
            "film",
            vec![
                ("width", round(film.width).into()),
                ("height", round(film.height).into()),
                ("distance", round(film.distance).into()),
            ],
        ),
    ] {
        let item = doc.entry(table).or_insert_with(toml_edit::table);
        let Some(table_like) = item.as_table_like_mut() else {
            return Err(SceneError::Invalid {
                location: Box::new(Location::from_span(file, source, 0..0)),
                kind: SceneErrorKind::Parse(format!("`{table}` is not a table")),
            });
        };
        for (key, value) in entries {
            set_keeping_decor(table_like, key, value);
        }
        if table == "camera" {
            // The lens keys only where they say something: an aperture once there is one
            // (or the file has the key, which must then follow the view), a focus while it
            // is set; a `None` focus follows `to`, so a stale `focus` key is removed.
            let lens = camera.lens;
            if !lens.is_pinhole() || table_like.contains_key("aperture") {
                set_keeping_decor(table_like, "aperture", round(lens.aperture).into());
            }
            match lens.focus {
                Some(focus) => set_keeping_decor(table_like, "focus", round(focus).into()),
                None => {
                    table_like.remove("focus");
                }
            }
        }
    }
    Ok(doc.to_string())
}

/// Replaces `table[key]` with `value`, keeping the old value's surrounding whitespace
/// and trailing comment.
pub(super) fn set_keeping_decor(
    table: &mut dyn toml_edit::TableLike,
    key: &str,
    mut value: toml_edit::Value,
) {
    match table.get_mut(key).and_then(toml_edit::Item::as_value_mut) {
        Some(old) => {
            *value.decor_mut() = old.decor().clone();
            *old = value;
        }
        None => {
            table.insert(key, toml_edit::Item::Value(value));
        }
    }
}

/// Writes `keys` as the file's `[[camera.keys]]` (none: the path is removed), each with
/// its time, `from`, `to`, `up`, film distance and, where it has them, aperture and
/// focus; the rest of `source` is kept. Fails, writing nothing, on invalid TOML or a
/// `camera` that is not a table.
pub fn write_keys(source: &str, file: &str, keys: &[CameraKey]) -> Result<String, SceneError> {
    let mut doc = parse(source, file)?;
    let not_a_table = || SceneError::Invalid {
        location: Box::new(Location::from_span(file, source, 0..0)),
        kind: SceneErrorKind::Parse("`camera` is not a table".into()),
    };
    let camera =
        doc.entry("camera").or_insert_with(toml_edit::table).as_table_mut().ok_or_else(not_a_table)?;
    if keys.is_empty() {
        camera.remove("keys");
        return Ok(doc.to_string());
    }
    let mut path = toml_edit::ArrayOfTables::new();
    for key in keys {
        let mut table = toml_edit::Table::new();
        let c = key.camera;
        table.insert("time", toml_edit::value(round(key.time)));
        for (name, v) in [("from", c.from), ("to", c.to), ("up", c.up)] {
            table.insert(name, toml_edit::Item::Value(vec3(v)));
        }
        table.insert("distance", toml_edit::value(round(c.film.distance)));
        if !c.lens.is_pinhole() {
            table.insert("aperture", toml_edit::value(round(c.lens.aperture)));
        }
        if let Some(focus) = c.lens.focus {
            table.insert("focus", toml_edit::value(round(focus)));
        }
        path.push(table);
    }
    camera.insert("keys", toml_edit::Item::ArrayOfTables(path));
    Ok(doc.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DEFAULT_SCENE_SOURCE, Scene};

    /// Keys written into a file read back as the same path (to seven digits), a comment
    /// elsewhere survives, and writing none removes the path.
    #[test]
    fn keys_written_read_back_as_the_path() {
        let source = format!("# mine\n{DEFAULT_SCENE_SOURCE}");
        let scene = Scene::from_toml(&source, "d.toml").unwrap();
        let mut turned = scene.camera;
        turned.from = DVec3::new(1.0 / 3.0, 2.0, 7.0);
        turned.lens.aperture = 0.1;
        turned.lens.focus = Some(4.0);
        let keys = [CameraKey { time: 0.0, camera: scene.camera }, CameraKey { time: 2.5, camera: turned }];
        let written = write_keys(&source, "d.toml", &keys).unwrap();
        assert!(written.starts_with("# mine\n"), "{written}");
        let back = Scene::from_toml(&written, "d.toml").unwrap();
        assert_eq!(back.camera_keys.len(), 2);
        assert_eq!(back.camera_keys[1].time, 2.5);
        assert!((back.camera_keys[1].camera.from - turned.from).length() < 1e-6);
        assert_eq!(back.camera_keys[1].camera.lens.focus, Some(4.0));
        assert_eq!(back.camera_keys[0].camera.from, scene.camera.from);
        let cleared = write_keys(&written, "d.toml", &[]).unwrap();
        assert!(Scene::from_toml(&cleared, "d.toml").unwrap().camera_keys.is_empty());
        assert!(write_keys("camera = 3", "x.toml", &keys).is_err());
    }
}
