//! The HTTP side: a tiny_http server on one address, the page and its JSON
//! API, and the viewer's live stream as Server-Sent Events.
//!
//! Why Server-Sent Events and not WebSocket: the viewer's traffic goes one
//! way (steps to the page) and the player's moves are plain POSTs, so a
//! `text/event-stream` over the same HTTP/1.1 server is all it takes: no
//! WebSocket crate or handshake, and the browser's `EventSource`
//! reconnects by itself, resuming after the last step it got
//! (`Last-Event-ID`).

use crate::play::{Game, GameStatus, PlaySetup, RobotRun};
use crate::results::{self, GameRecord};
use crate::view::Hub;
use geosem_engine::Action;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tiny_http::{Header, Method, Request, Response, Server};

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WebError {
    #[error("cannot serve on {addr}: {message}")]
    Bind { addr: SocketAddr, message: String },
}

/// The robot's run from the players' start, computed once in the background.
pub(crate) type RobotRunner = Box<dyn FnOnce(&PlaySetup) -> Result<RobotRun, String> + Send>;

/// Called with every game saved (the command prints a line).
pub type OnGame = Arc<dyn Fn(&GameRecord, Result<(), &results::ResultsError>) + Send + Sync>;

/// What the server serves.
pub enum Mode {
    /// `geosem play`: games on one setup, saved to `results`.
    Play {
        setup: Box<PlaySetup>,
        results: PathBuf,
        robot: RobotRunner,
        on_game: Option<OnGame>,
    },
    /// `geosem watch`: the episodes a source feeds into the hub.
    Watch(Hub),
}

/// A server running in its own thread.
pub struct Running {
    addr: SocketAddr,
    server: Arc<Server>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Running {
    /// The address actually bound (port 0 becomes a free port).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Serves until the process ends.
    pub fn wait(mut self) {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    /// Stops accepting requests and ends the live streams.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        self.server.unblock();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if self.thread.is_some() {
            self.shutdown();
        }
    }
}

/// Binds `addr` and serves `mode` in a background thread.
pub fn serve(addr: SocketAddr, mode: Mode) -> Result<Running, WebError> {
    let server = Server::http(addr).map_err(|e| WebError::Bind {
        addr,
        message: e.to_string(),
    })?;
    let bound = server.server_addr().to_ip().ok_or_else(|| WebError::Bind {
        addr,
        message: "not an IP socket".into(),
    })?;
    let server = Arc::new(server);
    let stop = Arc::new(AtomicBool::new(false));
    let app = Arc::new(App::new(mode, bound));
    let thread = {
        let server = server.clone();
        let stop = stop.clone();
        std::thread::spawn(move || {
            for req in server.incoming_requests() {
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                app.handle(req, &stop);
            }
        })
    };
    Ok(Running {
        addr: bound,
        server,
        stop,
        thread: Some(thread),
    })
}

enum Robot {
    Running,
    Done(RobotRun),
    Failed(String),
}

struct PlayState {
    setup: Arc<PlaySetup>,
    results: PathBuf,
    games: Mutex<BTreeMap<u64, Game>>,
    next: Mutex<u64>,
    robot: Arc<Mutex<Robot>>,
    on_game: Option<OnGame>,
}

/// Live streams served at once; more are refused (each is a thread).
const MAX_STREAMS: usize = 32;

/// Games kept in memory; the oldest go first (finished ones are saved).
const MAX_GAMES: usize = 64;
/// Largest request body read.
const MAX_BODY: u64 = 64 * 1024;

struct App {
    play: Option<PlayState>,
    hub: Option<Hub>,
    streams: Arc<std::sync::atomic::AtomicUsize>,
    /// Host headers accepted: on loopback only the loopback names of the
    /// bound port (a page elsewhere cannot rebind a name to us).
    hosts: Option<Vec<String>>,
}

type Reply = Response<std::io::Cursor<Vec<u8>>>;

