//! The harness of the viewer tests: an X server (Xvfb), xdotool and ImageMagick, and
//! the viewer binary driven through its event stream (`--events`: one JSON object per
//! line on standard output; see docs/viewer.md, "Event stream").

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use image::RgbaImage;
use serde_json::Value;

use crate::common::load_png;

/// Kills the child process when dropped, so a failing test leaves nothing running.
pub struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn have(tool: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tool}")]).output().is_ok_and(|o| o.status.success())
}

/// The tools, or skip (or fail under CI, which installs them).
pub fn require_tools() -> bool {
    let missing: Vec<&str> = ["Xvfb", "xdotool", "import", "vim"].into_iter().filter(|t| !have(t)).collect();
    if missing.is_empty() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI is set but {missing:?} are missing (apt-get install xvfb xdotool imagemagick vim)"
    );
    eprintln!("skipping viewer test: {missing:?} not installed");
    false
}

/// An X server on a free display, killed when dropped.
pub struct Xvfb {
    _server: Killed,
    /// ":N".
    pub display: String,
}

impl Xvfb {
    pub fn start() -> Xvfb {
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1400x800x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).expect("Xvfb prints its display");
        Xvfb { display: format!(":{}", line.trim()), _server: Killed(child) }
    }

    /// Runs an X client (xdotool, import) on this display; its standard output.
    pub fn run(&self, program: &str, args: &[&str]) -> String {
        let output =
            Command::new(program).args(args).env("DISPLAY", &self.display).output().expect("tool runs");
        assert!(output.status.success(), "{program} {args:?}: {}", String::from_utf8_lossy(&output.stderr));
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    pub fn screenshot(&self, window: &str, path: &Path) -> RgbaImage {
        self.run("import", &["-window", window, &format!("PNG24:{}", path.display())]);
        load_png(path)
    }

    /// Polls until `condition` holds on a fresh screenshot, or panics after `timeout`.
    pub fn wait_for_screen(
        &self,
        window: &str,
        path: &Path,
        timeout: Duration,
        what: &str,
        condition: impl Fn(&RgbaImage) -> bool,
    ) -> RgbaImage {
        let start = Instant::now();
        loop {
            let image = self.screenshot(window, path);
            if condition(&image) {
                return image;
            }
            assert!(
                start.elapsed() < timeout,
                "timed out waiting for: {what} (last screenshot {})",
                path.display()
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Polls until two screenshots 200 ms apart are the same, and returns it.
    pub fn wait_for_still(&self, window: &str, path: &Path, timeout: Duration) -> RgbaImage {
        let start = Instant::now();
        let mut last = self.screenshot(window, path);
        loop {
            std::thread::sleep(Duration::from_millis(200));
            let image = self.screenshot(window, path);
            if image == last {
                return image;
            }
            assert!(
                start.elapsed() < timeout,
                "the window did not stand still (last screenshot {})",
                path.display()
            );
            last = image;
        }
    }
}

/// The viewer, running on an [`Xvfb`], with its event stream.
pub struct Viewer {
    pub process: Killed,
    /// The X window id.
    pub window: String,
    /// The `first_frame` event.
    pub first_frame: Value,
    events: mpsc::Receiver<Value>,
    /// Events received and not yet looked at by [`Viewer::wait_for`].
    seen: Vec<Value>,
    /// The viewer's own state directory (`XDG_STATE_HOME`: the editor's recovery
    /// files), unless the test gave one.
    _state: Option<tempfile::TempDir>,
    /// Every line the viewer wrote to standard error so far.
    stderr: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl Viewer {
    /// Starts the viewer with `args` (and `--events`) in `cwd` and waits for its first
    /// frame. Its state directory is its own, so that tests never share recovery files.
    pub fn start(x: &Xvfb, cwd: &Path, args: &[&str]) -> Viewer {
        Viewer::start_with(x, cwd, args, &[])
    }

    /// [`Viewer::start`] with environment variables set: `XDG_STATE_HOME` among them
    /// for a test that restarts the viewer on what the last one left.
    pub fn start_with(x: &Xvfb, cwd: &Path, args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> Viewer {
        let own_state = env.iter().all(|(k, _)| *k != "XDG_STATE_HOME").then(|| tempfile::tempdir().unwrap());
        let mut command = Command::new(env!("CARGO_BIN_EXE_raysandbox"));
        if let Some(state) = &own_state {
            command.env("XDG_STATE_HOME", state.path());
        }
        let mut child = command
            .envs(env.iter().copied())
            .args(args)
            .arg("--events")
            .current_dir(cwd)
            .env("DISPLAY", &x.display)
            // An X11 session need not have one: the viewer must not ask for it.
            .env_remove("XDG_RUNTIME_DIR")
            .env("RUST_LOG", "raysandbox=info")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("viewer starts");
        let (stdout, stderr) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
        let stderr_lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let kept = stderr_lines.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                eprintln!("viewer: {line}");
                kept.lock().unwrap().push(line);
            }
        });
        let (tx, events) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                eprintln!("viewer event: {line}");
                let event: Value = serde_json::from_str(&line).expect("every line of --events is JSON");
                let _ = tx.send(event);
            }
        });
        let mut viewer = Viewer {
            process: Killed(child),
            window: String::new(),
            first_frame: Value::Null,
            events,
            seen: Vec::new(),
            _state: own_state,
            stderr: stderr_lines,
        };
        viewer.first_frame =
            viewer.wait_for(Duration::from_secs(60), "the first frame", |e| e["event"] == "first_frame");
        let window = x.run("xdotool", &["search", "--sync", "--name", "^raysandbox"]);
        viewer.window = window.lines().next().expect("the window exists").to_string();
        viewer
    }

    /// Waits for an event that satisfies `condition` and returns it; the events before it
    /// are kept for [`Viewer::count`].
    pub fn wait_for(&mut self, timeout: Duration, what: &str, condition: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + timeout;
        loop {
            let event = match self.events.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(event) => event,
                Err(mpsc::RecvTimeoutError::Timeout) => panic!("timed out waiting for the event: {what}"),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    let status = self.process.0.wait().map(|s| s.to_string()).unwrap_or_default();
                    panic!("the viewer exited ({status}) before the event: {what} (its stderr is above)")
                }
            };
            if condition(&event) {
                return event;
            }
            self.seen.push(event);
        }
    }

    /// Presses `key` and waits for an event that satisfies `condition`, pressing again
    /// (at most three times in all) when none came within 3 s: a key sent while Xvfb,
    /// which has no window manager, has not given the window focus yet is lost. For keys
    /// whose effect shows as an event; pressing twice must be harmless.
    pub fn press_until(
        &mut self,
        x: &Xvfb,
        key: &str,
        what: &str,
        condition: impl Fn(&Value) -> bool,
    ) -> Value {
        for _ in 0..2 {
            self.key(x, key);
            let deadline = Instant::now() + Duration::from_secs(3);
            while let Ok(event) = self.events.recv_timeout(deadline.saturating_duration_since(Instant::now()))
            {
                if condition(&event) {
                    return event;
                }
                self.seen.push(event);
            }
        }
        self.key(x, key);
        self.wait_for(Duration::from_secs(10), what, condition)
    }

    /// How many events received so far satisfy `condition` (and forgets them all).
    pub fn count(&mut self, condition: impl Fn(&Value) -> bool) -> usize {
        self.seen.extend(self.events.try_iter());
        let n = self.seen.iter().filter(|e| condition(e)).count();
        self.seen.clear();
        n
    }

    /// The image area of the first frame: left, top, width, height.
    pub fn image_area(&self) -> [u32; 4] {
        let area: Vec<u32> = self.first_frame["image"]
            .as_array()
            .expect("first_frame has the image area")
            .iter()
            .map(|v| v.as_u64().unwrap() as u32)
            .collect();
        area.try_into().unwrap()
    }

    /// Focuses the window (Xvfb has no window manager) and presses `key`.
    pub fn key(&self, x: &Xvfb, key: &str) {
        x.run("xdotool", &["windowfocus", "--sync", &self.window]);
        x.run("xdotool", &["key", key]);
    }

    /// What the viewer wrote to standard error so far, a line each.
    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().join("\n")
    }

    /// Waits for the process to end and returns whether it succeeded.
    pub fn wait_exit(&mut self, timeout: Duration) -> bool {
        let start = Instant::now();
        loop {
            if let Some(status) = self.process.0.try_wait().unwrap() {
                return status.success();
            }
            assert!(start.elapsed() < timeout, "the viewer did not exit");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}
