//! Writing the editor's text to disk without ever leaving a half-written file: a
//! temporary file in the same directory, flushed, then renamed over the original, in
//! the file's own line endings.

use std::io::Write as _;
use std::path::Path;

/// Whether `text` uses CRLF line endings (its first line break decides).
pub fn uses_crlf(text: &str) -> bool {
    text.find('\n').is_some_and(|k| text[..k].ends_with('\r'))
}

/// `text` (as the editor holds it, `\n` line breaks) in the file's line endings.
pub fn with_line_endings(text: &str, crlf: bool) -> String {
    if crlf { text.replace("\r\n", "\n").replace('\n', "\r\n") } else { text.to_string() }
}

/// Writes `contents` to `path` atomically: `.NAME.raysandbox-save` beside it, synced,
/// renamed over `path` (keeping its permissions). A failure leaves `path` as it was.
pub fn write_atomically(path: &Path, contents: &str) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temp = dir.join(format!(".{name}.raysandbox-save"));
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(contents.as_bytes())?;
        file.sync_all()?;
        if let Ok(meta) = std::fs::metadata(path) {
            std::fs::set_permissions(&temp, meta.permissions())?;
        }
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_endings_follow_the_file() {
        assert!(uses_crlf("a\r\nb\r\n"));
        assert!(!uses_crlf("a\nb\r\n"));
        assert!(!uses_crlf("no break"));
        assert_eq!(with_line_endings("a\nb\n", true), "a\r\nb\r\n");
        assert_eq!(with_line_endings("a\nb", false), "a\nb");
        assert_eq!(with_line_endings("a\r\nb\n", true), "a\r\nb\r\n", "no doubled CR");
    }

    #[test]
    fn saving_replaces_the_file_whole_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.frag");
        std::fs::write(&path, "old\r\n").unwrap();
        write_atomically(&path, "new\r\ntext").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\r\ntext");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, [std::ffi::OsString::from("s.frag")]);
        assert!(write_atomically(&dir.path().join("missing/x.frag"), "x").is_err());
    }

    /// A save is a new file renamed over the old (the inode changes: no moment of half a
    /// file), with the old one's permissions; when the rename fails, what was there is
    /// left as it was and no temporary stays behind.
    #[cfg(unix)]
    #[test]
    fn a_save_replaces_by_rename_keeps_the_mode_and_a_failed_rename_changes_nothing() {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.frag");
        std::fs::write(&path, "old").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        let before = std::fs::metadata(&path).unwrap();
        write_atomically(&path, "new").unwrap();
        let after = std::fs::metadata(&path).unwrap();
        assert_ne!(before.ino(), after.ino(), "written in place, not renamed over");
        assert_eq!(after.permissions().mode() & 0o777, 0o640);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        // A non-empty directory where the file should be: the rename fails.
        let blocked = dir.path().join("blocked.frag");
        std::fs::create_dir(&blocked).unwrap();
        std::fs::write(blocked.join("inside"), "kept").unwrap();
        assert!(write_atomically(&blocked, "text").is_err());
        assert_eq!(std::fs::read_to_string(blocked.join("inside")).unwrap(), "kept");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 2, "no temporary left: {names:?}");
    }
}
