//! The run directory: the contract between the engine and the measurements
//! (README, "The run directory"; docs/architecture.md).
//!
//! Two promises: a bad output directory is refused before anything is written,
//! and nothing already written is lost when a run is interrupted. Whole files
//! (JSON, VTK, `.pvd`) are replaced atomically with [`write_atomic`]; tables
//! ([`CsvTable`]) are append-only and flushed row by row.

use std::fmt::Write as _;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;

/// Why an output directory cannot be used. Every variant is a user error: the
/// CLI reports it and exits with status 2.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The directory exists, holds files, and `force` was not given.
    #[error(
        "output directory {} exists and is not empty; use --force to overwrite or choose another --out",
        .0.display()
    )]
    NotEmpty(PathBuf),
    /// The path exists but is a file or something else, not a directory.
    #[error("output path {} exists and is not a directory; choose another --out", .0.display())]
    NotADirectory(PathBuf),
    /// `force` was given for a directory that must never be emptied.
    #[error("refusing to empty {} with --force: {reason}; choose another --out", path.display())]
    RefuseToClear {
        /// The directory.
        path: PathBuf,
        /// Why it is protected.
        reason: &'static str,
    },
    /// The directory could not be created, read or emptied.
    #[error("cannot prepare output directory {}: {source}", path.display())]
    Io {
        /// The path that failed.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

/// An output directory, checked and ready to be written to.
#[derive(Clone, Debug)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// Creates `path` (and its parents) or accepts it if it exists and is empty.
    ///
    /// A non-empty directory is refused with [`RunDirError::NotEmpty`] unless
    /// `force`, in which case its contents are removed first. Nothing is written
    /// when an error is returned.
    pub fn create(path: &Path, force: bool) -> Result<RunDir, RunDirError> {
        let io_error = |source| RunDirError::Io {
            path: path.to_path_buf(),
            source,
        };
        match fs::metadata(path) {
            Ok(meta) if !meta.is_dir() => return Err(RunDirError::NotADirectory(path.into())),
            Ok(_) => {
                let is_empty = fs::read_dir(path).map_err(io_error)?.next().is_none();
                if !is_empty {
                    if !force {
                        return Err(RunDirError::NotEmpty(path.into()));
                    }
                    refuse_protected(path)?;
                    remove_contents(path).map_err(io_error)?;
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir_all(path).map_err(io_error)?;
            }
            Err(e) => return Err(io_error(e)),
        }
        Ok(RunDir {
            root: path.to_path_buf(),
        })
    }

    /// An existing run directory, to continue writing to (`shatter resume`).
    pub fn open(path: &Path) -> Result<RunDir, RunDirError> {
        match fs::metadata(path) {
            Ok(meta) if meta.is_dir() => Ok(RunDir {
                root: path.to_path_buf(),
            }),
            Ok(_) => Err(RunDirError::NotADirectory(path.into())),
            Err(source) => Err(RunDirError::Io {
                path: path.to_path_buf(),
                source,
            }),
        }
    }

    /// The directory itself.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Path of a file in the run directory, e.g. `path("summary.json")`.
    pub fn path(&self, name: impl AsRef<Path>) -> PathBuf {
        self.root.join(name)
    }

    /// Creates (if needed) and returns a subdirectory, e.g. `subdir("vtk")`.
    pub fn subdir(&self, name: impl AsRef<Path>) -> io::Result<PathBuf> {
        let dir = self.root.join(name);
        fs::create_dir_all(&dir)?;
        Ok(dir)
    }
}

/// `--force` empties a directory; these would be disasters, not typos to forgive.
fn refuse_protected(path: &Path) -> Result<(), RunDirError> {
    let canonical = fs::canonicalize(path).map_err(|source| RunDirError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let refuse = |reason| RunDirError::RefuseToClear {
        path: path.to_path_buf(),
        reason,
    };
    if canonical.parent().is_none() {
        return Err(refuse("it is the filesystem root"));
    }
    let home = std::env::var_os("HOME").and_then(|h| fs::canonicalize(h).ok());
    if home.as_deref() == Some(canonical.as_path()) {
        return Err(refuse("it is the home directory"));
    }
    let cwd = std::env::current_dir().and_then(fs::canonicalize);
    if cwd.is_ok_and(|cwd| cwd.starts_with(&canonical)) {
        return Err(refuse("it contains the current directory"));
    }
    Ok(())
}

/// Removes everything inside `dir` without following symbolic links.
fn remove_contents(dir: &Path) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_dir() {
            fs::remove_dir_all(entry.path())?;
        } else {
            fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

/// Replaces `path` with `bytes` atomically: the data go to a temporary file in
/// the same directory, which is synced and then renamed over `path`. A reader,
/// or a run killed midway, sees the old file or the new one, never a mix.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    // Distinct temporary names let several threads write files at once.
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let with_path = |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", path.display()));
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} does not name a file", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let tmp = dir.join(format!(
        ".{}.{}-{}.tmp",
        file_name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let written = (|| {
        let mut file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(with_path(e));
    }
    // Makes the rename itself durable; some filesystems cannot sync a
    // directory, and the data are already safe, so failure is ignored.
    if let Ok(dir) = File::open(dir) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// Writes `value` as pretty-printed JSON (with a final newline), atomically.
pub fn write_json(path: &Path, value: &impl Serialize) -> io::Result<()> {
    let mut bytes = serde_json::to_vec_pretty(value)?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

/// Appends the shortest decimal text that parses back to exactly `x`.
///
/// Deterministic, so tables are byte-identical across runs. Like Python's
/// `repr`, it uses an exponent outside `1e-4 <= |x| < 1e16` (`1.5e-7`,
/// `2e20`) and always shows a float as one (`3.0`, not `3`), so pandas infers
/// a float column. Non-finite values are `NaN`, `inf` and `-inf`.
pub fn format_f64(x: f64, out: &mut String) {
    let magnitude = x.abs();
    if x.is_finite() && x != 0.0 && !(1e-4..1e16).contains(&magnitude) {
        let _ = write!(out, "{x:e}");
    } else {
        let start = out.len();
        let _ = write!(out, "{x}");
        if x.is_finite() && !out[start..].contains('.') {
            out.push_str(".0");
        }
    }
}

/// One value in a [`CsvTable`] row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field<'a> {
    /// A float, written by [`format_f64`].
    F64(f64),
    /// A signed integer.
    I64(i64),
    /// An unsigned integer.
    U64(u64),
    /// `true` or `false`, which pandas reads as booleans.
    Bool(bool),
    /// Text, quoted only where CSV needs it.
    Str(&'a str),
}

impl From<f64> for Field<'_> {
    fn from(x: f64) -> Self {
        Field::F64(x)
    }
}

impl From<i64> for Field<'_> {
    fn from(x: i64) -> Self {
        Field::I64(x)
    }
}

impl From<i32> for Field<'_> {
    fn from(x: i32) -> Self {
        Field::I64(x.into())
    }
}

impl From<u64> for Field<'_> {
    fn from(x: u64) -> Self {
        Field::U64(x)
    }
}

