//! The emulated controller on UDP: one socket per port (robot control, file control), a ticker that
//! advances simulated time with the wall clock, and optional fault injection on replies.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::Controller;
use crate::hses::header::{HEADER_LEN, MAX_DATA};

/// Faults injected on the replies, for client tests (§9: drop, delay, duplicate, reorder).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Faults {
    /// Percentage of replies dropped.
    pub drop_pct: f64,
    /// Percentage of replies sent twice.
    pub duplicate_pct: f64,
    /// Percentage of replies held back and sent after the next one.
    pub reorder_pct: f64,
    /// Delay before every reply.
    pub delay_ms: u64,
    /// Seed of the fault generator.
    pub seed: u64,
}

impl Faults {
    /// Whether any fault is enabled.
    pub fn any(&self) -> bool {
        self.drop_pct > 0.0
            || self.duplicate_pct > 0.0
            || self.reorder_pct > 0.0
            || self.delay_ms > 0
    }
}

/// Where the emulator listens.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// Robot-control address (port 10040 on a controller; 0 = any free port).
    pub robot: SocketAddr,
    /// File-control address (port 10041; 0 = any free port).
    pub file: SocketAddr,
    /// Faults.
    pub faults: Faults,
    /// Simulated-time step of the ticker.
    pub tick: Duration,
    /// Simulated seconds per wall-clock second (1 = real time; tests run jobs faster).
    pub time_scale: f64,
    /// The Ethernet Server (TCP) address, when it is served too (the NX100's protocol; port 80
    /// on a controller).
    pub es: Option<SocketAddr>,
    /// The product letters of the Ethernet Server banner (`NX`, `DX`, `YR`).
    pub es_product: &'static str,
    /// Processing time of every Ethernet Server command before its answer (0 allowed); `None`:
    /// each command's own ([`super::es::processing_time`]). The `OK:` line goes out at once
    /// either way, and the answer as a separate segment.
    pub es_delay: Option<Duration>,
    /// Write each Ethernet Server answer in pieces of this many bytes, 1 ms apart (0 = whole):
    /// partial writes, for client tests.
    pub es_chunk: usize,
    /// Percentage of Ethernet Server commands after which the connection is closed instead of
    /// answered — the command has run (banner and `OK:` lines are never dropped), its answer is
    /// lost (seeded by `faults.seed`): what a client must survive without repeating a move.
    pub es_close_pct: f64,
    /// Serve the robot port by polling a non-blocking socket instead of sleeping in `recv`:
    /// requests are answered without the thread's wake-up latency, and the thread spins a core.
    pub busy_poll: bool,
}

impl ServerConfig {
    /// Loopback, the given ports (0 = any free port), no faults, real time.
    pub fn loopback(robot_port: u16, file_port: u16) -> ServerConfig {
        let ip = std::net::IpAddr::from([127, 0, 0, 1]);
        ServerConfig {
            robot: SocketAddr::new(ip, robot_port),
            file: SocketAddr::new(ip, file_port),
            faults: Faults::default(),
            tick: Duration::from_millis(2),
            time_scale: 1.0,
            es: None,
            es_product: "NX",
            es_delay: None,
            es_chunk: 0,
            es_close_pct: 0.0,
            busy_poll: false,
        }
    }
}

struct Shared {
    ctl: Controller,
    last: Instant,
    scale: f64,
    /// Wall-clock time not simulated (see [`MAX_CATCH_UP`]).
    slipped: Duration,
}

/// The most wall-clock time one catch-up simulates. A model slower than real time (a plant on a
/// busy host) would otherwise hold the controller for ever longer catch-ups and starve the
/// request threads; past this the simulated clock slips behind the wall clock instead, and the
/// link keeps answering.
const MAX_CATCH_UP: Duration = Duration::from_millis(20);

impl Shared {
    fn catch_up(&mut self) {
        let now = Instant::now();
        let wall = now.duration_since(self.last);
        self.last = now;
        let dt = wall.min(MAX_CATCH_UP);
        self.slipped += wall - dt;
        self.ctl.advance(dt.as_secs_f64() * self.scale);
    }
}

