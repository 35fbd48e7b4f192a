//! OBJ models for `[[meshes]] obj = "..."`: read with `tobj` (faces of any arity
//! triangulated as fans, negative indices relative to the end, per-vertex normals where
//! the file has them for every vertex, the `.mtl`'s `Kd` per face), with errors that name
//! the OBJ's own path and line. tobj reports no line numbers, so the reader counts the
//! lines tobj consumes; index errors, which tobj finds only once an object is complete,
//! are located by scanning the face lines for the first index that names no vertex.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use glam::DVec3;

/// The largest OBJ read (1 GiB): room for tens of millions of triangles, small enough
/// that a wrong path cannot exhaust memory.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// Files from this size on show a progress bar on the terminal while they load.
pub const PROGRESS_BAR_BYTES: u64 = 16 << 20;

/// One triangle of a model, in the model's own coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjTriangle {
    /// Corners in the file's winding order.
    pub vertices: [DVec3; 3],
    /// Unit normals at the corners, when the file gives every vertex of the mesh one.
    pub normals: Option<[DVec3; 3]>,
    /// Index into [`ObjModel::diffuse`]: the face's `.mtl` material, if it has a `Kd`.
    pub material: Option<usize>,
}

/// What [`load`] read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjModel {
    /// Every face, triangulated.
    pub triangles: Vec<ObjTriangle>,
    /// The `Kd` of each material of the `.mtl` that has one (indexed by
    /// [`ObjTriangle::material`]).
    pub diffuse: Vec<DVec3>,
    /// Things the user should hear about that do not stop the load (a missing `.mtl`,
    /// normals on only some vertices).
    pub warnings: Vec<String>,
}

/// An OBJ that cannot be used: the OBJ's path and, where there is one, its line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ObjError {
    /// The OBJ file.
    pub path: PathBuf,
    /// The 1-based line in it.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// A `BufRead` that counts the lines and bytes its reader has consumed, and moves a
/// progress bar along.
struct CountingReader<R> {
    inner: BufReader<R>,
    lines: usize,
    bytes: u64,
    last_was_newline: bool,
    progress: Option<indicatif::ProgressBar>,
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count(&buf[..n]);
        Ok(n)
    }
}

impl<R: Read> CountingReader<R> {
    fn count(&mut self, consumed: &[u8]) {
        let (newlines, last) = (consumed.iter().filter(|&&b| b == b'\n').count(), consumed.last().copied());
        self.advance(newlines, last, consumed.len());
    }

    fn advance(&mut self, newlines: usize, last: Option<u8>, bytes: usize) {
        self.lines += newlines;
        if let Some(last) = last {
            self.last_was_newline = last == b'\n';
        }
        let before = self.bytes;
        self.bytes += bytes as u64;
        if let Some(progress) = &self.progress
            && before >> 20 != self.bytes >> 20
        {
            progress.set_position(self.bytes);
        }
    }

    /// The line being read when tobj stopped: the one just consumed.
    fn current_line(&self) -> usize {
        if self.last_was_newline { self.lines } else { self.lines + 1 }
    }
}

impl<R: Read> BufRead for CountingReader<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }

    fn consume(&mut self, amount: usize) {
        // The bytes consumed are the front of the buffer just filled.
        let buffer = self.inner.buffer();
        let consumed = &buffer[..amount.min(buffer.len())];
        let (newlines, last) = (consumed.iter().filter(|&&b| b == b'\n').count(), consumed.last().copied());
        self.advance(newlines, last, amount);
        self.inner.consume(amount);
    }
}

