//! Reading the user's text files: scenes, shaders and the files they include.
//!
//! A path the user typed may name anything: a directory, a FIFO that blocks until a
//! writer appears, a device such as `/dev/zero` that never ends. [`read_text`] accepts
//! regular files only, up to a size limit, and reads through a bounded reader, so each
//! of those is an error at once instead of a hang or a read that fills memory.

use std::fs::{File, Metadata};
use std::io::{self, Read};
use std::path::Path;

/// The UTF-8 byte-order mark, which editors on Windows (and Shadertoy's exports) put at
/// the start of a file. It is no character of the text: naga refuses it, and an editor
/// counts columns after it.
pub const BOM: char = '\u{feff}';

/// The text of the regular file at `path`, which must hold at most `limit` bytes of
/// UTF-8, without a byte-order mark at its start ([`BOM`]): what parsers read, with
/// lines and columns as an editor shows them. Anything else is an error saying why (the
/// path is the caller's to add).
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    let text = read_text_as_stored(path, limit)?;
    Ok(match text.strip_prefix(BOM) {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// [`read_text`] with the byte-order mark kept: for code that writes the file back and
/// must keep it as it was (the editor, "save view to scene").
pub fn read_text_as_stored(path: &Path, limit: u64) -> io::Result<String> {
    // Checked before opening: opening a FIFO would block.
    check(&std::fs::metadata(path)?, limit)?;
    let file = File::open(path)?;
    // Checked again on what was opened, in case the path changed in between.
    check(&file.metadata()?, limit)?;
    let mut text = String::new();
    file.take(limit + 1).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        // The file grew after its size was checked.
        return Err(too_large(None, limit));
    }
    Ok(text)
}

fn check(metadata: &Metadata, limit: u64) -> io::Result<()> {
    let kind = metadata.file_type();
    if kind.is_dir() {
        return Err(io::Error::new(io::ErrorKind::IsADirectory, "is a directory"));
    }
    if !kind.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("not a regular file ({})", describe(&kind)),
        ));
    }
    if metadata.len() > limit {
        return Err(too_large(Some(metadata.len()), limit));
    }
    Ok(())
}

fn too_large(size: Option<u64>, limit: u64) -> io::Error {
    let size = size.map_or("more".to_string(), |bytes| format!("{bytes} bytes"));
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!("the file is {size}, over the limit of {}", mib(limit)),
    )
}

/// `bytes` in MiB when that is a whole number, else in bytes.
fn mib(bytes: u64) -> String {
    if bytes.is_multiple_of(1 << 20) { format!("{} MiB", bytes >> 20) } else { format!("{bytes} bytes") }
}

#[cfg(unix)]
fn describe(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_char_device() || kind.is_block_device() {
        "a device"
    } else if kind.is_fifo() {
        "a FIFO"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn describe(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_within_the_limit_is_read_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ten.txt");
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_text(&path, 10).unwrap(), "0123456789");
        let e = read_text(&path, 9).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert_eq!(e.to_string(), "the file is 10 bytes, over the limit of 9 bytes");
    }

    /// A byte-order mark is not part of the text parsers read, and stays for writers.
    #[test]
    fn a_byte_order_mark_is_dropped_for_readers_and_kept_as_stored() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bom.frag");
        std::fs::write(&path, "\u{feff}void main() {}\r\n").unwrap();
        assert_eq!(read_text(&path, 100).unwrap(), "void main() {}\r\n");
        assert_eq!(read_text_as_stored(&path, 100).unwrap(), "\u{feff}void main() {}\r\n");
        // Only at the start: one later in the text is the user's character.
        std::fs::write(&path, "a\u{feff}").unwrap();
        assert_eq!(read_text(&path, 100).unwrap(), "a\u{feff}");
    }

    #[test]
    fn missing_files_keep_their_not_found_kind() {
        let e = read_text(Path::new("/no/such/file"), 10).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_refused_without_reading() {
        let e = read_text(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert_eq!(e.to_string(), "not a regular file (a device)");
        // Opening a FIFO without a writer would block forever.
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            assert_eq!(read_text(&fifo, 10).unwrap_err().to_string(), "not a regular file (a FIFO)");
        }
    }

    /// A file with more in it than its size said (a file that grew after the check;
    /// Linux's /proc files, which report a size of 0, are such files every time) is
    /// refused, not cut at the limit.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_file_longer_than_its_size_said_is_refused_not_cut() {
        let status = Path::new("/proc/self/status");
        assert_eq!(std::fs::metadata(status).unwrap().len(), 0, "procfs reports no size");
        let e = read_text_as_stored(status, 10).unwrap_err();
        assert_eq!(e.to_string(), "the file is more, over the limit of 10 bytes");
        assert!(read_text_as_stored(status, 1 << 20).unwrap().starts_with("Name:"));
    }
}
