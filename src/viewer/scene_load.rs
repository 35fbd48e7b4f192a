//! Scene files load on a worker thread: a large OBJ model takes seconds to parse and its
//! BVH to build, and the window keeps drawing the last good scene meanwhile. The result
//! comes back to the event loop as [`UserEvent::SceneLoaded`]; only the newest load
//! counts, so a file saved twice in a row never lands its older version last.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use raysandbox::accuracy::Knobs;
use raysandbox::auto::GeometryFacts;
use raysandbox::bvh::Bvh;
use raysandbox::scene::{Location, Scene};

use super::UserEvent;

/// A finished load: the scene with the user's knobs applied, its tree and its facts for
/// `auto` (all worked out on the loader thread), or the error (with its place in the
/// file, where there is one).
#[derive(Debug)]
pub struct Loaded {
    generation: u64,
    /// When the load started.
    pub started: Instant,
    /// The file loaded.
    pub path: PathBuf,
    /// The scene, its BVH (`None`: the geometry is the drawing scene's, whose tree
    /// stays) and its facts for `auto`, or what is wrong.
    pub result: Result<(Scene, Option<Bvh>, GeometryFacts), (Option<Location>, String)>,
}

/// Starts loads and tells the newest from older ones.
pub struct SceneLoader {
    proxy: winit::event_loop::EventLoopProxy<UserEvent>,
    generation: u64,
    /// The generation of the load still running, if one is.
    running: Option<u64>,
}

impl SceneLoader {
    pub fn new(proxy: winit::event_loop::EventLoopProxy<UserEvent>) -> SceneLoader {
        SceneLoader { proxy, generation: 0, running: None }
    }

    /// Loads `path` on a worker thread, with `knobs` over its `[render]` table and the
    /// viewer's accumulation setting; builds its tree unless its geometry's
    /// [`geometry_key`] is `current`'s (the drawing scene's).
    pub fn start(&mut self, path: PathBuf, knobs: Knobs, progressive: bool, current: u64) {
        self.generation += 1;
        self.running = Some(self.generation);
        let generation = self.generation;
        let proxy = self.proxy.clone();
        let spawned = std::thread::Builder::new().name("scene loader".into()).spawn(move || {
            let started = Instant::now();
            let result = load_waiting_out_a_save(&path)
                .map_err(|e| (e.location().cloned(), e.to_string()))
                .map(|mut scene| {
                    let geometry = GeometryFacts::of(&scene);
                    raysandbox::auto::apply_knobs(&mut scene, &knobs, &geometry);
                    // Accumulation is the viewer's setting, not the file's.
                    scene.accuracy.progressive = progressive;
                    let same = geometry_key(&scene) == current;
                    let bvh = (!same).then(|| Bvh::of(&scene));
                    (scene, bvh, geometry)
                });
            // The event loop is gone when the window closed meanwhile: nothing to do.
            let _ = proxy.send_event(UserEvent::SceneLoaded(Box::new(Loaded {
                generation,
                started,
                path,
                result,
            })));
        });
        if let Err(e) = spawned {
            log::error!("cannot start the scene loader thread: {e}");
            self.running = None;
        }
    }

    /// Whether `loaded` is the newest load (older ones are dropped); marks it finished.
    pub fn accept(&mut self, loaded: &Loaded) -> bool {
        if loaded.generation != self.generation {
            return false;
        }
        self.running = None;
        true
    }

    /// Whether a load is running.
    pub fn busy(&self) -> bool {
        self.running.is_some()
    }
}

/// How long a scene file may stay missing during a save (deleted, then written back)
/// before that is an error: the shader's grace (src/viewer/reload.rs).
const MISSING_SCENE_GRACE: Duration = Duration::from_millis(500);

/// [`raysandbox::loader::load`], looking again for a file that is missing until
/// [`MISSING_SCENE_GRACE`] has passed: an editor that deletes and rewrites is no error.
fn load_waiting_out_a_save(path: &std::path::Path) -> Result<Scene, raysandbox::scene::SceneError> {
    let started = Instant::now();
    loop {
        match raysandbox::loader::load(path) {
            Err(e) if e.is_missing_file() && started.elapsed() < MISSING_SCENE_GRACE => {
                std::thread::sleep(Duration::from_millis(50));
            }
            result => return result,
        }
    }
}

/// A hash of a scene's geometry (its spheres and triangles and its shapes' boxes, bit for
/// bit): what its BVH is built from. Equal keys keep the tree; a different one (a vertex moved) builds it.
/// The renderer compares the geometry itself before it shares a tree, so a collision
/// costs at most a build.
pub fn geometry_key(scene: &Scene) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    let mut bits = |v: f64| v.to_bits().hash(&mut hasher);
    for s in &scene.spheres {
        [s.center.x, s.center.y, s.center.z, s.radius].into_iter().for_each(&mut bits);
    }
    for t in &scene.triangles {
        for v in t.vertices {
            [v.x, v.y, v.z].into_iter().for_each(&mut bits);
        }
    }
    for shape in &scene.shapes {
        // An unbounded shape hashes as NaNs: it is a free shape, not a box.
        let b = raysandbox::bvh::shape_bounds(shape)
            .unwrap_or(raysandbox::bvh::Aabb { min: glam::DVec3::NAN, max: glam::DVec3::NAN });
        [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z].into_iter().for_each(&mut bits);
    }
    hasher.finish()
}
