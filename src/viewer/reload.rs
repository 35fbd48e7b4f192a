//! Hot reload: watching the shader's files and the scene file, and rebuilding what
//! changed. A rebuild is validated and built before it replaces anything; on error the
//! last good shader or scene keeps drawing and the error is shown.
//!
//! The watcher watches the files' directories, not the files, so every way editors
//! save (in place, truncate-and-write, rename over, delete and recreate) is seen. A file
//! that vanishes for a moment during a save is looked for again before that is an error.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use raysandbox::accuracy::Knobs;
use raysandbox::dialect::Dialect;
use raysandbox::gpu::Gpu;
use raysandbox::params::ParamValues;
use raysandbox::renderer::{RenderError, Renderer};
use raysandbox::scene::Scene;
use raysandbox::shader::{ComposedShader, Disk, ShaderError};

use super::UserEvent;
use super::events::{Event, EventLog};
use super::scene_load::{Loaded, SceneLoader};

/// How long a file may stay missing during a save before that is an error.
const MISSING_FILE_GRACE: Duration = Duration::from_millis(500);

/// How soon a missing file is looked for again.
const MISSING_FILE_RETRY: Duration = Duration::from_millis(50);

/// Debounce window of the file watcher: editors write a file in several steps.
pub const WATCH_DEBOUNCE: Duration = Duration::from_millis(30);

/// Where the shader comes from.
#[derive(Clone, Debug)]
pub enum ShaderOrigin {
    /// The copy compiled into the binary.
    Embedded,
    /// A file on disk (the built-in shader in the source tree, or the user's), in the
    /// dialect `--dialect` gave (else detected at each compose).
    File(PathBuf, Option<Dialect>),
}

impl ShaderOrigin {
    /// The user's shader, or the built-in one from the source tree when it is there (so
    /// that editing `shaders/raytrace.wgsl` reloads), else the embedded copy.
    pub fn for_path(path: Option<&Path>, dialect: Option<Dialect>) -> ShaderOrigin {
        match path {
            Some(path) => ShaderOrigin::File(path.to_path_buf(), dialect),
            None => {
                let in_tree = Path::new(raysandbox::shader::SHADER_DIR).join("raytrace.wgsl");
                if in_tree.exists() { ShaderOrigin::File(in_tree, None) } else { ShaderOrigin::Embedded }
            }
        }
    }

    pub fn compose(&self) -> Result<ComposedShader, ShaderError> {
        self.compose_with(None)
    }

    /// [`ShaderOrigin::compose`] with `text` in place of the main file's contents (the
    /// editor's unsaved text); includes are read from disk as always.
    pub fn compose_with(&self, text: Option<&str>) -> Result<ComposedShader, ShaderError> {
        match (self, text) {
            (ShaderOrigin::Embedded, _) => Ok(ComposedShader::builtin()),
            (ShaderOrigin::File(path, dialect), None) => ComposedShader::compose_as(path, &Disk, *dialect),
            (ShaderOrigin::File(path, dialect), Some(text)) => {
                ComposedShader::compose_as(path, &MainText { main: path, text }, *dialect)
            }
        }
    }
}

/// The files of a shader whose main file is being edited: `text` for it, the disk for
/// the others.
pub struct MainText<'a> {
    pub main: &'a Path,
    pub text: &'a str,
}

impl raysandbox::shader::SourceFiles for MainText<'_> {
    fn read(&self, path: &Path) -> std::io::Result<String> {
        if path == self.main { Ok(self.text.to_string()) } else { Disk.read(path) }
    }
}

/// Where the scene came from, which decides what reloads and where "save view" writes.
#[derive(Clone, Debug)]
pub enum SceneSource {
    Builtin,
    File(PathBuf),
}

/// Which of the viewer's inputs a batch of file events touched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Touched {
    pub shader: bool,
    pub scene: bool,
    /// A file of the multipass shader (src/viewer/multipass.rs).
    pub graph: bool,
}

