//! The background planner: a named thread that reruns the grasp search whenever it is asked,
//! after a debounce, on a pool that leaves one core to the UI. Its threads run at a lower
//! scheduling priority ([`lower_priority`]), so the UI and the software rasteriser's own
//! threads win the cores they share with it.
//!
//! In: [`PlanRequest`]s through a bounded channel; each bumps a shared generation counter,
//! which cancels the run in progress (the planner's [`CancelToken`] watches that counter).
//! Out: [`WorkerEvent`]s through a bounded channel, each tagged with its generation, and a
//! wake-up call after each so the UI repaints. Requests that arrive within the debounce of
//! each other collapse into the last.

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, bounded};
use semgrasp_core::grasp::planner::{
    CancelToken, PlanEvent, PlanHand, PlanObject, PlanOptions, PlanResult, Problem, plan,
};
use semgrasp_core::semantics::annotation::Annotation;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// One search to run.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// The object (its superquadrics computed once, when it was opened).
    pub object: Arc<PlanObject>,
    /// The hands.
    pub hands: Vec<PlanHand>,
    /// The teacher's primitives.
    pub annotations: Vec<Annotation>,
    /// Planner options.
    pub options: PlanOptions,
}

/// What the worker reports.
#[derive(Debug, Clone)]
pub enum WorkerEvent {
    /// Generation `0` started, `1` seconds after its request (debounce included).
    Started(u64, f64),
    /// A planner event of a generation.
    Plan(u64, PlanEvent),
    /// A generation finished (not cancelled).
    Finished(u64, Arc<PlanResult>),
    /// A generation was cancelled by a newer one.
    Cancelled(u64),
    /// A generation failed.
    Failed(u64, String),
}

impl WorkerEvent {
    /// Its generation.
    pub fn generation(&self) -> u64 {
        match self {
            WorkerEvent::Started(g, _)
            | WorkerEvent::Plan(g, _)
            | WorkerEvent::Finished(g, _)
            | WorkerEvent::Cancelled(g)
            | WorkerEvent::Failed(g, _) => *g,
        }
    }
}

/// How the UI is woken.
pub type Wake = Arc<dyn Fn() + Send + Sync>;

/// The planner threads' priority on the crate's 0..=99 scale, which it maps linearly onto the
/// niceness range 19..=-20 on Linux: 14 is niceness 13. Where the UI's frame and a software
/// rasteriser's worker threads compete with the planner for a core, the scheduler gives them
/// almost all of it (CFS weights 1024 against 56), and the planner still advances while the
/// UI renders continuously. Measured with bench `app` on lavapipe (two cores; planning frame
/// time over idle, slowest edit to first grasps drawn): niceness 0 gave 1.31–1.78×; 3 gave
/// 1.23× and 218 ms; 10 gave 1.11–1.44× and 253 ms; 13 gave 1.07–1.12× and 254 ms; 15 gave
/// 0.91–1.60× and 351 ms; 19 gave 0.94× and 313 ms.
const PLANNER_PRIORITY: u8 = 14;

/// Lowers the calling thread to `PLANNER_PRIORITY` (niceness 13). Lowering needs no
/// privilege; where the platform refuses, the thread keeps its priority (the UI then shares the
/// core, and is only slower).
pub fn lower_priority() {
    use thread_priority::{ThreadPriority, ThreadPriorityValue, set_current_thread_priority};
    if let Ok(v) = ThreadPriorityValue::try_from(PLANNER_PRIORITY) {
        let _ = set_current_thread_priority(ThreadPriority::Crossplatform(v));
    }
}

/// The handle the UI keeps.
pub struct PlannerWorker {
    requests: Option<Sender<(u64, Instant, PlanRequest)>>,
    events: Receiver<WorkerEvent>,
    counter: Arc<AtomicU64>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for PlannerWorker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PlannerWorker(generation {})", self.counter.load(Ordering::SeqCst))
    }
}

/// The debounce the app uses: edits within it collapse into one replan.
pub const DEBOUNCE: Duration = Duration::from_millis(50);

impl PlannerWorker {
    /// Starts the worker thread (`semgrasp-planner`) with a pool of `threads` planner threads.
    pub fn spawn(wake: Wake, debounce: Duration, threads: usize) -> std::io::Result<PlannerWorker> {
        let (req_tx, req_rx) = bounded::<(u64, Instant, PlanRequest)>(16);
        let (ev_tx, ev_rx) = bounded::<WorkerEvent>(4096);
        let counter = Arc::new(AtomicU64::new(0));
        let shared = counter.clone();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .thread_name(|i| format!("semgrasp-plan-{i}"))
            .start_handler(|_| lower_priority())
            .build()
            .map_err(std::io::Error::other)?;
        let thread = std::thread::Builder::new().name("semgrasp-planner".into()).spawn(move || {
            lower_priority();
            run(req_rx, ev_tx, shared, pool, wake, debounce)
        })?;
        Ok(PlannerWorker { requests: Some(req_tx), events: ev_rx, counter, thread: Some(thread) })
    }

