//! Input files read within a stated size: a file is measured before it is read, and only a
//! regular file is read at all (a device such as `/dev/zero` or a FIFO would never end).

use std::path::Path;

/// The largest text input mobman reads whole (a URDF, a scenario, a sweep, a trajectory, a run
/// folder's JSON): 64 MB, far beyond any robot or scenario written by hand or generated.
pub const MAX_TEXT_BYTES: u64 = 64_000_000;
/// The largest mesh file mobman reads: 1 GB.
pub const MAX_MESH_BYTES: u64 = 1_000_000_000;

/// Why an input file is not read (beside the system's own errors).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InputFileError {
    /// Something other than a regular file (a folder, a device, a FIFO, a socket).
    #[error("it is not a regular file (a folder, a device or a pipe): give the path of a file")]
    NotRegular,
    /// Larger than the limit for its kind.
    #[error(
        "it is {size} bytes, over the limit of {limit} bytes mobman reads for {what} \
         (docs/cli.md, Limits)"
    )]
    TooLarge {
        /// Its size, bytes.
        size: u64,
        /// The limit, bytes.
        limit: u64,
        /// What kind of file it was read as (`a mesh`).
        what: &'static str,
    },
    /// Not UTF-8 text.
    #[error("it is not UTF-8 text (at byte {0}): give a text file")]
    NotText(usize),
}

impl From<InputFileError> for std::io::Error {
    fn from(e: InputFileError) -> Self {
        let kind = match e {
            InputFileError::NotText(_) => std::io::ErrorKind::InvalidData,
            _ => std::io::ErrorKind::InvalidInput,
        };
        std::io::Error::new(kind, e)
    }
}

/// Checks that `path` is a regular file (a link to one is followed: the user named it) of at
/// most `limit` bytes; returns its size. A missing file is the system's `NotFound` error.
pub fn check(path: &Path, limit: u64, what: &'static str) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(InputFileError::NotRegular.into());
    }
    if meta.len() > limit {
        return Err(InputFileError::TooLarge {
            size: meta.len(),
            limit,
            what,
        }
        .into());
    }
    Ok(meta.len())
}

/// Reads the text of `path` after [`check`]ing it, and never more than `limit` bytes even if
/// the file grows meanwhile: `std::fs::read_to_string` with a bound.
pub fn read_text(path: &Path, limit: u64, what: &'static str) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path, limit, what)?)
        .map_err(|e| InputFileError::NotText(e.utf8_error().valid_up_to()).into())
}

/// The bytes of `path` after [`check`]ing it, never more than `limit`.
pub fn read_bytes(path: &Path, limit: u64, what: &'static str) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    check(path, limit, what)?;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(InputFileError::TooLarge {
            size: bytes.len() as u64,
            limit,
            what,
        }
        .into());
    }
    Ok(bytes)
}

/// [`read_text`] of a text input of up to [`MAX_TEXT_BYTES`].
pub fn read_input(path: &Path, what: &'static str) -> std::io::Result<String> {
    read_text(path, MAX_TEXT_BYTES, what)
}

/// A digest (a SHA-256, say) as lowercase hexadecimal digits, two per byte: how mobman records
/// the hashes of files, scenarios and values.
pub fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_folders_missing_and_large_files_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let message = |p: &Path, limit| read_text(p, limit, "a test").unwrap_err().to_string();
        assert!(message(Path::new("/dev/zero"), 10).contains("not a regular file"));
        assert!(message(dir.path(), 10).contains("not a regular file"));
        let missing = read_text(&dir.path().join("none"), 10, "a test").unwrap_err();
        assert_eq!(missing.kind(), std::io::ErrorKind::NotFound);
        let file = dir.path().join("big.txt");
        std::fs::write(&file, "x".repeat(11)).unwrap();
        assert!(message(&file, 10).contains("11 bytes, over the limit of 10"));
        assert_eq!(read_text(&file, 11, "a test").unwrap(), "x".repeat(11));
        std::fs::write(&file, [0xff, 0xfe]).unwrap();
        assert!(read_text(&file, 11, "a test")
            .unwrap_err()
            .to_string()
            .contains("UTF-8"));
    }
}
