//! The planner's worker threads: how many a caller may ask for, and their named pool (the CLI's
//! `--threads` / `--jobs`, the Python package's `threads=`, the dataset tasks).
//!
//! In: a thread count asked for (none: every core) and the threads' name prefix. Out: the
//! count refused with the option's name, or a rayon pool builder.

/// Worker threads per core at most: more only add switching (and each costs a stack).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// A thread count that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ThreadsError {
    /// Zero threads.
    #[error("{option} must be at least 1")]
    Zero {
        /// The option that asked (`--threads`, `threads`).
        option: String,
    },
    /// More than [`MAX_THREADS_PER_CORE`] per core.
    #[error(
        "{option} {asked} is more than {MAX_THREADS_PER_CORE} per core ({max} on this machine's {cores} cores)"
    )]
    TooMany {
        /// The option that asked.
        option: String,
        /// What it asked for.
        asked: usize,
        /// The most allowed here.
        max: usize,
        /// This machine's cores.
        cores: usize,
    },
}

/// Checks a thread count: at least 1, at most [`MAX_THREADS_PER_CORE`] × the cores, so that
/// `--threads 100000` is refused before any thread starts.
pub fn check(option: &str, value: Option<usize>) -> Result<(), ThreadsError> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let max = MAX_THREADS_PER_CORE * cores;
    match value {
        Some(0) => Err(ThreadsError::Zero { option: option.to_string() }),
        Some(asked) if asked > max => {
            Err(ThreadsError::TooMany { option: option.to_string(), asked, max, cores })
        }
        _ => Ok(()),
    }
}

/// A pool of `threads` workers (none: every core) named `{prefix}{index}`.
pub fn builder(threads: Option<usize>, prefix: &'static str) -> rayon::ThreadPoolBuilder {
    let b = rayon::ThreadPoolBuilder::new().thread_name(move |i| format!("{prefix}{i}"));
    match threads {
        Some(t) => b.num_threads(t),
        None => b,
    }
}

/// The planner's threads are named this, then their index.
pub const PLANNER_THREADS: &str = "semgrasp-plan-";