fn bytes(status: u16, content_type: &str, body: Vec<u8>) -> Reply {
    let mut r = Response::from_data(body).with_status_code(status);
    for (k, v) in [
        ("Content-Type", content_type),
        ("Cache-Control", "no-store"),
        ("X-Content-Type-Options", "nosniff"),
    ] {
        // Our own ASCII constants: always valid headers.
        if let Ok(h) = Header::from_bytes(k.as_bytes(), v.as_bytes()) {
            r.add_header(h);
        }
    }
    r
}

fn json<T: Serialize>(status: u16, value: &T) -> Reply {
    let body =
        serde_json::to_vec(value).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}").into_bytes());
    bytes(status, "application/json", body)
}

fn error(status: u16, message: &str) -> Reply {
    json(status, &serde_json::json!({ "error": message }))
}

impl App {
    fn new(mode: Mode, bound: SocketAddr) -> App {
        let hosts = bound.ip().is_loopback().then(|| {
            let p = bound.port();
            vec![
                format!("127.0.0.1:{p}"),
                format!("localhost:{p}"),
                format!("[::1]:{p}"),
                bound.to_string(),
            ]
        });
        match mode {
            Mode::Play {
                setup,
                results,
                robot,
                on_game,
            } => {
                let setup = Arc::new(*setup);
                let slot = Arc::new(Mutex::new(Robot::Running));
                {
                    let setup = setup.clone();
                    let slot = slot.clone();
                    std::thread::spawn(move || {
                        let r = match robot(&setup) {
                            Ok(run) => Robot::Done(run),
                            Err(e) => Robot::Failed(e),
                        };
                        *slot.lock().unwrap_or_else(|e| e.into_inner()) = r;
                    });
                }
                App {
                    play: Some(PlayState {
                        setup,
                        results,
                        games: Mutex::new(BTreeMap::new()),
                        next: Mutex::new(1),
                        robot: slot,
                        on_game,
                    }),
                    hub: None,
                    streams: Default::default(),
                    hosts,
                }
            }
            Mode::Watch(hub) => App {
                play: None,
                hub: Some(hub),
                streams: Default::default(),
                hosts,
            },
        }
    }

    fn handle(&self, mut req: Request, stop: &Arc<AtomicBool>) {
        if let Some(hosts) = &self.hosts {
            let host = req
                .headers()
                .iter()
                .find(|h| h.field.equiv("Host"))
                .map(|h| h.value.as_str().to_string());
            if !host.is_some_and(|h| hosts.iter().any(|a| a.eq_ignore_ascii_case(&h))) {
                let _ = req.respond(error(
                    421,
                    "this server answers only to its loopback address",
                ));
                return;
            }
        }
        let url = req.url().to_string();
        let path = url.split('?').next().unwrap_or("").to_string();
        let method = req.method().clone();
        if method == Method::Get && path == "/api/events" {
            if let Some(hub) = &self.hub {
                if self.streams.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
                    self.streams.fetch_sub(1, Ordering::SeqCst);
                    let _ = req.respond(error(503, "too many viewers"));
                    return;
                }
                let hub = hub.clone();
                let stop = stop.clone();
                let streams = self.streams.clone();
                std::thread::spawn(move || {
                    stream(req, hub, stop);
                    streams.fetch_sub(1, Ordering::SeqCst);
                });
                return;
            }
        }
        let mut body = Vec::new();
        if method == Method::Post {
            let _ = req.as_reader().take(MAX_BODY).read_to_end(&mut body);
        }
        let reply = self.route(&method, &path, &body);
        let _ = req.respond(reply);
    }

    fn route(&self, method: &Method, path: &str, body: &[u8]) -> Reply {
        use crate::assets::*;
        let get = *method == Method::Get;
        match path {
            "/" | "/index.html" if get => {
                return bytes(200, "text/html; charset=utf-8", INDEX_HTML.into())
            }
            "/app.js" if get => return bytes(200, "text/javascript; charset=utf-8", APP_JS.into()),
            "/style.css" if get => return bytes(200, "text/css; charset=utf-8", STYLE_CSS.into()),
            "/api/mode" if get => {
                let mode = if self.play.is_some() { "play" } else { "watch" };
                return json(200, &serde_json::json!({ "mode": mode }));
            }
            _ => {}
        }
        if let Some(hub) = &self.hub {
            if let Some(r) = watch_route(hub, get, path) {
                return r;
            }
        }
        if let Some(play) = &self.play {
            if let Some(r) = play.route(method, path, body) {
                return r;
            }
        }
        error(404, "no such page")
    }
}

