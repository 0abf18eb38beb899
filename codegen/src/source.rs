//! Reading input files with a bound on what is read, not on what the file system reports.
//!
//! A size from `metadata` is no bound: `/dev/zero`, a FIFO or `/proc` files report 0 (or
//! nothing) and then deliver without end. Every reader of a model or motion file goes through
//! [`read_to_string`] (or [`BoundedReader`] when it streams), which reads at most `limit + 1`
//! bytes and fails past `limit`, so memory never exceeds the limit whatever the path names.

use std::fmt;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// Largest model file read, bytes (real models are a few kB; the model parser's own limit, 1 MiB,
/// is checked again on the text).
pub const MAX_MODEL_BYTES: u64 = 1 << 20;

/// Why an input file could not be read.
#[derive(Debug)]
pub enum SourceError {
    /// Opening or reading failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        error: io::Error,
    },
    /// More than `limit` bytes could be read.
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit, bytes.
        limit: u64,
    },
    /// The bytes are not UTF-8.
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// Byte offset of the first invalid byte.
        offset: usize,
    },
}

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SourceError::Io { path, error } => write!(f, "cannot read {}: {error}", path.display()),
            SourceError::TooLarge { path, limit } => write!(
                f,
                "{} is larger than {} (read up to the limit and stopped; a special file such as \
                 /dev/zero or a FIFO never ends)",
                path.display(),
                human(*limit)
            ),
            SourceError::NotUtf8 { path, offset } => {
                write!(f, "{} is not UTF-8 text (invalid byte at offset {offset})", path.display())
            }
        }
    }
}

impl std::error::Error for SourceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SourceError::Io { error, .. } => Some(error),
            _ => None,
        }
    }
}

impl SourceError {
    /// What went wrong without the file's name (for messages that name the file elsewhere).
    pub fn reason(&self) -> String {
        match self {
            SourceError::Io { error, .. } => error.to_string(),
            SourceError::TooLarge { limit, .. } => format!(
                "larger than {} (read up to the limit and stopped; a special file such as /dev/zero \
                 or a FIFO never ends)",
                human(*limit)
            ),
            SourceError::NotUtf8 { offset, .. } => {
                format!("not UTF-8 text (invalid byte at offset {offset})")
            }
        }
    }
}

/// `1 MiB`, `256 MiB`, or bytes.
fn human(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes.is_multiple_of(1 << 20) {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}

/// Reads the whole of `path` as UTF-8 text, at most `limit` bytes: `limit + 1` are read at most,
/// and one byte past the limit is [`SourceError::TooLarge`].
pub fn read_to_string(path: &Path, limit: u64) -> Result<String, SourceError> {
    let io = |error| SourceError::Io { path: path.to_path_buf(), error };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    // `take` bounds the read itself; `read_to_end` grows the buffer only as data arrives.
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(SourceError::TooLarge { path: path.to_path_buf(), limit });
    }
    String::from_utf8(bytes)
        .map_err(|e| SourceError::NotUtf8 { path: path.to_path_buf(), offset: e.utf8_error().valid_up_to() })
}

/// A reader that delivers at most `limit` bytes of an inner reader and then fails with
/// [`io::ErrorKind::FileTooLarge`]-like `InvalidData` naming the limit, for streaming parsers
/// (memory proportional to what they keep, not to the file).
pub struct BoundedReader<R> {
    inner: R,
    left: u64,
    limit: u64,
}

impl<R: Read> BoundedReader<R> {
    /// Wraps `inner`, allowing `limit` bytes.
    pub fn new(inner: R, limit: u64) -> Self {
        BoundedReader { inner, left: limit, limit }
    }
}

impl BoundedReader<std::fs::File> {
    /// Opens `path` for a bounded read.
    pub fn open(path: &Path, limit: u64) -> Result<Self, SourceError> {
        let file =
            std::fs::File::open(path).map_err(|error| SourceError::Io { path: path.to_path_buf(), error })?;
        Ok(BoundedReader::new(file, limit))
    }
}

impl<R: Read> Read for BoundedReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.left == 0 {
            // One byte more decides: the file may end exactly at the limit.
            let mut probe = [0u8; 1];
            return match self.inner.read(&mut probe)? {
                0 => Ok(0),
                _ => Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!("larger than {} (read up to the limit and stopped)", human(self.limit)),
                )),
            };
        }
        let max = buf.len().min(usize::try_from(self.left).unwrap_or(usize::MAX));
        let n = self.inner.read(&mut buf[..max])?;
        self.left -= n as u64;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dev_zero_is_refused_after_reading_one_byte_past_the_limit() {
        let e = read_to_string(Path::new("/dev/zero"), 1000).unwrap_err();
        assert!(matches!(e, SourceError::TooLarge { limit: 1000, .. }), "{e}");
        assert!(e.to_string().contains("/dev/zero is larger than 1000 bytes"), "{e}");
    }

    #[test]
    fn a_file_of_exactly_the_limit_is_read_and_one_byte_more_is_not() {
        let dir = std::env::temp_dir().join(format!("vdcgen-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.txt");
        std::fs::write(&p, "abcd").unwrap();
        assert_eq!(read_to_string(&p, 4).unwrap(), "abcd");
        assert!(matches!(read_to_string(&p, 3), Err(SourceError::TooLarge { .. })));
        let mut s = String::new();
        BoundedReader::open(&p, 4).unwrap().read_to_string(&mut s).unwrap();
        assert_eq!(s, "abcd");
        let mut s = String::new();
        let e = BoundedReader::open(&p, 3).unwrap().read_to_string(&mut s).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_streaming_read_of_dev_zero_stops_at_the_limit() {
        let mut r = BoundedReader::open(Path::new("/dev/zero"), 1 << 16).unwrap();
        let mut sink = Vec::new();
        assert!(r.read_to_end(&mut sink).is_err());
        assert_eq!(sink.len(), 1 << 16);
    }

    #[test]
    fn invalid_utf8_is_located() {
        let dir = std::env::temp_dir().join(format!("vdcgen-source-utf8-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.txt");
        std::fs::write(&p, b"ab\xffcd").unwrap();
        assert!(matches!(read_to_string(&p, 100), Err(SourceError::NotUtf8 { offset: 2, .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
