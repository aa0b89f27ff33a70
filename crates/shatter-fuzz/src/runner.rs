//! Runs one target's cases with proptest's `TestRunner`: inputs from a fixed
//! seed, every panic caught and turned into a failure, the failing input
//! shrunk to a small one.

use std::cell::{Cell, RefCell};
use std::fmt::Debug;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Once;
use std::time::Instant;

use proptest::strategy::Strategy;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestCaseError, TestError, TestRunner};

/// A failing input: a panic (proptest's message is the panic's) or a broken
/// invariant, with the smallest input found that fails.
#[derive(Debug)]
pub struct Found {
    /// The panic message or the broken invariant.
    pub message: String,
    /// The input, as `{:#?}` writes it.
    pub input: String,
}

/// How many cases to run, from which seed, and where to put files.
pub struct Runner<'a> {
    /// The target's name, for progress lines.
    pub name: &'a str,
    /// Cases to run.
    pub cases: u32,
    /// Seed of the inputs.
    pub seed: u64,
    /// Print a line on stderr every this many cases (0: never).
    pub progress_every: u32,
    /// A directory of the target's own for temporary files.
    pub scratch: &'a Path,
}

impl Runner<'_> {
    /// Runs `test` on `cases` inputs of `strategy` and returns how many of
    /// them the readers accepted (`test` returns whether the input was read
    /// without error, or a broken invariant as `Err`); a panic is caught.
    pub fn check<S>(
        &self,
        strategy: S,
        test: impl Fn(&S::Value) -> Result<bool, String>,
    ) -> Result<u64, Found>
    where
        S: Strategy,
        S::Value: Debug,
    {
        let config = Config {
            cases: self.cases,
            failure_persistence: None,
            fork: false,
            timeout: 0,
            // A failing input is shrunk for at most this long.
            max_shrink_time: 120_000,
            max_shrink_iters: 100_000,
            rng_algorithm: RngAlgorithm::ChaCha,
            rng_seed: RngSeed::Fixed(self.seed ^ fnv1a(self.name)),
            verbose: 0,
            ..Config::default()
        };
        let mut runner = TestRunner::new(config);
        install_quiet_panic_hook();
        FUZZING.with(|f| f.set(true));
        let calls = Cell::new(0u64);
        let accepted = Cell::new(0u64);
        let started = Instant::now();
        let outcome = runner.run(&strategy, |value| {
            calls.set(calls.get() + 1);
            let n = calls.get();
            if self.progress_every > 0 && n.is_multiple_of(u64::from(self.progress_every)) {
                eprintln!(
                    "  {}: {n} cases, {:.1} s",
                    self.name,
                    started.elapsed().as_secs_f64()
                );
            }
            let read = test(&value).map_err(TestCaseError::fail)?;
            accepted.set(accepted.get() + u64::from(read));
            Ok(())
        });
        FUZZING.with(|f| f.set(false));
        let location = PANIC_AT.with(|p| p.borrow_mut().take());
        match outcome {
            Ok(()) => Ok(accepted.get()),
            Err(TestError::Fail(reason, input)) => Err(Found {
                message: match location {
                    Some(at) => format!("panicked at {at}: {}", reason.message()),
                    None => reason.message().to_string(),
                },
                input: format!("{input:#?}"),
            }),
            Err(TestError::Abort(reason)) => Err(Found {
                message: format!("the runner stopped: {}", reason.message()),
                input: String::new(),
            }),
        }
    }
}

thread_local! {
    /// Whether this thread runs cases now (its panics are expected).
    static FUZZING: Cell<bool> = const { Cell::new(false) };
    /// Where the last expected panic happened.
    static PANIC_AT: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Replaces the panic hook, once per process, with one that records where
/// a panic of a case happened instead of printing it with its backtrace
/// (thousands of times while the input is shrunk); panics of other threads
/// and outside the cases reach the previous hook.
fn install_quiet_panic_hook() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if FUZZING.with(Cell::get) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
                PANIC_AT.with(|p| *p.borrow_mut() = at);
            } else {
                previous(info);
            }
        }));
    });
}

/// FNV-1a of a name: each target draws its own inputs from the one seed.
fn fnv1a(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A directory of temporary files, removed when dropped: `shatter-fuzz-<pid>/<name>`
/// in `/dev/shm` where there is one (memory: no disk writes or discards for
/// the millions of small files), else in the system's temporary directory.
/// Targets write the same few file names over and over, not one file per case.
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// Creates (or empties) the directory of `name`.
    pub fn new(name: &str) -> std::io::Result<Scratch> {
        let shm = Path::new("/dev/shm");
        let root = if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        };
        let dir = root
            .join(format!("shatter-fuzz-{}", std::process::id()))
            .join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)?;
        Ok(Scratch { dir })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
        // The process's directory goes with its last target.
        if let Some(parent) = self.dir.parent() {
            let _ = std::fs::remove_dir(parent);
        }
    }
}

/// Writes `bytes` over the file at `path`, in place: a disk file system
/// flushes a file truncated to zero when it is closed (ext4's
/// `auto_da_alloc`), which `fs::write` would do on every case.
pub fn overwrite(path: &Path, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
    let bytes = bytes.as_ref();
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)?;
    file.write_all(bytes)?;
    file.set_len(bytes.len() as u64)
}