/// A running emulator. Dropping it stops the threads.
pub struct Emulator {
    /// The Ethernet Server's address, when it is served.
    pub es_addr: Option<SocketAddr>,
    /// The robot-control socket's address.
    pub robot_addr: SocketAddr,
    /// The file-control socket's address.
    pub file_addr: SocketAddr,
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

/// A guard on the controller (time is brought up to date first).
pub struct ControllerGuard<'a>(MutexGuard<'a, Shared>);

impl std::ops::Deref for ControllerGuard<'_> {
    type Target = Controller;
    fn deref(&self) -> &Controller {
        &self.0.ctl
    }
}
impl std::ops::DerefMut for ControllerGuard<'_> {
    fn deref_mut(&mut self) -> &mut Controller {
        &mut self.0.ctl
    }
}

fn lock(shared: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    // A panic in another thread must not take the emulator down with it.
    shared.lock().unwrap_or_else(|p| p.into_inner())
}

struct FaultState {
    faults: Faults,
    rng: u64,
    held: Option<(Vec<u8>, SocketAddr)>,
}

impl FaultState {
    fn roll(&mut self, pct: f64) -> bool {
        if pct <= 0.0 {
            return false;
        }
        // SplitMix64.
        self.rng = self.rng.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 100.0 < pct
    }

    fn send(&mut self, sock: &UdpSocket, reply: Vec<u8>, to: SocketAddr) {
        if self.faults.delay_ms > 0 {
            std::thread::sleep(Duration::from_millis(self.faults.delay_ms));
        }
        if self.roll(self.faults.drop_pct) {
            return;
        }
        if self.held.is_none() && self.roll(self.faults.reorder_pct) {
            self.held = Some((reply, to));
            return;
        }
        let dup = self.roll(self.faults.duplicate_pct);
        let _ = sock.send_to(&reply, to);
        if dup {
            let _ = sock.send_to(&reply, to);
        }
        if let Some((r, a)) = self.held.take() {
            let _ = sock.send_to(&r, a);
        }
    }
}

/// One UDP port's serving loop: receive, let the controller answer, send (through the fault
/// injector), until `stop`. A non-blocking socket (busy-poll) is asked again at once when empty;
/// a blocking one waits up to its read timeout in `recv`.
fn serve_udp(
    sock: &UdpSocket,
    is_file: bool,
    shared: &Mutex<Shared>,
    stop: &AtomicBool,
    faults: &mut FaultState,
) {
    let mut buf = [0u8; 2048];
    while !stop.load(Ordering::Relaxed) {
        let (n, peer) = match sock.recv_from(&mut buf) {
            Ok(x) => x,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                std::hint::spin_loop();
                continue;
            }
            // ICMP port-unreachable from an earlier reply surfaces here on some systems: not
            // our problem, keep serving.
            Err(_) => continue,
        };
        // A datagram longer than 511 bytes is passed on truncated to 512 so that the length
        // check answers E49E.
        let b = &buf[..n.min(HEADER_LEN + MAX_DATA + 1)];
        let reply = {
            let mut g = lock(shared);
            g.catch_up();
            if is_file {
                g.ctl.handle_file(peer, b)
            } else {
                g.ctl.handle_robot(b)
            }
        };
        if let Some(r) = reply {
            faults.send(sock, r, peer);
        }
    }
}