    /// Threads to plan with: all cores but one (at least one).
    pub fn default_threads() -> usize {
        std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
    }

    /// Asks for a new search; the one in progress is cancelled. Returns its generation.
    pub fn submit(&self, request: PlanRequest) -> u64 {
        let generation = self.counter.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(tx) = &self.requests {
            // The worker drains requests as they come; a full queue means it is gone.
            let _ = tx.try_send((generation, Instant::now(), request));
        }
        generation
    }

    /// Cancels the search in progress without starting another.
    pub fn cancel(&self) -> u64 {
        self.counter.fetch_add(1, Ordering::SeqCst) + 1
    }

    /// The newest generation asked for.
    pub fn generation(&self) -> u64 {
        self.counter.load(Ordering::SeqCst)
    }

    /// Events that arrived since the last call.
    pub fn poll(&self) -> Vec<WorkerEvent> {
        self.events.try_iter().collect()
    }
}

impl Drop for PlannerWorker {
    fn drop(&mut self) {
        self.cancel();
        self.requests = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(
    requests: Receiver<(u64, Instant, PlanRequest)>,
    events: Sender<WorkerEvent>,
    counter: Arc<AtomicU64>,
    pool: rayon::ThreadPool,
    wake: Wake,
    debounce: Duration,
) {
    let send = |e: WorkerEvent| {
        let ok = events.send(e).is_ok();
        wake();
        ok
    };
    while let Ok(mut pending) = requests.recv() {
        // Debounce: keep taking newer requests until none comes for `debounce`.
        loop {
            match requests.recv_timeout(debounce) {
                Ok(newer) => pending = newer,
                Err(RecvTimeoutError::Timeout) => break,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
        let (generation, asked, request) = pending;
        if counter.load(Ordering::SeqCst) != generation {
            continue;
        }
        let token = CancelToken::for_generation(counter.clone(), generation);
        if !send(WorkerEvent::Started(generation, asked.elapsed().as_secs_f64())) {
            return;
        }
        let problem = Problem {
            object: &request.object,
            hands: &request.hands,
            annotations: &request.annotations,
            options: request.options.clone(),
        };
        let mut alive = true;
        let result = pool.install(|| {
            plan(&problem, &token, |e| {
                if alive && !token.is_cancelled() {
                    alive = send(WorkerEvent::Plan(generation, e));
                }
            })
        });
        let last = match result {
            Ok(r) if r.cancelled || token.is_cancelled() => WorkerEvent::Cancelled(generation),
            Ok(r) => WorkerEvent::Finished(generation, Arc::new(r)),
            Err(e) => WorkerEvent::Failed(generation, e.to_string()),
        };
        if !alive || !send(last) {
            return;
        }
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    /// The niceness of each thread of this process whose name starts with `prefix`, read from
    /// `/proc` (field 19 of `stat`), independently of the crate that set it.
    fn niceness(prefix: &str) -> Vec<i64> {
        let mut out = Vec::new();
        for task in std::fs::read_dir("/proc/self/task").unwrap() {
            let dir = task.unwrap().path();
            let Ok(comm) = std::fs::read_to_string(dir.join("comm")) else { continue };
            if !comm.trim_end().starts_with(prefix) {
                continue;
            }
            out.push(nice_in(&dir.join("stat")));
        }
        out
    }

    /// The niceness in a `/proc` `stat` file (field 19; the fields after the parenthesised
    /// name start at field 3).
    fn nice_in(stat: &std::path::Path) -> i64 {
        let stat = std::fs::read_to_string(stat).unwrap();
        let rest = &stat[stat.rfind(')').unwrap() + 2..];
        rest.split(' ').nth(16).unwrap().parse().unwrap()
    }

    #[test]
    fn planner_threads_run_at_niceness_13() {
        // A process started at a niceness above 13 cannot go back down without privilege.
        let own = nice_in("/proc/thread-self/stat".as_ref());
        let want = own.max(13);
        let worker = PlannerWorker::spawn(Arc::new(|| {}), DEBOUNCE, 2).unwrap();
        let t = Instant::now();
        let mut seen = (Vec::new(), Vec::new());
        while t.elapsed() < Duration::from_secs(5) {
            seen = (niceness("semgrasp-plan-"), niceness("semgrasp-planne"));
            if seen.0.len() == 2 && seen.0.iter().chain(&seen.1).all(|&n| n == want) && seen.1.len() == 1 {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(seen.0, vec![want, want], "pool threads' niceness");
        assert_eq!(seen.1, vec![want], "worker thread's niceness");
        // The calling (UI) thread keeps its own.
        assert_eq!(nice_in("/proc/thread-self/stat".as_ref()), own);
        drop(worker);
    }
}
