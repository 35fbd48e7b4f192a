//! A multipass shader in the viewer (src/multipass/): its graph on the GPU, the files it
//! is made of and their reload, the keyboard it reads, and its section of the panel.
//!
//! Each file reloads on its own: a pass's file rebuilds that pass, Common rebuilds every
//! GLSL pass, the manifest (or JSON export) rebuilds the whole graph. A rebuild that
//! fails keeps what was drawing (the last good version of that pass, or the whole last
//! graph) and its error is shown, located in its file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use raysandbox::gpu::Gpu;
use raysandbox::keyboard::Keyboard;
use raysandbox::multipass::runner::PassGraph;
use raysandbox::multipass::{self, GraphError, Text};
use raysandbox::passes::{Graph, Input, PassKind, Source};
use raysandbox::shader::Disk;

use super::events::{Event, EventLog};
use super::reload::{MainText, watch_key};

/// Which text of the graph an error is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Part {
    /// The manifest or the JSON export.
    Graph,
    Common,
    Pass(PassKind),
}

impl Part {
    /// The tab's name in the editor.
    pub fn title(self) -> &'static str {
        match self {
            Part::Graph => "manifest",
            Part::Common => "Common",
            Part::Pass(kind) => kind.title(),
        }
    }
}

/// The multipass shader the viewer runs.
pub struct GraphView {
    /// The manifest or JSON export.
    pub path: PathBuf,
    /// The description the drawing graph was built from.
    graph: Graph,
    /// The description last read, built or not: its files are watched, so that fixing a
    /// pass that kept the graph from building rebuilds it.
    read: Graph,
    common: Option<Text>,
    /// The graph drawing; `None` until one has built.
    pub runner: Option<PassGraph>,
    pub keyboard: Keyboard,
    /// Counts rebuilds: part of the image's key.
    pub generation: u64,
    /// The errors of the texts that did not build, with where they are.
    errors: BTreeMap<Part, (String, Option<raysandbox::location::Location>)>,
    /// What reads black or a placeholder.
    pub warnings: Vec<String>,
}

impl GraphView {
    /// Opens the multipass shader at `path` and builds it; an error is kept and shown,
    /// never fatal (the viewer shows the built-in scene under it until it builds).
    pub fn open(gpu: &Gpu, path: &Path, events: &mut EventLog) -> GraphView {
        let mut view = GraphView {
            path: path.to_path_buf(),
            graph: Graph { common: None, passes: Vec::new() },
            read: Graph { common: None, passes: Vec::new() },
            common: None,
            runner: None,
            keyboard: Keyboard::default(),
            generation: 0,
            errors: BTreeMap::new(),
            warnings: Vec::new(),
        };
        // An error is kept in `errors` and shown; the viewer goes on.
        let _ = view.rebuild(gpu, &Disk, events);
        view
    }

    /// Reads the manifest again and builds every pass, their texts read through
    /// `files`: the new graph replaces the one drawing only if all of it builds.
    fn rebuild(
        &mut self,
        gpu: &Gpu,
        files: &dyn raysandbox::shader::SourceFiles,
        events: &mut EventLog,
    ) -> Result<(), GraphError> {
        let started = std::time::Instant::now();
        let built = multipass::open(&self.path).and_then(|opened| {
            self.read = opened.graph.clone();
            let passes = multipass::compose_from(&opened.graph, files)?;
            let common = multipass::read_common(&opened.graph, files)
                .map_err(|error| GraphError::Pass { kind: PassKind::Image, error: error.into() })?;
            Ok((opened, passes, common))
        });
        let (opened, passes, common) = match built {
            Ok(built) => built,
            Err(error) => {
                self.failed(Part::Graph, &error, events);
                return Err(error);
            }
        };
        match PassGraph::new(gpu, passes) {
            Ok(runner) => {
                self.warnings = opened.warnings.iter().chain(runner.warnings()).cloned().collect();
                for warning in &self.warnings {
                    log::warn!("{warning}");
                }
                self.graph = opened.graph;
                self.common = common;
                self.runner = Some(runner);
                self.errors.clear();
                self.generation += 1;
                self.emit_reloaded(events, &self.path.display().to_string(), started);
                Ok(())
            }
            Err(error) => {
                self.failed(Part::Graph, &error, events);
                Err(error)
            }
        }
    }