/// Hot-reload state.
pub struct Reload {
    watcher: Option<Watcher>,
    pub origin: ShaderOrigin,
    pub shader_error: Option<String>,
    /// Where the shader error is, when it has a place.
    pub shader_error_at: Option<raysandbox::location::Location>,
    pub scene_error: Option<String>,
    /// When a vanished shader file is looked for again.
    pub retry_at: Option<Instant>,
    /// Since when the shader file has been missing.
    missing_since: Option<Instant>,
    /// When the last relevant file event arrived.
    changed_at: Option<Instant>,
    /// The shader's files as last composed (also when it then failed to validate, so
    /// that fixing an included file is seen).
    files: Vec<PathBuf>,
    /// The files the scene file read (its OBJ models and implicit functions'
    /// files, [`Scene::read_files`]): a change to one reloads the scene.
    models: Vec<PathBuf>,
    /// The files of the multipass shader, when one runs.
    pub graph_files: Vec<PathBuf>,
    /// Loads scene files off the event loop's thread.
    pub loader: SceneLoader,
}

impl Reload {
    /// Reload state for `origin`, watching with events sent through `proxy` (hot reload
    /// is off, with a warning, where the platform has no watcher).
    pub fn new(origin: ShaderOrigin, proxy: winit::event_loop::EventLoopProxy<UserEvent>) -> Reload {
        let loader = SceneLoader::new(proxy.clone());
        let watcher = Watcher::new(proxy).inspect_err(|error| log::warn!("hot reload is off: {error}")).ok();
        Reload {
            watcher,
            origin,
            shader_error: None,
            shader_error_at: None,
            scene_error: None,
            retry_at: None,
            missing_since: None,
            changed_at: None,
            files: Vec::new(),
            models: Vec::new(),
            graph_files: Vec::new(),
            loader,
        }
    }

    /// The renderer to start with: the origin's shader, or the built-in ray tracer
    /// under the error when that shader does not build.
    pub fn first_renderer(
        &mut self,
        gpu: &Gpu,
        format: wgpu::TextureFormat,
        scene: &Scene,
        events: &mut EventLog,
    ) -> Result<Renderer, RenderError> {
        let output = raysandbox::renderer::Output::Shaded;
        let built = self.origin.compose().map_err(RenderError::from).and_then(|shader| {
            self.files = shader.files.clone();
            Renderer::with_shader(&gpu.device, format, scene, output, shader)
        });
        match built {
            Ok(renderer) => Ok(renderer),
            Err(error) => {
                self.shader_failed(&error, events);
                Renderer::new(&gpu.device, format, scene, output)
            }
        }
    }

    /// Points the watcher at the shader's files and the scene file.
    pub fn watch(&mut self, scene: &SceneSource) {
        let mut files = match &self.origin {
            ShaderOrigin::File(main, _) => {
                let mut files = self.files.clone();
                if !files.contains(main) {
                    files.push(main.clone());
                }
                files
            }
            ShaderOrigin::Embedded => Vec::new(),
        };
        if let SceneSource::File(path) = scene {
            files.push(path.clone());
            files.extend(self.models.iter().cloned());
        }
        files.extend(self.graph_files.iter().cloned());
        if let Some(watcher) = &mut self.watcher {
            watcher.watch(&files);
        }
    }

    /// Sorts the watcher's changed paths into shader and scene.
    pub fn touched(&mut self, paths: &[PathBuf], scene: &SceneSource) -> Touched {
        let Some(watcher) = &self.watcher else {
            return Touched::default();
        };
        let scene_keys: Vec<PathBuf> = match scene {
            SceneSource::File(path) => {
                std::iter::once(path).chain(&self.models).filter_map(|p| watch_key(p)).collect()
            }
            SceneSource::Builtin => Vec::new(),
        };
        let graph_keys: Vec<PathBuf> = self.graph_files.iter().filter_map(|p| watch_key(p)).collect();
        let mut touched = Touched::default();
        for key in paths.iter().filter(|p| watcher.is_watched(p)).map(|p| watch_key(p)) {
            if key.as_ref().is_some_and(|k| graph_keys.contains(k)) {
                touched.graph = true;
            } else if key.as_ref().is_some_and(|k| scene_keys.contains(k)) {
                touched.scene = true;
            } else {
                touched.shader = true;
            }
        }
        if touched != Touched::default() {
            self.changed_at = Some(Instant::now());
        }
        touched
    }

