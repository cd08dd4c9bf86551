//! The server over real sockets on loopback: the live stream (Server-Sent
//! Events, resumed with Last-Event-ID), frames, the Host check, and the
//! play API's answers to bad requests.

use geosem_engine::RgbImage;
use geosem_web::{serve, Mode, PlaySetup};
use geosem_web::{EpisodeEnd, EpisodeHeader, Hub, ViewStep};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

/// One request; the whole answer as text (the server closes or we stop at
/// `until`).
fn request(addr: SocketAddr, raw: &str, until: &str) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    s.write_all(raw.as_bytes()).unwrap();
    let mut out = Vec::new();
    let t0 = Instant::now();
    let mut buf = [0u8; 8192];
    while t0.elapsed() < Duration::from_secs(10) {
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(_) => {}
        }
        let text = String::from_utf8_lossy(&out);
        if !until.is_empty() && text.contains(until) {
            break;
        }
        if until.is_empty() && text.contains("\r\n\r\n") {
            // A plain answer: stop once its announced body is in.
            let (head, body) = text.split_once("\r\n\r\n").unwrap();
            let n = head
                .to_ascii_lowercase()
                .lines()
                .find_map(|l| {
                    l.strip_prefix("content-length:")
                        .map(|v| v.trim().parse::<usize>().unwrap())
                })
                .unwrap_or(0);
            if body.len() >= n {
                break;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn get(addr: SocketAddr, path: &str) -> String {
    request(
        addr,
        &format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n"),
        "",
    )
}

fn post(addr: SocketAddr, path: &str, body: &str) -> String {
    request(
        addr,
        &format!(
            "POST {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        ),
        "",
    )
}

fn step(n: u32, rule: &str) -> ViewStep {
    ViewStep {
        step: n,
        action: "forward".into(),
        outcome: Some("moved".into()),
        rule: rule.into(),
        priority: 10,
        because: "test".into(),
        plan: None,
        facts: vec![],
        boxes: vec![],
        runners_up: vec![],
        zone: None,
        at: [0.0, 0.0, 0.0],
        landmark: 0.5,
        pose: [0.25 * n as f32, 0.0, 0.0],
        time: n as f64,
    }
}

fn header() -> EpisodeHeader {
    EpisodeHeader {
        source: "test".into(),
        world: None,
        target: "Cup".into(),
        image: [4, 3],
        start: [0.0, 0.0, 0.0],
        max_steps: None,
        map: None,
    }
}

#[test]
fn the_stream_sends_steps_live_and_resumes_after_the_last_event_id() {
    let hub = Hub::new();
    let server = serve(loopback(), Mode::Watch(hub.clone())).unwrap();
    let addr = server.addr();
    assert!(addr.ip().is_loopback());
    let frame = RgbImage::from_pixel(4, 3, image::Rgb([1, 2, 3]));
    hub.begin(header(), None);
    hub.push(step(1, "first_rule"), &frame);
    // A step pushed while the page listens arrives on the open stream.
    let pusher = {
        let hub = hub.clone();
        let frame = frame.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            hub.push(step(2, "second_rule"), &frame);
            hub.finish(EpisodeEnd {
                declared_found: true,
                success: None,
                steps: 2,
                spl: None,
                time: 2.0,
                verdict: "FOUND".into(),
            });
        })
    };
    let live = request(
        addr,
        &format!("GET /api/events HTTP/1.1\r\nHost: {addr}\r\n\r\n"),
        "event: end",
    );
    pusher.join().unwrap();
    assert!(live.contains("Content-Type: text/event-stream"), "{live}");
    let header_at = live.find("event: header").expect("header event");
    let one = live.find("id: 1:1\nevent: step").expect("step 1");
    let two = live.find("id: 1:2\nevent: step").expect("step 2");
    let end = live.find("event: end").expect("end");
    assert!(header_at < one && one < two && two < end, "{live}");
    assert!(live.contains("\"rule\":\"second_rule\""));
    // Reconnecting after step 1 of this episode: only what came after.
    let resumed = request(
        addr,
        &format!("GET /api/events HTTP/1.1\r\nHost: {addr}\r\nLast-Event-ID: 1:1\r\n\r\n"),
        "event: end",
    );
    assert!(!resumed.contains("event: header"), "{resumed}");
    assert!(!resumed.contains("id: 1:1\n"), "{resumed}");
    assert!(resumed.contains("id: 1:2\n"), "{resumed}");
    // The episode as JSON, and its frames as PNG.
    let ep = get(addr, "/api/episode");
    assert!(
        ep.contains("\"first_rule\"") && ep.contains("\"verdict\":\"FOUND\""),
        "{ep}"
    );
    let png = get(addr, "/api/frame/2.png");
    assert!(png.contains("image/png") && png.contains("PNG"), "{png}");
    assert!(get(addr, "/api/frame/3.png").starts_with("HTTP/1.1 404"));
    assert!(get(addr, "/api/frame/x.png").starts_with("HTTP/1.1 400"));
    assert!(get(addr, "/api/map.png").starts_with("HTTP/1.1 404"));
    server.stop();
}

#[test]
fn a_request_for_another_host_is_refused_on_loopback() {
    let server = serve(loopback(), Mode::Watch(Hub::new())).unwrap();
    let addr = server.addr();
    let ok = get(addr, "/api/mode");
    assert!(
        ok.starts_with("HTTP/1.1 200") && ok.contains("\"watch\""),
        "{ok}"
    );
    let port = addr.port();
    let local = request(
        addr,
        &format!("GET /api/mode HTTP/1.1\r\nHost: localhost:{port}\r\n\r\n"),
        "",
    );
    assert!(local.starts_with("HTTP/1.1 200"), "{local}");
    for host in [
        format!("evil.example:{port}"),
        "evil.example".into(),
        String::new(),
    ] {
        let r = request(
            addr,
            &format!("GET /api/mode HTTP/1.1\r\nHost: {host}\r\n\r\n"),
            "",
        );
        assert!(r.starts_with("HTTP/1.1 421"), "Host `{host}`: {r}");
    }
    let page = get(addr, "/");
    assert!(page.contains("<script src=\"/app.js\">"), "{page}");
    assert!(get(addr, "/app.js").contains("EventSource"));
}

#[test]
fn the_play_api_answers_bad_requests_and_saves_a_finished_game() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results.jsonl");
    let world = geosem_sim::World::embedded("paper-cup").unwrap();
    let setup = PlaySetup::new(&world, "paper-cup", "Cup", 0, None).unwrap();
    let server = serve(
        loopback(),
        Mode::Play {
            setup: Box::new(setup),
            results: results.clone(),
            robot: Box::new(|_| Err("no robot in this test".into())),
            on_game: None,
        },
    )
    .unwrap();
    let addr = server.addr();
    let new = post(addr, "/api/play/new", "{\"player\": \"tester\"}");
    assert!(new.contains("\"id\":1"), "{new}");
    assert!(post(addr, "/api/play/1/act", "{\"action\": \"fly\"}").starts_with("HTTP/1.1 400"));
    assert!(post(addr, "/api/play/1/act", "not json").starts_with("HTTP/1.1 400"));
    assert!(post(addr, "/api/play/9/act", "{\"action\": \"forward\"}").starts_with("HTTP/1.1 404"));
    // No map during the game: the player sees only what the robot sees.
    assert!(get(addr, "/api/play/1/map.png").starts_with("HTTP/1.1 409"));
    let frame = get(addr, "/api/play/1/frame.png");
    assert!(frame.contains("image/png"), "{frame}");
    let moved = post(addr, "/api/play/1/act", "{\"action\": \"forward\"}");
    assert!(
        moved.contains("\"step\":1") && moved.contains("\"over\":null"),
        "{moved}"
    );
    let over = post(addr, "/api/play/1/act", "{\"action\": \"stop_not_found\"}");
    assert!(over.contains("\"ending\":\"gave_up\""), "{over}");
    assert!(over.contains("\"Ok\""), "saved: {over}");
    assert!(get(addr, "/api/play/1/map.png").starts_with("HTTP/1.1 200"));
    let saved = geosem_web::load_results(&results).unwrap();
    assert_eq!(saved.len(), 1);
    assert_eq!(saved[0].player, "tester");
    assert_eq!(saved[0].actions, vec!["forward", "stop_not_found"]);
    assert!(!saved[0].found);
    // The robot's run failed: the page is told why, not left waiting.
    let t0 = Instant::now();
    loop {
        let r = get(addr, "/api/play/robot");
        if r.starts_with("HTTP/1.1 500") {
            assert!(r.contains("no robot in this test"));
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(10), "{r}");
        std::thread::sleep(Duration::from_millis(50));
    }
}