impl Emulator {
    /// Binds both sockets and starts serving `ctl`.
    pub fn spawn(ctl: Controller, cfg: ServerConfig) -> io::Result<Emulator> {
        let robot = UdpSocket::bind(cfg.robot)?;
        let file = UdpSocket::bind(cfg.file)?;
        let poll = Some(Duration::from_millis(20));
        if cfg.busy_poll {
            robot.set_nonblocking(true)?;
        } else {
            robot.set_read_timeout(poll)?;
        }
        file.set_read_timeout(poll)?;
        let shared = Arc::new(Mutex::new(Shared {
            ctl,
            last: Instant::now(),
            slipped: Duration::ZERO,
            scale: if cfg.time_scale > 0.0 {
                cfg.time_scale
            } else {
                1.0
            },
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let robot_addr = robot.local_addr()?;
        let file_addr = file.local_addr()?;
        let mut threads = Vec::new();
        for (sock, is_file, seed) in [
            (robot, false, cfg.faults.seed),
            (file, true, cfg.faults.seed ^ 0xF11E),
        ] {
            let shared = shared.clone();
            let stop = stop.clone();
            let mut faults = FaultState {
                faults: cfg.faults,
                rng: seed,
                held: None,
            };
            threads.push(std::thread::spawn(move || {
                serve_udp(&sock, is_file, &shared, &stop, &mut faults)
            }));
        }
        {
            let shared = shared.clone();
            let stop = stop.clone();
            let tick = cfg.tick.max(Duration::from_micros(200));
            threads.push(std::thread::spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    std::thread::sleep(tick);
                    lock(&shared).catch_up();
                }
            }));
        }
        let es_addr = match cfg.es {
            Some(addr) => Some(spawn_es(
                addr,
                &shared,
                &stop,
                EsWire {
                    product: cfg.es_product,
                    delay: cfg.es_delay,
                    chunk: cfg.es_chunk,
                    close_pct: cfg.es_close_pct,
                    seed: cfg.faults.seed,
                },
                &mut threads,
            )?),
            None => None,
        };
        Ok(Emulator {
            es_addr,
            robot_addr,
            file_addr,
            shared,
            stop,
            threads,
        })
    }

    /// The controller, with simulated time brought up to now.
    pub fn controller(&self) -> ControllerGuard<'_> {
        let mut g = lock(&self.shared);
        g.catch_up();
        ControllerGuard(g)
    }

    /// Wall-clock time the emulator did not simulate because its model ran slower than real
    /// time (0 when it kept up).
    pub fn slipped(&self) -> Duration {
        lock(&self.shared).slipped
    }

    /// Stops the threads and waits for them.
    pub fn shutdown(mut self) {
        self.stop_threads();
    }

    fn stop_threads(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.stop_threads();
    }
}

/// Longest silence on an Ethernet Server connection before the server closes it (§9 rule 3).
const ES_IDLE: Duration = Duration::from_secs(30);

/// How the emulated Ethernet Server behaves on the wire: banner, timing and injected faults.
#[derive(Debug, Clone, Copy)]
struct EsWire {
    product: &'static str,
    delay: Option<Duration>,
    chunk: usize,
    close_pct: f64,
    seed: u64,
}

