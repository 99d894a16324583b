//! The live view: the loop's records served over Foxglove's WebSocket protocol while the run
//! goes, so the Foxglove app shows the cell and the contact force live (`--live-view [ADDR]`).
//!
//! The channels are the recorder's (same topics, schemas and encoding as the MCAP log),
//! served by the `foxglove` crate's server in its own context. The control task only hands each
//! record (a small `Copy` value) to a bounded queue, dropping it when the queue is full; a worker
//! thread encodes and logs it, and the server sends to each client through its own bounded queue,
//! dropping for a slow client. `/wrench/raw` goes out at 1 kHz (every 8th 8 kHz sample, each in a
//! batch of one): a viewer does not need the rest and the log keeps every sample.

use std::net::SocketAddr;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::Arc;
use std::time::{Duration, Instant};

use cellctl_runtime::cell::Scene;
use cellctl_runtime::record::{LogEncoder, Record, RecordSink, CHANNELS};
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};

use crate::{Error, Result};

/// How long a stopping server waits for its clients' queues to drain.
const LINGER: Duration = Duration::from_millis(300);

/// Raw samples sent per raw sample recorded.
const RAW_EVERY: u32 = 8;

/// How often the worker sends the scene again (ns of run time), for an app that connects or
/// subscribes after the run started.
const SCENE_AGAIN_NS: u64 = 1_000_000_000;

/// What the control task hands the worker.
enum Item {
    Record(Record),
    Scene(Box<Scene>),
}

/// Records queued for the worker (about 0.2 s of the loop's output at 1 kHz channels).
const QUEUE: usize = 2048;

/// Where to serve a run's live view, and how long to wait for the app before the run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveViewSpec {
    /// Address (loopback by default in the CLI).
    pub addr: SocketAddr,
    /// Wait this long for a client to connect before the run starts (s; 0: no wait).
    pub wait_s: f64,
}

impl LiveViewSpec {
    /// Starts the server and waits for a client as the spec says.
    pub fn start(&self) -> Result<LiveView> {
        let view = LiveView::start(self.addr)?;
        if self.wait_s > 0.0 {
            view.wait_for_client(Duration::from_secs_f64(self.wait_s));
        }
        Ok(view)
    }
}

/// A running live-view server and its channels.
pub struct LiveView {
    server: Option<foxglove::WebSocketServerHandle>,
    // The server and the channels hold the context weakly: it lives as long as the view.
    _context: Arc<Context>,
    tx: Option<SyncSender<Item>>,
    worker: Option<std::thread::JoinHandle<()>>,
    raw_seen: u32,
    addr: SocketAddr,
}

impl std::fmt::Debug for LiveView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveView")
            .field("addr", &self.addr)
            .finish()
    }
}

impl LiveView {
    /// Starts the server on `addr` (port 0: any free port) and advertises the recorder's
    /// channels.
    pub fn start(addr: SocketAddr) -> Result<LiveView> {
        let ctx = Context::new();
        let failed = |message: String| Error::Invalid {
            what: format!("--live-view {addr}"),
            expected: format!("an address to serve the live view on ({message})"),
        };
        let mut channels = Vec::with_capacity(CHANNELS.len());
        for c in &CHANNELS {
            let ch = ChannelBuilder::new(c.topic)
                .context(&ctx)
                .message_encoding(c.message_encoding)
                .schema(Schema::new(c.schema_name, c.schema_encoding, c.schema()))
                .build_raw()
                .map_err(|e| failed(e.to_string()))?;
            channels.push(ch);
        }
        let server = WebSocketServer::new()
            .name("cellctl")
            .context(&ctx)
            .bind(addr.ip().to_string(), addr.port())
            .start_blocking()
            .map_err(|e| failed(e.to_string()))?;
        let addr = SocketAddr::new(addr.ip(), server.port());
        let (tx, rx) = sync_channel::<Item>(QUEUE);
        let worker = std::thread::Builder::new()
            .name("cellctl-live-view".into())
            .spawn(move || send_loop(&rx, &channels))
            .map_err(|e| failed(e.to_string()))?;
        Ok(LiveView {
            server: Some(server),
            _context: ctx,
            tx: Some(tx),
            worker: Some(worker),
            raw_seen: 0,
            addr,
        })
    }

    /// Where it listens (with the port the system chose for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Waits up to `timeout` for a client to connect, then half a second for its subscriptions
    /// (the app subscribes right after the channels are advertised); whether one connected.
    pub fn wait_for_client(&self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while self.clients() == 0 {
            if Instant::now() >= end {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(500));
        true
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.server.as_ref().map_or(0, |s| s.client_count())
    }
}

/// Encodes each record as the recorder does and logs it on its channel, while the view lives.
fn send_loop(rx: &Receiver<Item>, channels: &[Arc<RawChannel>]) {
    // Batches of one: the view is sent every 8th raw sample as it comes.
    let mut encoder = LogEncoder::new(1);
    let mut scene: Option<Box<Scene>> = None;
    let mut scene_due_ns = 0;
    let send = |ch: usize, t_ns: u64, data: &[u8]| -> Result<()> {
        // Encoded anyway (one buffer for both messages); sent only where someone listens.
        if channels[ch].has_sinks() {
            channels[ch].log_with_meta(
                data,
                PartialMetadata {
                    log_time: Some(t_ns),
                },
            );
        }
        Ok(())
    };
    for item in rx {
        match item {
            Item::Scene(s) => {
                let _ = encoder.scene(&s, send);
                scene = Some(s);
                scene_due_ns = SCENE_AGAIN_NS;
            }
            Item::Record(r) => {
                if let (Some(s), true) = (&scene, r.t_ns() >= scene_due_ns) {
                    // The scene is logged at run time 0; again, it is stamped now.
                    let t = r.t_ns();
                    let _ = encoder.scene(s, |ch, _, data| send(ch, t, data));
                    scene_due_ns = t + SCENE_AGAIN_NS;
                }
                let _ = encoder.push(&r, send);
            }
        }
    }
}

impl RecordSink for LiveView {
    fn scene(&mut self, scene: &Scene) {
        if let Some(tx) = &self.tx {
            let _ = tx.try_send(Item::Scene(Box::new(scene.clone())));
        }
    }
    fn record(&mut self, r: &Record) {
        if let Record::RawWrench { .. } = r {
            self.raw_seen = self.raw_seen.wrapping_add(1);
            if self.raw_seen % RAW_EVERY != 1 {
                return;
            }
        }
        if let Some(tx) = &self.tx {
            // Full: the viewer misses this record; the loop never waits for it.
            let _ = tx.try_send(Item::Record(*r));
        }
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        // The worker sends what is queued, then ends.
        drop(self.tx.take());
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
        if let Some(s) = self.server.take() {
            // The server sends from its own tasks and stopping it drops what is still queued: a
            // connected app gets a moment for the run's last messages (its end event).
            if s.client_count() > 0 {
                std::thread::sleep(LINGER);
            }
            s.stop().wait_blocking();
        }
    }
}