fn watch_route(hub: &Hub, get: bool, path: &str) -> Option<Reply> {
    if !get {
        return None;
    }
    if path == "/api/episode" {
        return Some(hub.read(|s| {
            json(
                200,
                &serde_json::json!({
                    "generation": s.generation,
                    "header": s.header,
                    "steps": s.steps,
                    "end": s.end,
                }),
            )
        }));
    }
    if path == "/api/map.png" {
        return Some(hub.read(|s| match &s.backdrop {
            Some(png) => bytes(200, "image/png", png.to_vec()),
            None => error(404, "this episode has no map picture"),
        }));
    }
    let n = path.strip_prefix("/api/frame/")?.strip_suffix(".png")?;
    let Ok(step) = n.parse::<usize>() else {
        return Some(error(400, "a frame is /api/frame/STEP.png"));
    };
    Some(hub.read(
        |s| match step.checked_sub(1).and_then(|i| s.frames.get(i)) {
            Some(png) => bytes(200, "image/png", png.to_vec()),
            None => error(404, "no such step"),
        },
    ))
}

/// The live stream: the header, every step, the end; then waits for more.
/// A reconnecting page sends `Last-Event-ID: GENERATION:STEP` and gets only
/// what came after.
fn stream(req: Request, hub: Hub, stop: Arc<AtomicBool>) {
    let resume = req
        .headers()
        .iter()
        .find(|h| h.field.equiv("Last-Event-ID"))
        .and_then(|h| {
            let (g, s) = h.value.as_str().split_once(':')?;
            Some((g.parse::<u64>().ok()?, s.parse::<usize>().ok()?))
        });
    let mut w = req.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: keep-alive\r\n\r\n";
    if w.write_all(head.as_bytes())
        .and_then(|_| w.flush())
        .is_err()
    {
        return;
    }
    let mut generation = 0;
    let mut sent = 0usize;
    let mut ended = false;
    let mut version = 0;
    while !stop.load(Ordering::SeqCst) {
        let mut out = String::new();
        let v = hub.read(|s| {
            if s.generation != generation {
                generation = s.generation;
                sent = match resume {
                    Some((g, n)) if g == generation => n.min(s.steps.len()),
                    _ => 0,
                };
                ended = false;
                if resume.is_none_or(|(g, _)| g != generation) {
                    event(
                        &mut out,
                        None,
                        "header",
                        &serde_json::json!({
                            "generation": s.generation,
                            "header": s.header,
                        }),
                    );
                }
            }
            for st in &s.steps[sent.min(s.steps.len())..] {
                event(
                    &mut out,
                    Some(format!("{generation}:{}", st.step)),
                    "step",
                    st,
                );
            }
            sent = s.steps.len();
            if let (Some(end), false) = (&s.end, ended) {
                event(&mut out, None, "end", end);
                ended = true;
            }
            s.version
        });
        if out.is_empty() && v == version {
            // Nothing new for a while: a comment keeps proxies and the
            // browser from timing out, and finds a page that left.
            out.push_str(": still here\n\n");
        }
        version = v;
        if w.write_all(out.as_bytes()).and_then(|_| w.flush()).is_err() {
            return;
        }
        hub.wait_past(version, Duration::from_secs(10));
    }
}

fn event<T: Serialize>(out: &mut String, id: Option<String>, name: &str, data: &T) {
    if let Some(id) = id {
        out.push_str(&format!("id: {id}\n"));
    }
    let data = serde_json::to_string(data).unwrap_or_else(|_| "null".into());
    out.push_str(&format!("event: {name}\ndata: {data}\n\n"));
}

#[derive(Serialize)]
struct PlayInfo<'a> {
    world: &'a str,
    target: &'a str,
    image: [u32; 2],
    max_steps: u32,
}

#[derive(Serialize)]
struct Played {
    id: u64,
    status: GameStatus,
    /// Where the finished game was saved, or why it could not be.
    saved: Option<Result<String, String>>,
}