impl From<u32> for Field<'_> {
    fn from(x: u32) -> Self {
        Field::U64(x.into())
    }
}

impl From<usize> for Field<'_> {
    fn from(x: usize) -> Self {
        Field::U64(x as u64)
    }
}

impl From<bool> for Field<'_> {
    fn from(x: bool) -> Self {
        Field::Bool(x)
    }
}

impl<'a> From<&'a str> for Field<'a> {
    fn from(x: &'a str) -> Self {
        Field::Str(x)
    }
}

/// An append-only CSV table (`breaks.csv`, `timeseries.csv`, …) in the plain
/// form pandas reads with `pd.read_csv(path)`: a header row, commas, `\n` line
/// ends, no index column, no padding.
///
/// Every row is handed to the operating system as soon as it is written, so a
/// run that is killed keeps every completed row (one `write` call per row, a
/// few microseconds).
#[derive(Debug)]
pub struct CsvTable {
    writer: csv::Writer<Counted>,
    path: PathBuf,
    columns: usize,
    text: String,
}

impl CsvTable {
    /// Creates (or truncates) `path` and writes the header row.
    pub fn create(path: &Path, header: &[&str]) -> io::Result<CsvTable> {
        let file = File::create(path)
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        let mut table = CsvTable::on(file, 0, path, header.len());
        table.write_record(header)?;
        Ok(table)
    }

