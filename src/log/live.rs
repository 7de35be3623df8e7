//! A viewer sink that never holds up a run. Rerun's gRPC sink blocks the caller once a hundred
//! messages wait for the viewer, and waits forever at the end for a viewer that takes nothing (one
//! that is frozen, or was never there). This one hands messages to a thread of its own through a
//! bounded queue, drops (and counts) what does not fit while the viewer lags, and at the end gives
//! up on a viewer that has stopped taking messages.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, LogSink, SinkFlushError};

/// Messages waiting for the viewer; beyond this they are dropped until it catches up.
const QUEUE_MESSAGES: usize = 512;
/// At the end: how long the viewer may go without taking a message before it is given up on.
const CLOSE_STALL: Duration = Duration::from_millis(500);
/// At the end, with every message handed over: how long the last ones may take to leave (a
/// viewer on this machine takes them in milliseconds).
const CLOSE_FLUSH: Duration = Duration::from_secs(1);

/// What became of the messages sent to a viewer, readable after the stream is gone.
#[derive(Debug, Default)]
pub struct LiveStats {
    /// Handed to the gRPC client.
    pub delivered: AtomicUsize,
    /// Dropped because the viewer lagged `QUEUE_MESSAGES` behind.
    pub dropped: AtomicUsize,
    /// The viewer took nothing for `CLOSE_STALL` at the end (or its last messages did not leave
    /// within `CLOSE_FLUSH`): the connection was left behind unfinished.
    pub abandoned: AtomicBool,
}

enum Cmd {
    Msg(LogMsg),
    Flush(Sender<Result<(), SinkFlushError>>, Duration),
}

/// A viewer's address as `GrpcSink::new` takes it: the SDK's public signature names Rerun's
/// `ProxyUri`, which it re-exports only under `external`, so this is its one use here.
type ProxyUri = rerun::external::re_uri::ProxyUri;

/// A viewer's URL, parsed.
pub fn proxy_uri(url: &str) -> Result<ProxyUri, impl std::fmt::Display> {
    url.parse::<ProxyUri>()
}

pub struct LiveSink {
    tx: Option<Sender<Cmd>>,
    stats: Arc<LiveStats>,
    /// Disconnected when the sending thread has finished.
    done: Receiver<()>,
    /// Set by the sending thread once it is flushing its last messages.
    closing: Arc<AtomicBool>,
}

impl LiveSink {
    pub fn new(uri: ProxyUri) -> std::io::Result<(LiveSink, Arc<LiveStats>)> {
        let (tx, rx) = bounded::<Cmd>(QUEUE_MESSAGES);
        let (done_tx, done) = bounded::<()>(0);
        let stats = Arc::new(LiveStats::default());
        let closing = Arc::new(AtomicBool::new(false));
        let (thread_stats, thread_closing) = (stats.clone(), closing.clone());
        std::thread::Builder::new().name("viewer-sender".into()).spawn(move || {
            let _done = done_tx;
            let grpc = GrpcSink::new(uri);
            for cmd in rx {
                match cmd {
                    Cmd::Msg(msg) => {
                        grpc.send(msg);
                        thread_stats.delivered.fetch_add(1, Ordering::Relaxed);
                    }
                    Cmd::Flush(reply, timeout) => {
                        let _ = reply.send(grpc.flush_blocking(timeout));
                    }
                }
            }
            thread_closing.store(true, Ordering::SeqCst);
            if grpc.flush_blocking(CLOSE_FLUSH).is_ok() {
                drop(grpc);
            } else {
                // Its drop would wait for the viewer without end: leave it to the process's exit.
                thread_stats.abandoned.store(true, Ordering::SeqCst);
                std::mem::forget(grpc);
            }
        })?;
        Ok((LiveSink { tx: Some(tx), stats: stats.clone(), done, closing }, stats))
    }
}

impl LogSink for LiveSink {
    fn send(&self, msg: LogMsg) {
        let Some(tx) = &self.tx else { return };
        if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) = tx.try_send(Cmd::Msg(msg)) {
            self.stats.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Waits at most `CLOSE_FLUSH` whatever the caller asks: a flush must not hold the stream's
    /// pipeline (and the file's sink with it) for a viewer that takes nothing. Never fails: what a
    /// viewer missed is in its [`LiveStats`], and a failed flush is the file's.
    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let timeout = timeout.min(CLOSE_FLUSH);
        let Some(tx) = &self.tx else { return Ok(()) };
        let (reply, answer) = bounded(1);
        if tx.try_send(Cmd::Flush(reply, timeout)).is_ok() {
            let _ = answer.recv_timeout(timeout);
        }
        Ok(())
    }

    fn default_batcher_config(&self) -> rerun::log::ChunkBatcherConfig {
        // A viewer watching wants data as it comes.
        rerun::log::ChunkBatcherConfig::LOW_LATENCY
    }
}

impl Drop for LiveSink {
    /// Waits while the viewer takes messages; gives up once it has taken none for `CLOSE_STALL`.
    fn drop(&mut self) {
        drop(self.tx.take());
        let mut delivered = self.stats.delivered.load(Ordering::Relaxed);
        loop {
            let wait =
                if self.closing.load(Ordering::SeqCst) { CLOSE_FLUSH + CLOSE_STALL } else { CLOSE_STALL };
            match self.done.recv_timeout(wait) {
                Ok(()) | Err(RecvTimeoutError::Disconnected) => return,
                Err(RecvTimeoutError::Timeout) => {
                    let now = self.stats.delivered.load(Ordering::Relaxed);
                    let stalled = now == delivered && !self.closing.load(Ordering::SeqCst);
                    if stalled || wait > CLOSE_STALL {
                        self.stats.abandoned.store(true, Ordering::SeqCst);
                        return;
                    }
                    delivered = now;
                }
            }
        }
    }
}