/// Listens for Ethernet Server connections; each gets a thread with its own [`EsSession`] over
/// the shared controller.
fn spawn_es(
    addr: SocketAddr,
    shared: &Arc<Mutex<Shared>>,
    stop: &Arc<AtomicBool>,
    wire: EsWire,
    threads: &mut Vec<JoinHandle<()>>,
) -> io::Result<SocketAddr> {
    let listener = std::net::TcpListener::bind(addr)?;
    listener.set_nonblocking(true)?;
    let local = listener.local_addr()?;
    let shared = shared.clone();
    let stop = stop.clone();
    threads.push(std::thread::spawn(move || {
        let mut conns: Vec<JoinHandle<()>> = Vec::new();
        let mut accepted = 0u64;
        while !stop.load(Ordering::Relaxed) {
            match listener.accept() {
                Ok((stream, _)) => {
                    let shared = shared.clone();
                    let stop = stop.clone();
                    // Each connection its own fault sequence, reproducible from the seed.
                    accepted += 1;
                    let rng = wire.seed ^ accepted.wrapping_mul(0xA24B_AED4_963E_E407);
                    conns.push(std::thread::spawn(move || {
                        serve_es(stream, &shared, &stop, wire, rng);
                    }));
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
            conns.retain(|c| !c.is_finished());
        }
        for c in conns {
            let _ = c.join();
        }
    }));
    Ok(local)
}

/// One Ethernet Server connection: bytes in, the session's answers out, until it closes, the
/// peer goes away, it idles past [`ES_IDLE`] or the emulator stops.
fn serve_es(
    mut stream: std::net::TcpStream,
    shared: &Mutex<Shared>,
    stop: &AtomicBool,
    wire: EsWire,
    rng: u64,
) {
    let EsWire {
        product,
        delay,
        chunk,
        close_pct,
        ..
    } = wire;
    let mut faults = FaultState {
        faults: Faults::default(),
        rng,
        held: None,
    };
    use std::io::{Read, Write};
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(20)));
    let _ = stream.set_nodelay(true);
    let mut session = super::es::EsSession::new(product);
    if let Some(d) = delay {
        session = session.with_processing_time(d);
    }
    let mut buf = [0u8; 1024];
    let mut last = Instant::now();
    let mut peer_done = false;
    while !stop.load(Ordering::Relaxed) && !session.closed() {
        // Send every segment that is due, each as its own write (TCP_NODELAY: its own segment).
        let now = Instant::now();
        while let Some((kind, out)) = session.poll_transmit(now) {
            if kind == super::es::Segment::Answer && faults.roll(close_pct) {
                // The command ran; its answer never leaves.
                let _ = stream.shutdown(std::net::Shutdown::Both);
                return;
            }
            let piece = if chunk == 0 { out.len() } else { chunk };
            for (i, p) in out.chunks(piece).enumerate() {
                if i > 0 {
                    std::thread::sleep(Duration::from_millis(1));
                }
                if stream.write_all(p).is_err() {
                    return;
                }
            }
        }
        if session.closed() {
            break;
        }
        // Wait for input, or until the next answer is due.
        let wait = session
            .poll_timeout()
            .map_or(Duration::from_millis(20), |due| {
                due.saturating_duration_since(Instant::now())
                    .clamp(Duration::from_millis(1), Duration::from_millis(20))
            });
        if session.finished() || peer_done {
            std::thread::sleep(wait);
            continue;
        }
        let _ = stream.set_read_timeout(Some(wait));
        let (n, eof) = match stream.read(&mut buf) {
            Ok(0) => (0, true),
            Ok(n) => (n, false),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                if last.elapsed() > ES_IDLE && session.poll_timeout().is_none() {
                    return;
                }
                continue;
            }
            Err(_) => return,
        };
        last = Instant::now();
        {
            let mut g = lock(shared);
            g.catch_up();
            session.handle(&buf[..n], eof, Instant::now(), &mut g.ctl);
        }
        if eof {
            if session.poll_timeout().is_none() {
                return;
            }
            peer_done = true;
        }
    }
    let _ = stream.shutdown(std::net::Shutdown::Both);
}

/// The first line `cellctl emulate` prints: where it listens and what robot it drives.
pub fn banner(robot: SocketAddr, file: SocketAddr, model: &str) -> String {
    format!("cellctl emulate: robot-control {robot} file-control {file} robot {model}")
}

/// The Ethernet Server address from a banner line that names one (`… es-server ADDR`).
pub fn parse_es_addr(line: &str) -> Option<SocketAddr> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let i = words.iter().position(|w| *w == "es-server")?;
    words.get(i + 1)?.parse().ok()
}

/// The (robot-control, file-control) addresses from a [`banner`] line.
pub fn parse_banner(line: &str) -> Option<(SocketAddr, SocketAddr)> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let addr = |key: &str| {
        let i = words.iter().position(|w| *w == key)?;
        words.get(i + 1)?.parse().ok()
    };
    Some((addr("robot-control")?, addr("file-control")?))
}

impl std::fmt::Debug for Emulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Emulator")
            .field("robot_addr", &self.robot_addr)
            .field("file_addr", &self.file_addr)
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for ControllerGuard<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("ControllerGuard").finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_banner_parses_back() {
        let (r, f) = (
            "127.0.0.1:1".parse().unwrap(),
            "127.0.0.1:2".parse().unwrap(),
        );
        assert_eq!(parse_banner(&banner(r, f, "point robot")), Some((r, f)));
        assert_eq!(parse_banner("something else"), None);
    }
}