/// Reads the OBJ at `path` (and the `.mtl` files it names, relative to it).
pub fn load(path: &Path) -> Result<ObjModel, ObjError> {
    let error = |line: Option<usize>, message: String| ObjError { path: path.to_path_buf(), line, message };
    let metadata = std::fs::metadata(path).map_err(|e| error(None, format!("cannot read model: {e}")))?;
    if !metadata.is_file() {
        return Err(error(None, "cannot read model: not a regular file".into()));
    }
    if metadata.len() > MAX_OBJ_BYTES {
        return Err(error(
            None,
            format!("the model is {} bytes, more than the {MAX_OBJ_BYTES} bytes read", metadata.len()),
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| error(None, format!("cannot read model: {e}")))?;
    let progress = progress_bar(path, metadata.len());
    let mut reader =
        CountingReader { inner: BufReader::new(file), lines: 0, bytes: 0, last_was_newline: true, progress };
    let directory = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let loaded = tobj::load_obj_buf(&mut reader, &options, |mtl| tobj::load_mtl(directory.join(mtl)));
    if let Some(progress) = &reader.progress {
        progress.finish_and_clear();
    }
    let (models, materials) = match loaded {
        Ok(loaded) => loaded,
        Err(e) => {
            let out_of_bounds = matches!(
                e,
                tobj::LoadError::FaceVertexOutOfBounds
                    | tobj::LoadError::FaceNormalOutOfBounds
                    | tobj::LoadError::FaceTexCoordOutOfBounds
                    | tobj::LoadError::FaceColorOutOfBounds
            );
            // Index errors surface when tobj finishes an object, lines after the face:
            // find the face. Others stop tobj on the line it is reading.
            let line = if out_of_bounds { first_bad_index(path) } else { Some(reader.current_line()) };
            return Err(error(line, describe(&e)));
        }
    };
    let mut model = ObjModel::default();
    let mut material_slot = Vec::new();
    match materials {
        Ok(materials) => {
            for m in &materials {
                material_slot.push(m.diffuse.map(|kd| {
                    model.diffuse.push(DVec3::from_array(kd));
                    model.diffuse.len() - 1
                }));
            }
        }
        Err(e) => {
            if models.iter().any(|m| m.mesh.material_id.is_some())
                || !matches!(e, tobj::LoadError::GenericFailure)
            {
                model.warnings.push(format!(
                    "{}: its material library cannot be read ({}); faces take the scene's colour",
                    path.display(),
                    describe(&e)
                ));
            }
        }
    }
    for m in &models {
        let mesh = &m.mesh;
        let position = |i: u32| {
            let i = i as usize * 3;
            DVec3::new(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2])
        };
        let has_normals = !mesh.normals.is_empty() && mesh.normals.len() == mesh.positions.len();
        if !mesh.normals.is_empty() && !has_normals {
            model.warnings.push(format!(
                "{}: object `{}` gives normals for some vertices only; it is shaded flat",
                path.display(),
                m.name
            ));
        }
        let normal = |i: u32| {
            let i = i as usize * 3;
            DVec3::new(mesh.normals[i], mesh.normals[i + 1], mesh.normals[i + 2]).normalize_or_zero()
        };
        let material = mesh.material_id.and_then(|id| material_slot.get(id).copied().flatten());
        for corners in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [corners[0], corners[1], corners[2]];
            let normals = has_normals.then(|| [normal(a), normal(b), normal(c)]);
            // A zero normal (`vn 0 0 0`) says nothing: shade that face flat.
            let normals = normals.filter(|ns| ns.iter().all(|n| *n != DVec3::ZERO));
            model.triangles.push(ObjTriangle {
                vertices: [position(a), position(b), position(c)],
                normals,
                material,
            });
        }
    }
    Ok(model)
}