    /// Recomposes the shader from disk and swaps it in if it changed and builds; else
    /// the running pipeline stays and the error is shown. Parameters whose name and
    /// type are unchanged keep their values. True when a new shader is drawing.
    pub fn reload_shader(
        &mut self,
        gpu: &Gpu,
        renderer: &mut Renderer,
        params: &mut Option<ParamValues>,
        scene: &SceneSource,
        events: &mut EventLog,
        text: Option<&str>,
    ) -> bool {
        self.retry_at = None;
        let composed = match self.origin.compose_with(text) {
            Ok(composed) => composed,
            // Editors that delete and recreate, or rename over, leave a moment without
            // the file: look again shortly, and only complain if it stays gone.
            Err(error) if error.is_missing_file() => {
                let since = *self.missing_since.get_or_insert_with(Instant::now);
                if since.elapsed() < MISSING_FILE_GRACE {
                    self.retry_at = Some(Instant::now() + MISSING_FILE_RETRY);
                } else {
                    self.shader_failed(&error.into(), events);
                }
                return false;
            }
            Err(error) => {
                self.missing_since = None;
                self.shader_failed(&error.into(), events);
                return false;
            }
        };
        self.missing_since = None;
        if composed.files != self.files {
            self.files = composed.files.clone();
            self.watch(scene);
        }
        if composed.content_hash() == renderer.base_shader().content_hash() {
            // The text that is drawing (a save without changes, or an error undone).
            self.shader_error = None;
            self.shader_error_at = None;
            log::debug!("shader unchanged: no rebuild");
            return false;
        }
        let old_params = renderer.params_layout().cloned().zip(params.clone());
        let file = composed.files.first().map(|f| f.display().to_string()).unwrap_or_default();
        let started = Instant::now();
        if let Err(error) = renderer.set_shader(&gpu.device, composed) {
            self.shader_failed(&error, events);
            return false;
        }
        let done = Instant::now();
        self.shader_error = None;
        self.shader_error_at = None;
        *params = renderer
            .params_layout()
            .map(|layout| layout.carry_over(old_params.as_ref().map(|(l, v)| (l, v))));
        if let (Some(layout), Some(values)) = (renderer.params_layout(), params.as_ref()) {
            renderer.set_params(&gpu.queue, &layout.bytes(values));
        }
        events.emit(Event::Reloaded {
            what: "shader",
            file,
            build_ms: ms(done - started),
            since_change_ms: ms(done - self.changed_at.unwrap_or(started)),
            tree: None,
        });
        true
    }

    fn shader_failed(&mut self, error: &RenderError, events: &mut EventLog) {
        let location = match error {
            RenderError::Shader(error) => error.location(),
            _ => None,
        };
        let message = error.to_string();
        events.emit(Event::reload_failed("shader", location, message.clone()));
        self.shader_error = Some(message);
        self.shader_error_at = location.cloned();
    }

    /// Starts reloading the scene file with `knobs` (the user's) over its `[render]`
    /// table, on the loader thread; [`Reload::finish_scene`] takes the result.
    /// `current` is the scene drawing: when the file's geometry is the same, its tree
    /// is kept and the loader builds none.
    pub fn start_scene(&mut self, source: &SceneSource, knobs: &Knobs, progressive: bool, current: &Scene) {
        if let SceneSource::File(path) = source {
            self.loader.start(path.clone(), *knobs, progressive, super::scene_load::geometry_key(current));
        }
    }

