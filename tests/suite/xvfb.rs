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
    crate::common::skip(&format!("{missing:?} not installed"));
    false
}

/// An X server on a free display, killed when dropped. `-noreset`: by default Xvfb
/// resets itself when its last client leaves (a test's viewer killed or quitting), and
/// a client connecting during the reset is refused ("Can't open display"): the likely
/// cause of a test's last xdotool call failing that way once under CI.
pub struct Xvfb {
    _server: Killed,
    /// ":N".
    pub display: String,
}

impl Xvfb {
    pub fn start() -> Xvfb {
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1400x800x24", "-nolisten", "tcp", "-noreset"])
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

/// A line of the viewer's standard output: an event, or something that is not JSON.
enum Line {
    Event(Value),
    NotJson(String),
}

/// The viewer, running on an [`Xvfb`], with its event stream. Every wait and count first
/// checks that it is alive, its event stream connected and valid, and its standard error
/// free of panics; a test ends it with [`Viewer::quit`] (a clean exit) or says why not.
pub struct Viewer {
    pub process: Killed,
    /// The X window id.
    pub window: String,
    /// The `first_frame` event.
    pub first_frame: Value,
    events: mpsc::Receiver<Line>,
    /// Events received and not yet looked at by [`Viewer::wait_for`].
    seen: Vec<Value>,
    /// The test ended the viewer: [`Viewer::quit`], a successful [`Viewer::wait_exit`],
    /// or [`Viewer::kill_because`]. Dropped without, the test fails.
    ended: bool,
    /// Keys sent so far (see [`Viewer::press_until`]).
    keys_sent: usize,
    /// The viewer's own state directory (`XDG_STATE_HOME`: the editor's recovery
    /// files), unless the test gave one.
    _state: Option<tempfile::TempDir>,
    /// Every line the viewer wrote to standard error so far.
    stderr: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    /// The widgets of the latest `widgets` event (src/viewer/widgets.rs).
    widgets: Vec<Value>,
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
                let parsed = serde_json::from_str(&line).map_or(Line::NotJson(line), Line::Event);
                let _ = tx.send(parsed);
            }
        });
        let mut viewer = Viewer {
            process: Killed(child),
            window: String::new(),
            first_frame: Value::Null,
            events,
            seen: Vec::new(),
            ended: false,
            keys_sent: 0,
            _state: own_state,
            stderr: stderr_lines,
            widgets: Vec::new(),
        };
        viewer.first_frame =
            viewer.wait_for(Duration::from_secs(60), "the first frame", |e| e["event"] == "first_frame");
        let window = x.run("xdotool", &["search", "--sync", "--name", "^raysandbox"]);
        viewer.window = window.lines().next().expect("the window exists").to_string();
        viewer
    }

    /// Fails the test if the viewer's standard error shows a panic (in any of its
    /// threads: the scene loader's and the error view's too).
    fn check_no_panic(&self) {
        let stderr = self.stderr();
        assert!(!stderr.contains("panicked at"), "the viewer panicked:\n{stderr}");
    }

    /// The next line of the event stream within `timeout`: `None` on a timeout; a line
    /// that is not JSON, or the stream's end (the viewer exited), fails the test.
    fn next_event(&mut self, timeout: Duration, what: &str) -> Option<Value> {
        self.check_no_panic();
        match self.events.recv_timeout(timeout) {
            Ok(Line::Event(event)) => {
                self.note_widgets(&event);
                Some(event)
            }
            Ok(Line::NotJson(line)) => panic!("the viewer wrote a line that is not JSON: {line}"),
            Err(mpsc::RecvTimeoutError::Timeout) => None,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                std::thread::sleep(Duration::from_millis(200)); // the last of its stderr
                self.check_no_panic();
                let status = self.process.0.wait().map(|s| s.to_string()).unwrap_or_default();
                panic!("the viewer exited ({status}) before the event: {what} (its stderr is above)")
            }
        }
    }

    /// Waits for an event that satisfies `condition` and returns it; the events before it
    /// are kept for [`Viewer::count`].
    pub fn wait_for(&mut self, timeout: Duration, what: &str, condition: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(event) = self.next_event(left, what) else {
                panic!("timed out waiting for the event: {what}")
            };
            if condition(&event) {
                return event;
            }
            self.seen.push(event);
        }
    }

    /// Presses `key` and waits for an event that satisfies `condition`. A key that has
    /// to be pressed again fails the test, with one exception, the reason for which is
    /// Xvfb's: the first key sent to a new window may arrive before the X server (which
    /// has no window manager) has given it the focus, and is then lost before the
    /// viewer sees it; that one is pressed again, at most twice.
    pub fn press_until(
        &mut self,
        x: &Xvfb,
        key: &str,
        what: &str,
        condition: impl Fn(&Value) -> bool,
    ) -> Value {
        let first_key = self.keys_sent == 0;
        let presses = if first_key { 3 } else { 1 };
        for press in 1..=presses {
            self.key(x, key);
            let wait = if press < presses { Duration::from_secs(3) } else { Duration::from_secs(10) };
            let deadline = Instant::now() + wait;
            loop {
                let left = deadline.saturating_duration_since(Instant::now());
                match self.next_event(left, what) {
                    Some(event) if condition(&event) => return event,
                    Some(event) => self.seen.push(event),
                    None => break,
                }
            }
        }
        panic!("timed out waiting for the event: {what} ({presses} press(es) of {key})")
    }

    /// How many events received so far satisfy `condition` (and forgets them all).
    /// The viewer must be alive: a dead one counts nothing, which proves nothing.
    pub fn count(&mut self, condition: impl Fn(&Value) -> bool) -> usize {
        loop {
            match self.events.try_recv() {
                Ok(Line::Event(event)) => {
                    self.note_widgets(&event);
                    self.seen.push(event);
                }
                Ok(Line::NotJson(line)) => panic!("the viewer wrote a line that is not JSON: {line}"),
                Err(mpsc::TryRecvError::Empty) => break,
                Err(mpsc::TryRecvError::Disconnected) => {
                    panic!("counting the events of a viewer that has exited")
                }
            }
        }
        self.check_no_panic();
        if let Some(status) = self.process.0.try_wait().unwrap() {
            panic!("counting the events of a viewer that has exited ({status})");
        }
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
    pub fn key(&mut self, x: &Xvfb, key: &str) {
        self.keys_sent += 1;
        x.run("xdotool", &["windowfocus", "--sync", &self.window]);
        x.run("xdotool", &["key", key]);
    }

    /// What the viewer wrote to standard error so far, a line each.
    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().join("\n")
    }

    /// Waits for the process to end and returns whether it succeeded (a success ends
    /// the test's duty to quit it).
    pub fn wait_exit(&mut self, timeout: Duration) -> bool {
        let start = Instant::now();
        loop {
            if let Some(status) = self.process.0.try_wait().unwrap() {
                self.check_no_panic();
                self.ended |= status.success();
                return status.success();
            }
            assert!(start.elapsed() < timeout, "the viewer did not exit");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Quits with Q, as a user does, and checks the exit: the `exit` event, status 0,
    /// no panic, and none of the noise an X11 session without Wayland used to print at
    /// every start. Every viewer test ends this way unless it says why not.
    pub fn quit(mut self, x: &Xvfb) {
        self.press_until(x, "q", "the exit event", |e| e["event"] == "exit");
        assert!(self.wait_exit(Duration::from_secs(10)), "Q exits with success");
        let stderr = self.stderr();
        assert!(!stderr.contains("XDG_RUNTIME_DIR"), "noise at start: {stderr}");
    }

    fn note_widgets(&mut self, event: &Value) {
        if event["event"] == "widgets" {
            self.widgets = event["widgets"].as_array().cloned().unwrap_or_default();
        }
    }

    /// The widget labelled `label` with AccessKit's `role` ("RadioButton", "Slider",
    /// ...) as the viewer last reported it, once `ready` holds for it: at once if the
    /// last `widgets` event has it so, else waiting for one that does.
    pub fn widget(&mut self, label: &str, role: &str, ready: impl Fn(&Value) -> bool) -> Value {
        let find = |widgets: &[Value]| {
            widgets.iter().find(|w| w["label"] == label && w["role"] == role && ready(w)).cloned()
        };
        if let Some(w) = find(&self.widgets) {
            return w;
        }
        let what = format!("the {role} {label:?}");
        let event = self.wait_for(Duration::from_secs(10), &what, |e| {
            e["event"] == "widgets" && e["widgets"].as_array().is_some_and(|ws| find(ws).is_some())
        });
        find(event["widgets"].as_array().unwrap()).unwrap()
    }

    /// Whether a widget (from [`Viewer::widget`]) lies wholly inside the window.
    pub fn on_screen(&self, widget: &Value) -> bool {
        let r: Vec<i64> = widget["rect"].as_array().unwrap().iter().map(|v| v.as_i64().unwrap()).collect();
        let window = &self.first_frame["window"];
        let (w, h) = (window[0].as_i64().unwrap(), window[1].as_i64().unwrap());
        r[0] >= 0 && r[1] >= 0 && r[0] + r[2] <= w && r[1] + r[3] <= h
    }

    /// Scrolls the side panel (the mouse wheel over it) until the widget labelled
    /// `label` with `role` is on screen, and returns it.
    pub fn scroll_to(&mut self, x: &Xvfb, label: &str, role: &str) -> Value {
        for _ in 0..20 {
            let widget = self.widget(label, role, |_| true);
            if self.on_screen(&widget) {
                return widget;
            }
            x.run("xdotool", &["mousemove", "--window", &self.window, "150", "200"]);
            x.run("xdotool", &["click", "5"]);
            // The panel moved, over a few frames (egui smooths scrolling): wait until it
            // has stood still for 300 ms.
            self.wait_for(Duration::from_secs(5), "the panel scrolled", |e| e["event"] == "widgets");
            while let Some(event) = self.next_event(Duration::from_millis(300), "the panel at rest") {
                self.seen.push(event);
            }
        }
        panic!("the {role} {label:?} never came into view")
    }

    /// Clicks a widget (from [`Viewer::widget`]) at `across` of its width (0.5: its
    /// centre), halfway down.
    pub fn click(&self, x: &Xvfb, widget: &Value, across: f64) {
        let r: Vec<f64> = widget["rect"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let at = [r[0] + r[2] * across, r[1] + r[3] / 2.0].map(|v| (v.round() as i64).to_string());
        x.run("xdotool", &["mousemove", "--window", &self.window, &at[0], &at[1]]);
        std::thread::sleep(Duration::from_millis(150));
        // Held over a frame: a slider takes the press as a drag, which a press and
        // release inside one frame would not be.
        x.run("xdotool", &["mousedown", "1"]);
        std::thread::sleep(Duration::from_millis(150));
        x.run("xdotool", &["mouseup", "1"]);
    }

    /// Ends the viewer without a clean exit, for `reason` (the test leaves it asking a
    /// question, say); a panic in it still fails the test.
    pub fn kill_because(mut self, reason: &str) {
        assert!(!reason.is_empty());
        self.check_no_panic();
        self.ended = true;
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        if !std::thread::panicking() && !self.ended {
            panic!("a viewer test ended without quitting the viewer (Viewer::quit) or saying why not");
        }
    }
}