impl PlayState {
    fn route(&self, method: &Method, path: &str, body: &[u8]) -> Option<Reply> {
        let get = *method == Method::Get;
        let post = *method == Method::Post;
        let rest = path.strip_prefix("/api/play/")?;
        if get && rest == "info" {
            let w = &self.setup.world;
            return Some(json(
                200,
                &PlayInfo {
                    world: &w.name,
                    target: &self.setup.target,
                    image: w.camera.image,
                    max_steps: self.setup.max_steps,
                },
            ));
        }
        if get && rest == "robot" {
            let r = self.robot.lock().unwrap_or_else(|e| e.into_inner());
            return Some(match &*r {
                Robot::Running => error(503, "the robot is still running"),
                Robot::Done(run) => json(200, run),
                Robot::Failed(e) => error(500, e),
            });
        }
        if get && rest == "robot/map.png" {
            let r = self.robot.lock().unwrap_or_else(|e| e.into_inner());
            return Some(match &*r {
                Robot::Running => error(503, "the robot is still running"),
                Robot::Done(run) => bytes(200, "image/png", run.map_png.clone()),
                Robot::Failed(e) => error(500, e),
            });
        }
        if post && rest == "new" {
            return Some(self.new_game(body));
        }
        let (id, what) = rest.split_once('/')?;
        let Ok(id) = id.parse::<u64>() else {
            return Some(error(400, "a game is /api/play/ID/..."));
        };
        let mut games = self.games.lock().unwrap_or_else(|e| e.into_inner());
        let Some(game) = games.get_mut(&id) else {
            return Some(error(404, "no such game (the server keeps the latest 64)"));
        };
        Some(match (what, get, post) {
            ("frame.png", true, _) => {
                let png = crate::png_bytes(&game.frame());
                game.shown(Instant::now());
                bytes(200, "image/png", png)
            }
            ("status", true, _) => json(200, &game.status()),
            // The player sees the map only after the game: during it, only
            // what the robot sees.
            ("map.png", true, _) if game.record().is_some() => {
                bytes(200, "image/png", crate::png_bytes(&game.top_down()))
            }
            ("map.png", true, _) => error(409, "the map is shown when the game is over"),
            ("act", _, true) => {
                let action = serde_json::from_slice::<serde_json::Value>(body)
                    .ok()
                    .and_then(|v| v.get("action")?.as_str().map(str::to_string))
                    .and_then(|a| Action::from_name(&a));
                let Some(action) = action else {
                    return Some(error(
                        400,
                        "body must be {\"action\": forward|backward|rotate_left|rotate_right|stop_found|stop_not_found}",
                    ));
                };
                let was_over = game.record().is_some();
                game.act(action);
                let saved = match (was_over, game.record()) {
                    (false, Some(r)) => Some(self.save(r)),
                    _ => None,
                };
                json(
                    200,
                    &Played {
                        id,
                        status: game.status(),
                        saved,
                    },
                )
            }
            _ => error(404, "no such page"),
        })
    }

    fn new_game(&self, body: &[u8]) -> Reply {
        let player = serde_json::from_slice::<serde_json::Value>(body)
            .ok()
            .and_then(|v| v.get("player")?.as_str().map(str::to_string))
            .unwrap_or_default();
        let game = match Game::new(self.setup.clone(), &player) {
            Ok(g) => g,
            Err(e) => return error(500, &e.to_string()),
        };
        let id = {
            let mut n = self.next.lock().unwrap_or_else(|e| e.into_inner());
            let id = *n;
            *n += 1;
            id
        };
        let status = game.status();
        let mut games = self.games.lock().unwrap_or_else(|e| e.into_inner());
        games.insert(id, game);
        while games.len() > MAX_GAMES {
            games.pop_first();
        }
        json(
            200,
            &Played {
                id,
                status,
                saved: None,
            },
        )
    }

    fn save(&self, record: &GameRecord) -> Result<String, String> {
        let r = results::append(&self.results, record);
        if let Some(f) = &self.on_game {
            f(record, r.as_ref().map(|_| ()));
        }
        r.map(|_| self.results.display().to_string())
            .map_err(|e| e.to_string())
    }
}