/// The progress bar of reading a model of `bytes`, if it is large enough to have one:
/// drawn on stderr when it is a terminal, hidden otherwise (indicatif's default).
fn progress_bar(path: &Path, bytes: u64) -> Option<indicatif::ProgressBar> {
    if bytes < PROGRESS_BAR_BYTES {
        return None;
    }
    let bar = indicatif::ProgressBar::new(bytes).with_message(path.display().to_string());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {wide_bar} {bytes}/{total_bytes} {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(bar)
}

fn describe(e: &tobj::LoadError) -> String {
    match e {
        tobj::LoadError::FaceParseError => "face parse error: each corner is v, v/vt, v//vn or v/vt/vn, \
                                            with 1-based or negative indices"
            .into(),
        other => other.to_string(),
    }
}

/// The 1-based line of the first face whose vertex, texture or normal index names no
/// element, as tobj resolves them: a positive index counts from 1 among all the file's
/// elements (tobj checks it once the object is complete), a negative one back from the
/// last element before the face; 0 is never valid.
fn first_bad_index(path: &Path) -> Option<usize> {
    let kind = |word: Option<&str>| match word {
        Some("v") => Some(0),
        Some("vt") => Some(1),
        Some("vn") => Some(2),
        _ => None,
    };
    let text = std::fs::read_to_string(path).ok()?;
    let mut totals = [0i64; 3];
    for line in text.lines() {
        if let Some(k) = kind(line.split_whitespace().next()) {
            totals[k] += 1;
        }
    }
    let mut so_far = [0i64; 3];
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let first = words.next();
        if let Some(k) = kind(first) {
            so_far[k] += 1;
        }
        if first != Some("f") {
            continue;
        }
        for corner in words {
            for (k, index) in corner.split('/').enumerate().take(3) {
                let Ok(i) = index.parse::<i64>() else { continue };
                let valid = if i > 0 { i <= totals[k] } else { i < 0 && -i <= so_far[k] };
                if !valid {
                    return Some(n + 1);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// A model past the size read is refused before a byte of it is read (a sparse file:
    /// no disk is used).
    #[test]
    fn a_model_larger_than_the_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("huge.obj");
        std::fs::File::create(&path).unwrap().set_len(MAX_OBJ_BYTES + 1).unwrap();
        let error = load(&path).unwrap_err();
        assert_eq!(error.line, None);
        assert!(error.message.contains("more than the 1073741824 bytes read"), "{}", error.message);
    }

    #[test]
    fn only_large_models_have_a_progress_bar() {
        let path = Path::new("big.obj");
        assert!(progress_bar(path, PROGRESS_BAR_BYTES - 1).is_none());
        let bar = progress_bar(path, PROGRESS_BAR_BYTES).expect("a model of the threshold's size has a bar");
        assert_eq!(bar.length(), Some(PROGRESS_BAR_BYTES));
    }

    #[test]
    fn the_reader_counts_lines_and_bytes_and_moves_the_bar_once_a_mebibyte() {
        let text = "v 0 0 0\nv 1 0 0\nf 1 2";
        let bar = indicatif::ProgressBar::hidden();
        let mut reader = CountingReader {
            inner: BufReader::new(text.as_bytes()),
            lines: 0,
            bytes: 0,
            last_was_newline: true,
            progress: Some(bar.clone()),
        };
        let mut read = String::new();
        reader.read_to_string(&mut read).unwrap();
        assert_eq!(read, text, "Read passes the bytes through");
        assert_eq!((reader.lines, reader.bytes), (2, text.len() as u64));
        assert_eq!(reader.current_line(), 3, "the last line has no newline: it is the one being read");
        assert_eq!(bar.position(), 0, "less than a mebibyte read: the bar has not moved");
        // The bar moves when the count crosses a mebibyte, to the count, and not between.
        reader.advance(0, None, (1 << 20) - 1);
        assert_eq!(bar.position(), reader.bytes);
        let at_the_crossing = reader.bytes;
        reader.advance(0, None, 1000);
        assert_eq!(bar.position(), at_the_crossing);
    }

    #[test]
    fn quads_and_ngons_are_triangulated_and_negative_indices_count_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(
            dir.path(),
            "m.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nv 2 0 0\nv 3 0 0\nv 3 1 0\nv 2.5 2 0\nv 2 1 0\nf -5 -4 -3 -2 -1\n",
        );
        let model = load(&path).unwrap();
        assert_eq!(model.triangles.len(), 2 + 3, "a quad is 2 triangles, a pentagon 3");
        assert!(model.triangles.iter().all(|t| t.normals.is_none() && t.material.is_none()));
        assert_eq!(model.triangles[2].vertices[0], DVec3::new(2.0, 0.0, 0.0), "-5 is the fifth from the end");
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    }

    #[test]
    fn normals_and_mtl_colours_are_read() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), "m.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
        let path = write(
            dir.path(),
            "m.obj",
            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nusemtl red\nf 1//1 2//1 3//1\n",
        );
        let model = load(&path).unwrap();
        assert_eq!(model.triangles.len(), 1);
        assert_eq!(model.triangles[0].normals, Some([DVec3::Z; 3]), "normalised");
        assert_eq!(model.diffuse, vec![DVec3::new(0.8, 0.1, 0.1)]);
        assert_eq!(model.triangles[0].material, Some(0));
    }

    /// Each corner takes its own normal (normalised).
    #[test]
    fn each_vertex_has_its_own_normal() {
        let dir = tempfile::tempdir().unwrap();
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 3 0 0\nvn 0 3 0\nvn 0 0 3\nvn 0 -1 0\n\
                    f 1//1 2//2 3//3\nf 2//2 4//4 3//3\n";
        let model = load(&write(dir.path(), "n.obj", text)).unwrap();
        assert_eq!(model.triangles[0].normals, Some([DVec3::X, DVec3::Y, DVec3::Z]));
        assert_eq!(model.triangles[1].normals, Some([DVec3::Y, -DVec3::Y, DVec3::Z]));
    }

    #[test]
    fn a_missing_mtl_is_a_warning_not_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path =
            write(dir.path(), "m.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
        let model = load(&path).unwrap();
        assert_eq!(model.triangles.len(), 1);
        assert_eq!(model.triangles[0].material, None);
        assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
        assert!(model.warnings[0].contains("material library"), "{:?}", model.warnings);
    }

    #[test]
    fn errors_name_the_obj_line() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            ("v 0 0 0\nv 1 0 0\nv 0 1 x\nf 1 2 3\n", 3, "position"),
            // The last line, without a newline after it.
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a", 4, "face"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 a\n", 5, "face"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 5\nv 5 5 5\n", 5, "out of bounds"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 -4 3\n", 4, "out of bounds"),
            // A bad face after a good one with negative indices (counted back from it).
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nf 1 2 5\n", 5, "out of bounds"),
            // A normal index past the normals, after a good face.
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 2//2 3//1\n", 6, "out of bounds"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2", 4, "out of bounds"),
            // A texture index past the texture coordinates, after a good face with them.
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1/1 2/2 3/1\n", 6, "out of bounds"),
        ];
        for (text, line, words) in cases {
            let path = write(dir.path(), "bad.obj", text);
            let e = load(&path).unwrap_err();
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(e.message.contains(words), "{text:?}: {e}");
            assert!(e.to_string().starts_with(&format!("{}:{line}: ", path.display())), "{e}");
        }
        let e = load(&dir.path().join("none.obj")).unwrap_err();
        assert_eq!(e.line, None);
        assert!(e.message.contains("cannot read model"), "{e}");
        let e = load(dir.path()).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e}");
    }

    #[test]
    fn normals_on_some_vertices_only_are_a_warning_and_shade_flat() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(
            dir.path(),
            "m.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\n",
        );
        let model = load(&path).unwrap();
        assert_eq!(model.triangles.len(), 2);
        assert!(model.triangles.iter().all(|t| t.normals.is_none()), "{:?}", model.triangles);
        assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
        assert!(model.warnings[0].contains("normals for some vertices only"), "{:?}", model.warnings);
    }
}