    fn emit_reloaded(&self, events: &mut EventLog, file: &str, started: std::time::Instant) {
        events.emit(Event::Reloaded {
            what: "passes",
            file: file.to_string(),
            build_ms: started.elapsed().as_secs_f64() * 1e3,
            since_change_ms: started.elapsed().as_secs_f64() * 1e3,
            tree: None,
        });
    }

    fn failed(&mut self, part: Part, error: &GraphError, events: &mut EventLog) {
        let location = error.location().cloned();
        let message = error.to_string();
        events.emit(Event::reload_failed("passes", location.as_ref(), message.clone()));
        log::error!("{message}");
        self.errors.insert(part, (message, location));
    }

    /// Every file the shader is made of: the manifest, Common, each pass.
    pub fn files(&self) -> Vec<PathBuf> {
        let mut files = vec![self.path.clone()];
        let sources = self.read.common.iter().chain(self.read.passes.iter().map(|p| &p.source));
        files.extend(sources.filter_map(|s| match s {
            Source::File(path) => Some(path.clone()),
            Source::Text { .. } => None,
        }));
        files
    }

    /// Rebuilds what `paths` (changed files) belong to.
    pub fn files_changed(&mut self, gpu: &Gpu, paths: &[PathBuf], events: &mut EventLog) {
        let same = |a: &Path, b: &Path| a == b || watch_key(a).is_some_and(|a| watch_key(b) == Some(a));
        // The manifest, or any file while the last graph read did not build: all of it.
        if paths.iter().any(|p| same(p, &self.path))
            || self.runner.is_none()
            || self.errors.contains_key(&Part::Graph)
        {
            let _ = self.rebuild(gpu, &Disk, events);
            return;
        }
        let file_of = |source: &Source| match source {
            Source::File(path) => Some(path.clone()),
            Source::Text { .. } => None,
        };
        let common_file = self.graph.common.as_ref().and_then(file_of);
        if common_file.is_some_and(|common| paths.iter().any(|p| same(p, &common))) {
            let name = self.graph.common.as_ref().and_then(file_of).unwrap_or_default().display().to_string();
            let _ = match multipass::read_common(&self.graph, &Disk) {
                Ok(common) => self.rebuild_with(gpu, Part::Common, common, &Disk, &name, events),
                Err(error) => {
                    let error = GraphError::Pass { kind: PassKind::Image, error: error.into() };
                    self.failed(Part::Common, &error, events);
                    Err(error)
                }
            };
            return;
        }
        let changed: Vec<(PassKind, PathBuf)> = self
            .graph
            .passes
            .iter()
            .filter_map(|p| file_of(&p.source).map(|f| (p.kind, f)))
            .filter(|(_, f)| paths.iter().any(|p| same(p, f)))
            .collect();
        for (kind, file) in changed {
            let common = self.common.clone();
            let _ =
                self.rebuild_with(gpu, Part::Pass(kind), common, &Disk, &file.display().to_string(), events);
        }
    }

    /// The editor's tabs, in Shadertoy's order (Image, Common, Buffers A to D), each
    /// with its source.
    pub fn tabs(&self) -> Vec<(Part, &Source)> {
        // The description read, built or not: a pass broken at the start has its tab.
        let read = &self.read;
        let image = read.pass(PassKind::Image).map(|p| (Part::Pass(PassKind::Image), &p.source));
        let common = read.common.as_ref().map(|c| (Part::Common, c));
        let buffers = PassKind::BUFFERS
            .into_iter()
            .filter_map(|kind| read.pass(kind).map(|p| (Part::Pass(kind), &p.source)));
        image.into_iter().chain(common).chain(buffers).collect()
    }