    /// Puts a loaded scene into `renderer` (with the tree the loader built). On error
    /// the previous scene keeps drawing and `None` is returned; so it is when the file
    /// says what `current` (the scene drawing) does already, a save that changes
    /// nothing rebuilds nothing, and when a newer load has started since.
    pub fn finish_scene(
        &mut self,
        gpu: &Gpu,
        renderer: &mut Renderer,
        source: &SceneSource,
        loaded: Loaded,
        current: &Scene,
        events: &mut EventLog,
    ) -> Option<(Scene, raysandbox::auto::GeometryFacts)> {
        if !self.loader.accept(&loaded) {
            log::debug!("an older scene load finished after a newer one started: dropped");
            return None;
        }
        let Loaded { started, path, result, .. } = loaded;
        let mut unchanged = false;
        let mut tree = "kept";
        let loaded = result.and_then(|(scene, bvh, geometry)| {
            unchanged = scene == *current;
            if !unchanged {
                // Built: on the loader thread, or by the renderer for geometry it had not.
                let before = renderer.bvh().clone();
                let loader_built = bvh.is_some();
                renderer.set_scene_with(&gpu.device, &scene, bvh).map_err(|e| (None, e.to_string()))?;
                if loader_built || !std::sync::Arc::ptr_eq(&before, renderer.bvh()) {
                    tree = "built";
                }
            }
            Ok((scene, geometry))
        });
        if let Ok((scene, _)) = &loaded
            && scene.read_files() != self.models
        {
            self.models = scene.read_files();
            self.watch(source);
        }
        if unchanged && self.scene_error.is_none() {
            log::debug!("scene unchanged: no rebuild");
            return None;
        }
        match loaded {
            Ok(scene) => {
                let done = Instant::now();
                self.scene_error = None;
                events.emit(Event::Reloaded {
                    what: "scene",
                    file: path.display().to_string(),
                    build_ms: ms(done - started),
                    since_change_ms: ms(done - self.changed_at.unwrap_or(started)),
                    tree: Some(tree),
                });
                // Unchanged here means back to what was drawing before a broken save:
                // only the error goes.
                (!unchanged).then_some(scene)
            }
            Err((location, message)) => {
                events.emit(Event::reload_failed("scene", location.as_ref(), message.clone()));
                self.scene_error = Some(message);
                None
            }
        }
    }

    /// The files the scene the viewer opened with read ([`Scene::read_files`]), to watch
    /// with its file.
    pub fn set_models(&mut self, models: &[PathBuf], source: &SceneSource) {
        self.models = models.to_vec();
        self.watch(source);
    }

    /// The errors to show, shader first.
    pub fn errors(&self) -> Vec<&str> {
        [&self.shader_error, &self.scene_error].into_iter().flatten().map(String::as_str).collect()
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Watches the directories of the files in use (not the files: editors replace them).
struct Watcher {
    debouncer:
        notify_debouncer_full::Debouncer<notify::RecommendedWatcher, notify_debouncer_full::RecommendedCache>,
    dirs: BTreeSet<PathBuf>,
    /// The files that matter, as canonical directory + file name.
    files: Vec<PathBuf>,
}

/// A path as the watcher reports it: canonical directory, then the file name (the file
/// itself may be missing for a moment).
pub fn watch_key(path: &Path) -> Option<PathBuf> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(std::fs::canonicalize(dir).ok()?.join(path.file_name()?))
}

impl Watcher {
    fn new(proxy: winit::event_loop::EventLoopProxy<UserEvent>) -> notify::Result<Watcher> {
        let debouncer = notify_debouncer_full::new_debouncer(
            WATCH_DEBOUNCE,
            None,
            move |result: notify_debouncer_full::DebounceEventResult| match result {
                Ok(events) => {
                    let paths: Vec<PathBuf> = events.into_iter().flat_map(|e| e.event.paths).collect();
                    if !paths.is_empty() {
                        let _ = proxy.send_event(UserEvent::FilesChanged(paths));
                    }
                }
                Err(errors) => log::warn!("file watcher: {errors:?}"),
            },
        )
        .map_err(|e| notify::Error::generic(&e.to_string()))?;
        Ok(Watcher { debouncer, dirs: BTreeSet::new(), files: Vec::new() })
    }

    /// Watches exactly the directories of `files`.
    fn watch(&mut self, files: &[PathBuf]) {
        self.files = files.iter().filter_map(|f| watch_key(f)).collect();
        let dirs: BTreeSet<PathBuf> =
            self.files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        for gone in self.dirs.difference(&dirs) {
            let _ = self.debouncer.unwatch(gone);
        }
        for new in dirs.difference(&self.dirs) {
            if let Err(e) = self.debouncer.watch(new, notify::RecursiveMode::NonRecursive) {
                log::warn!("cannot watch {}: {e}", new.display());
            }
        }
        self.dirs = dirs;
    }

    fn is_watched(&self, path: &Path) -> bool {
        watch_key(path).is_some_and(|k| self.files.contains(&k))
    }
}
