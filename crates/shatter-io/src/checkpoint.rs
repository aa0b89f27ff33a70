//! Checkpoint files: the complete state of a run, to resume it
//! (docs/architecture.md, "Checkpoints").
//!
//! # Format (version 1)
//! A checkpoint is one file, all integers little-endian:
//!
//! | offset | bytes | content |
//! |-------:|------:|---------|
//! | 0 | 8 | magic `SHATCKPT` |
//! | 8 | 4 | format version (u32), [`FORMAT_VERSION`] |
//! | 12 | 4 | reserved, 0 |
//! | 16 | 8 | payload length n (u64) |
//! | 24 | 32 | SHA-256 of the payload |
//! | 56 | n | payload |
//!
//! The payload is the [postcard] encoding (version 1 wire format: varint
//! integers, IEEE-754 floats as little-endian bytes, so the same on every
//! platform) of the driver's record, whose first field is the experiment's
//! name. A file is written to a temporary name, synced and renamed over
//! `checkpoint.bin`; the one before is kept as `checkpoint.prev.bin`.
//!
//! [postcard]: https://postcard.jamesmunns.com/wire-format

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};

use crate::rundir::write_atomic;

/// The checkpoint format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
/// The first bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"SHATCKPT";
/// The newest checkpoint of a run directory.
pub const LATEST: &str = "checkpoint.bin";
/// The one before it.
pub const PREVIOUS: &str = "checkpoint.prev.bin";
const HEADER_LEN: usize = 56;

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint in the directory.
    #[error("{}: no {LATEST} nor {PREVIOUS} (the run was not started with --checkpoint-interval, or was not interrupted)", .0.display())]
    Missing(PathBuf),
    /// The file is not a whole, valid checkpoint.
    #[error("{}: not a valid checkpoint: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Every checkpoint of the directory is corrupt.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    AllCorrupt(Vec<CheckpointError>),
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

impl CheckpointError {
    /// A payload that does not decode.
    pub fn corrupt(path: &Path, reason: impl ToString) -> CheckpointError {
        CheckpointError::Corrupt {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }
}

/// The postcard encoding of `value`.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    postcard::to_stdvec(value).expect("the run state is serialisable")
}

/// Decodes a whole payload.
pub fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, postcard::Error> {
    postcard::from_bytes(payload)
}

/// Decodes the first fields of a payload (e.g. the experiment's name),
/// ignoring the rest.
pub fn decode_head<T: DeserializeOwned>(payload: &[u8]) -> Result<T, postcard::Error> {
    postcard::take_from_bytes(payload).map(|(head, _)| head)
}

/// The bytes of a checkpoint file holding `payload`.
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&Sha256::digest(payload));
    out.extend_from_slice(payload);
    out
}

/// The payload of the bytes of a checkpoint file, checked.
pub fn unframe<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a [u8], CheckpointError> {
    let corrupt = |reason: String| CheckpointError::corrupt(path, reason);
    if bytes.len() < HEADER_LEN {
        return Err(corrupt(format!(
            "{} bytes, shorter than the {HEADER_LEN}-byte header (truncated)",
            bytes.len()
        )));
    }
    if &bytes[..8] != MAGIC {
        return Err(corrupt("it does not start with SHATCKPT".into()));
    }
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let version = word(8);
    if version != FORMAT_VERSION {
        return Err(corrupt(format!(
            "format version {version}, but this shatter reads version {FORMAT_VERSION}"
        )));
    }
    let len = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != len {
        return Err(corrupt(format!(
            "the header announces {len} bytes of state, the file holds {} (truncated or appended to)",
            payload.len()
        )));
    }
    if Sha256::digest(payload).as_slice() != &bytes[24..56] {
        return Err(corrupt(
            "the checksum does not match (the file was damaged)".into(),
        ));
    }
    Ok(payload)
}

/// Writes `payload` as the newest checkpoint of `dir`, keeping the one
/// before as [`PREVIOUS`].
pub fn save(dir: &Path, payload: &[u8]) -> io::Result<()> {
    let latest = dir.join(LATEST);
    if latest.exists() {
        fs::rename(&latest, dir.join(PREVIOUS))?;
    }
    write_atomic(&latest, &frame(payload))
}

/// The newest valid checkpoint of `dir`: its path and payload. A corrupt
/// newest one falls back to the one before, with a warning on stderr.
pub fn load(dir: &Path) -> Result<(PathBuf, Vec<u8>), CheckpointError> {
    let mut errors = Vec::new();
    for name in [LATEST, PREVIOUS] {
        let path = dir.join(name);
        let bytes = match fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
            Err(source) => return Err(CheckpointError::Io { path, source }),
        };
        match unframe(&bytes, &path) {
            Ok(payload) => {
                for e in &errors {
                    eprintln!("warning: {e}; using {}", path.display());
                }
                return Ok((path, payload.to_vec()));
            }
            Err(e) => errors.push(e),
        }
    }
    match errors.len() {
        0 => Err(CheckpointError::Missing(dir.to_path_buf())),
        1 => Err(errors.remove(0)),
        _ => Err(CheckpointError::AllCorrupt(errors)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_reads_back() {
        let payload = encode(&("impact".to_string(), 3u64, [1.5f64, f64::NAN]));
        let bytes = frame(&payload);
        assert_eq!(&bytes[..8], b"SHATCKPT");
        assert_eq!(bytes.len(), 56 + payload.len());
        let back = unframe(&bytes, Path::new("c")).unwrap();
        let (name, n, x): (String, u64, [f64; 2]) = decode(back).unwrap();
        assert_eq!((name.as_str(), n, x[0]), ("impact", 3, 1.5));
        assert!(x[1].is_nan());
        let head: String = decode_head(back).unwrap();
        assert_eq!(head, "impact");
    }

    #[test]
    fn damage_is_refused() {
        let bytes = frame(&encode(&vec![7u32; 100]));
        let path = Path::new("run/checkpoint.bin");
        let truncated = unframe(&bytes[..bytes.len() - 1], path).unwrap_err();
        assert!(truncated.to_string().contains("truncated"), "{truncated}");
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 1;
        let e = unframe(&flipped, path).unwrap_err().to_string();
        assert!(
            e.contains("checksum") && e.contains("run/checkpoint.bin"),
            "{e}"
        );
        let e = unframe(b"short", path).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let mut other = bytes;
        other[8] = 9;
        assert!(
            unframe(&other, path)
                .unwrap_err()
                .to_string()
                .contains("version 9")
        );
    }

    #[test]
    fn the_previous_checkpoint_is_kept_and_used_when_the_newest_is_damaged() {
        let dir = std::env::temp_dir().join(format!("shatter-ckpt-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        assert!(matches!(load(&dir), Err(CheckpointError::Missing(_))));
        save(&dir, b"first").unwrap();
        save(&dir, b"second").unwrap();
        assert_eq!(load(&dir).unwrap().1, b"second");
        fs::write(dir.join(LATEST), b"SHATCKPT garbage").unwrap();
        let (path, payload) = load(&dir).unwrap();
        assert_eq!(
            (path.file_name().unwrap(), payload.as_slice()),
            (PREVIOUS.as_ref(), &b"first"[..])
        );
        fs::write(dir.join(PREVIOUS), b"").unwrap();
        assert!(matches!(load(&dir), Err(CheckpointError::AllCorrupt(_))));
        fs::remove_dir_all(&dir).unwrap();
    }
}