    /// Opens an existing table of `columns` columns to append after its first
    /// `len` bytes (what a checkpoint recorded), dropping anything after them.
    /// A file shorter than `len` is refused: it is not the table the
    /// checkpoint saw.
    pub fn resume(path: &Path, columns: usize, len: u64) -> io::Result<CsvTable> {
        let with_path = |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", path.display()));
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(with_path)?;
        let found = file.metadata().map_err(with_path)?.len();
        if found < len {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: {found} bytes, but the checkpoint recorded {len}; the run directory was changed after the checkpoint",
                    path.display()
                ),
            ));
        }
        file.set_len(len).map_err(with_path)?;
        let mut file = file;
        io::Seek::seek(&mut file, io::SeekFrom::Start(len)).map_err(with_path)?;
        Ok(CsvTable::on(file, len, path, columns))
    }

    fn on(file: File, written: u64, path: &Path, columns: usize) -> CsvTable {
        let writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Counted { file, written });
        CsvTable {
            writer,
            path: path.to_path_buf(),
            columns,
            text: String::new(),
        }
    }

    /// Bytes handed to the operating system so far, the header included
    /// (rows are, one by one).
    pub fn len(&self) -> u64 {
        self.writer.get_ref().written
    }

    /// Whether not even a header was written.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Path of the table.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one row of typed values and flushes it.
    pub fn row(&mut self, fields: &[Field]) -> io::Result<()> {
        self.check_len(fields.len())?;
        for field in fields {
            self.field(*field)?;
        }
        self.end_row()
    }

    /// Appends one value to the row being written (see [`CsvTable::end_row`]);
    /// for row types whose length is fixed by the header.
    pub fn field(&mut self, field: Field<'_>) -> io::Result<()> {
        self.text.clear();
        match field {
            Field::F64(x) => format_f64(x, &mut self.text),
            Field::I64(x) => {
                let _ = write!(self.text, "{x}");
            }
            Field::U64(x) => {
                let _ = write!(self.text, "{x}");
            }
            Field::Bool(x) => {
                let _ = write!(self.text, "{x}");
            }
            Field::Str(x) => self.text.push_str(x),
        }
        self.writer.write_field(&self.text)?;
        Ok(())
    }

    /// Appends one row of already formatted fields and flushes it.
    pub fn write_record<I, T>(&mut self, record: I) -> io::Result<()>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let fields: Vec<T> = record.into_iter().collect();
        self.check_len(fields.len())?;
        for field in &fields {
            self.writer.write_field(field)?;
        }
        self.end_row()
    }

    /// Hands buffered rows to the operating system (rows already are, one by one).
    pub fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }

    /// Flushes and syncs the table to disk at the end of a run.
    pub fn finish(mut self) -> io::Result<()> {
        self.writer.flush()?;
        self.writer.get_ref().file.sync_all()
    }

    /// Checked before writing, so a bad row never leaves half a line behind.
    fn check_len(&self, len: usize) -> io::Result<()> {
        if len == self.columns {
            return Ok(());
        }
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{}: row has {len} fields but the header has {}",
                self.path.display(),
                self.columns
            ),
        ))
    }

    /// Ends the row of [`CsvTable::field`] calls and flushes it.
    pub fn end_row(&mut self) -> io::Result<()> {
        self.writer.write_record(None::<&[u8]>)?;
        self.writer.flush()
    }
}

/// A file that counts the bytes written to it.
#[derive(Debug)]
struct Counted {
    file: File,
    written: u64,
}

impl io::Write for Counted {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}
