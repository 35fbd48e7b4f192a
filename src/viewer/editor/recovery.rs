//! The editor's unsaved text kept on disk, so that no edit is lost when the viewer dies:
//! killed, crashed outside the guarded paths, or the machine losing power. As vim's swap
//! files and VS Code's hot exit do it: shortly after each change the buffer is written
//! to a recovery file, atomically (a temporary file, synced, renamed over the old one,
//! the directory synced), and the next time the viewer opens that shader the text comes
//! back. Saving, discarding it and a clean quit remove the file.
//!
//! Recovery files live outside the shader's directory, in
//! `$XDG_STATE_HOME/raysandbox/recovery` (`~/.local/state/raysandbox/recovery` without
//! it): nothing appears beside the user's files, in their version control or under the
//! viewer's own file watcher. Each is named for a hash of the shader's absolute path and
//! holds that path, the time of the write, a hash of the text on disk the edits started
//! from, and the text.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

/// How long after a change the buffer is written: soon enough that little typing is
/// lost, late enough that a burst of keys is one write.
pub const RECOVERY_DELAY: Duration = Duration::from_millis(300);

/// Where the recovery files are: see the module's documentation.
pub fn directory() -> Option<PathBuf> {
    let state = std::env::var_os("XDG_STATE_HOME")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".local/state")))?;
    Some(state.join("raysandbox").join("recovery"))
}

/// What a recovery file holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Recovered {
    /// The shader file it belongs to, absolute.
    pub file: PathBuf,
    /// When it was written, in milliseconds since the Unix epoch.
    pub written_ms: u64,
    /// [`text_hash`] of the file's text when the edits began: if the file's text now
    /// differs, it was changed elsewhere since.
    pub base_hash: u64,
    /// The editor's text (`\n` line breaks).
    pub text: String,
}

impl Recovered {
    /// How long ago it was written, in words ("12 s ago", "3 min ago").
    pub fn age(&self) -> String {
        let now = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
        let seconds = now.saturating_sub(self.written_ms) / 1000;
        match seconds {
            0..120 => format!("{seconds} s ago"),
            120..7200 => format!("{} min ago", seconds / 60),
            _ => format!("{} h ago", seconds / 3600),
        }
    }
}

/// FNV-1a, 64 bits: a hash that stays the same across runs and Rust versions (file
/// names must), unlike std's `DefaultHasher`.
pub fn text_hash(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// The absolute form of `file`, as recovery files name it.
fn absolute(file: &Path) -> PathBuf {
    std::fs::canonicalize(file).or_else(|_| std::path::absolute(file)).unwrap_or_else(|_| file.to_path_buf())
}

/// The recovery file of `file` in `dir`.
pub fn path_in(dir: &Path, file: &Path) -> PathBuf {
    let file = absolute(file);
    let name: String = file
        .file_name()
        .map(|n| {
            n.to_string_lossy()
                .chars()
                .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
                .collect()
        })
        .unwrap_or_default();
    dir.join(format!("{name}-{:016x}.recovery.json", text_hash(file.as_os_str().as_encoded_bytes())))
}

/// Writes `text` as the recovery of `file`, atomically and durably.
pub fn write(dir: &Path, file: &Path, base_hash: u64, text: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let written_ms = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
    let record = Recovered { file: absolute(file), written_ms, base_hash, text: text.to_string() };
    let json = serde_json::to_vec(&record).map_err(std::io::Error::other)?;
    let target = path_in(dir, file);
    let temp = target.with_extension("tmp");
    let result = (|| {
        let mut out = std::fs::File::create(&temp)?;
        out.write_all(&json)?;
        out.sync_all()?;
        std::fs::rename(&temp, &target)?;
        // The rename is durable only once the directory is on disk too.
        std::fs::File::open(dir)?.sync_all()
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// The recovery of `file` in `dir`, if there is one that can be read and is for it.
pub fn read(dir: &Path, file: &Path) -> Option<Recovered> {
    let bytes = std::fs::read(path_in(dir, file)).ok()?;
    let record: Recovered = serde_json::from_slice(&bytes).ok()?;
    (record.file == absolute(file)).then_some(record)
}

/// Removes the recovery of `file` in `dir` (none there is no error).
pub fn remove(dir: &Path, file: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path_in(dir, file)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recovery_round_trips_and_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        let shader = dir.path().join("my shader.frag");
        std::fs::write(&shader, "void main() {}\n").unwrap();
        let store = dir.path().join("state");
        assert_eq!(read(&store, &shader), None);
        write(&store, &shader, 7, "typed\n").unwrap();
        let back = read(&store, &shader).unwrap();
        assert_eq!((back.text.as_str(), back.base_hash), ("typed\n", 7));
        assert_eq!(back.file, shader.canonicalize().unwrap());
        // A second write replaces the first, and leaves no temporary behind.
        write(&store, &shader, 7, "typed more\n").unwrap();
        assert_eq!(read(&store, &shader).unwrap().text, "typed more\n");
        assert_eq!(std::fs::read_dir(&store).unwrap().count(), 1);
        remove(&store, &shader).unwrap();
        assert_eq!(read(&store, &shader), None);
        remove(&store, &shader).unwrap();
    }

    /// Two shaders of one name in different folders have different recovery files; a
    /// file that is not valid is no recovery.
    #[test]
    fn each_path_has_its_own_file_and_junk_is_ignored() {
        let dir = tempfile::tempdir().unwrap();
        for sub in ["a", "b"] {
            std::fs::create_dir(dir.path().join(sub)).unwrap();
            std::fs::write(dir.path().join(sub).join("s.frag"), "").unwrap();
        }
        let (a, b) = (dir.path().join("a/s.frag"), dir.path().join("b/s.frag"));
        let store = dir.path().join("state");
        assert_ne!(path_in(&store, &a), path_in(&store, &b));
        write(&store, &a, 0, "a").unwrap();
        assert_eq!(read(&store, &b), None);
        std::fs::write(path_in(&store, &b), "{not json").unwrap();
        assert_eq!(read(&store, &b), None);
    }

    #[test]
    fn the_hash_is_fnv_1a() {
        // FNV-1a's published value for "a".
        assert_eq!(text_hash(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(text_hash(b""), 0xcbf2_9ce4_8422_2325);
    }
}