    /// Compiles the editor's `text` for `part` (a pass, or Common and every pass after
    /// it) as a save of it would be, without touching the disk; on error what draws
    /// stays, and the error is returned with its place.
    pub fn compile_text(
        &mut self,
        gpu: &Gpu,
        part: Part,
        path: &Path,
        text: &str,
        events: &mut EventLog,
    ) -> Result<(), (String, Option<raysandbox::location::Location>)> {
        let files = MainText { main: path, text };
        if self.runner.is_none() || self.errors.contains_key(&Part::Graph) {
            // The graph read last did not build: the text may be what it lacked.
            return self
                .rebuild(gpu, &files, events)
                .map_err(|error| (error.to_string(), error.location().cloned()));
        }
        let common = match part {
            Part::Common => Some(Text {
                name: path.display().to_string(),
                path: Some(path.to_path_buf()),
                text: text.to_string(),
            }),
            _ => self.common.clone(),
        };
        self.rebuild_with(gpu, part, common, &files, &path.display().to_string(), events)
            .map_err(|error| (error.to_string(), error.location().cloned()))
    }

    /// Rebuilds `part` (a pass, or with Common every pass) with `common`, reading the
    /// passes through `files`: every pass built before any is put in place, so all of
    /// them change or none.
    fn rebuild_with(
        &mut self,
        gpu: &Gpu,
        part: Part,
        common: Option<Text>,
        files: &dyn raysandbox::shader::SourceFiles,
        file: &str,
        events: &mut EventLog,
    ) -> Result<(), GraphError> {
        let started = std::time::Instant::now();
        let Some(runner) = &mut self.runner else { return Ok(()) };
        let kinds = match part {
            Part::Pass(kind) => vec![kind],
            Part::Common | Part::Graph => runner.kinds(),
        };
        let built = kinds
            .iter()
            .map(|kind| {
                let pass = multipass::compose_pass(&self.graph, *kind, common.as_ref(), files)?;
                runner.prepare(&gpu.device, pass).map_err(|error| GraphError::Pass { kind: *kind, error })
            })
            .collect::<Result<Vec<_>, _>>();
        match built {
            Ok(replacements) => {
                replacements.into_iter().for_each(|r| runner.install(r));
                self.common = common;
                self.errors.remove(&part);
                self.errors.remove(&Part::Graph);
                self.generation += 1;
                self.emit_reloaded(events, file, started);
                Ok(())
            }
            Err(error) => {
                self.failed(part, &error, events);
                Err(error)
            }
        }
    }

    /// The errors to show, one message each.
    pub fn errors(&self) -> Vec<&str> {
        self.errors.values().map(|(m, _)| m.as_str()).collect()
    }

    /// Whether any pass reads the keyboard: then keys go to the shader.
    pub fn reads_keyboard(&self) -> bool {
        self.graph.passes.iter().any(|p| p.channels.iter().any(|c| c.input == Input::Keyboard))
    }

    /// One line per pass for the panel: its name, its channels, its buffer's size, and
    /// its GPU time (`ms(k)` for pass `k` in the order they run, where timestamps exist).
    pub fn lines(&self, ms: impl Fn(usize) -> Option<f64>) -> Vec<String> {
        let Some(runner) = &self.runner else { return Vec::new() };
        let size = runner.size();
        runner
            .kinds()
            .into_iter()
            .filter_map(|kind| self.graph.pass(kind))
            .enumerate()
            .map(|(k, pass)| {
                let channels: Vec<String> = pass
                    .channels
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.input != Input::None)
                    .map(|(k, c)| format!("{k}: {}", c.input.describe()))
                    .collect();
                let target = if pass.kind.is_buffer() {
                    format!("{}x{} {:?}", size[0], size[1], runner.buffer_format())
                } else {
                    "the image".to_string()
                };
                let reads = if channels.is_empty() { "no channels".to_string() } else { channels.join(", ") };
                let time = ms(k).map(|ms| format!(", {ms:.2} ms GPU")).unwrap_or_default();
                format!("{}: {reads}; draws {target}{time}", pass.kind.title())
            })
            .collect()
    }
}
