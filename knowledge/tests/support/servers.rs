//! Real SPARQL servers for tests, each on 127.0.0.1 with a throwaway
//! database: Virtuoso 7 (Debian `virtuoso-opensource`: `virtuoso-t`,
//! `isql-vt`) and Oxigraph's server (PyPI `oxigraph`: `oxigraph serve`).
//! scripts/test installs both and sets `GEOSEM_REQUIRE_SERVERS=1`, so in CI a
//! missing server fails the test; elsewhere the test prints why it is skipped.
#![allow(dead_code)]

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A running server; dropping it stops it (its own child, by pid).
pub(crate) struct Server {
    pub name: &'static str,
    /// The SPARQL endpoint URL geosem is given.
    pub url: String,
    child: Child,
    dir: tempfile::TempDir,
    /// How to start it again on the same database.
    kind: Kind,
}

/// What [`Server::restart`] starts again.
enum Kind {
    Virtuoso {
        bin: PathBuf,
        isql: PathBuf,
        config: PathBuf,
        sql_port: u16,
    },
    Oxigraph {
        bin: PathBuf,
        port: u16,
    },
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Server {
    /// Stop the server now (SIGKILL), as a crash would.
    pub(crate) fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    pub(crate) fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// Start the server again (after [`Server::kill`]) on the same database
    /// and port, and wait until it answers.
    pub(crate) fn restart(&mut self) {
        self.kill();
        self.child = match &self.kind {
            Kind::Virtuoso {
                bin,
                isql,
                config,
                sql_port,
            } => {
                let mut child = spawn_virtuoso(bin, config, self.dir.path());
                online_or_panic(self.name, &self.url, &mut child, self.dir.path());
                grant_update(isql, *sql_port);
                child
            }
            Kind::Oxigraph { bin, port } => {
                let mut child = spawn_oxigraph(bin, self.dir.path(), *port);
                online_or_panic(
                    self.name,
                    &format!("{}query", self.url),
                    &mut child,
                    self.dir.path(),
                );
                child
            }
        };
    }
}

fn spawn_virtuoso(bin: &Path, config: &Path, dir: &Path) -> Child {
    Command::new(bin)
        .arg("+configfile")
        .arg(config)
        .arg("+foreground")
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start virtuoso-t")
}

fn spawn_oxigraph(bin: &Path, dir: &Path, port: u16) -> Child {
    Command::new(bin)
        .arg("serve")
        .arg("--location")
        .arg(dir.join("db"))
        .arg("--bind")
        .arg(format!("127.0.0.1:{port}"))
        .arg("--union-default-graph")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start oxigraph serve")
}

/// Wait until the server answers at `url`; a panic with its log if not.
fn online_or_panic(name: &str, url: &str, child: &mut Child, dir: &Path) {
    let limit = Duration::from_secs(if name == "Virtuoso" { 90 } else { 30 });
    if let Err(e) = wait_online(url, child, limit) {
        let _ = child.kill();
        let log = std::fs::read_to_string(dir.join("virtuoso.log")).unwrap_or_default();
        panic!("{name} at {url}: {e}\n{log}");
    }
}

/// Let Virtuoso's SPARQL endpoint take updates.
fn grant_update(isql: &Path, sql_port: u16) {
    let granted = Command::new(isql)
        .arg(sql_port.to_string())
        .args(["dba", "dba", "exec=GRANT SPARQL_UPDATE TO \"SPARQL\";"])
        .stdin(Stdio::null())
        .output()
        .expect("run isql-vt");
    assert!(granted.status.success(), "isql-vt GRANT: {granted:?}");
}

/// A free port on 127.0.0.1 (the listener is closed again at once).
pub(crate) fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .unwrap_or(0)
}

fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// `None` (printing why) when `what` is not installed here; a panic when
/// scripts/test asked for the servers (`GEOSEM_REQUIRE_SERVERS=1`).
fn missing(what: &str) -> Option<Server> {
    if std::env::var_os("GEOSEM_REQUIRE_SERVERS").is_some_and(|v| v == "1") {
        panic!("{what} is not installed, and GEOSEM_REQUIRE_SERVERS=1 (scripts/test installs it)");
    }
    eprintln!("SKIPPED: {what} is not installed (scripts/test installs it)");
    None
}

/// Wait until `url` answers a SPARQL ASK (the server is online).
fn wait_online(url: &str, child: &mut Child, limit: Duration) -> Result<(), String> {
    let started = Instant::now();
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .timeout_global(Some(Duration::from_secs(2)))
        .http_status_as_error(false)
        .build()
        .into();
    loop {
        if let Ok(Some(status)) = child.try_wait() {
            return Err(format!("the server exited ({status})"));
        }
        if let Ok(r) = agent.post(url).send_form([("query", "ASK {}")]) {
            if r.status().is_success() {
                return Ok(());
            }
        }
        if started.elapsed() > limit {
            return Err(format!("no answer within {limit:?}"));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Virtuoso on two free loopback ports, SPARQL update granted; the endpoint
/// is `http://127.0.0.1:PORT/sparql`. The README's recipe, in Rust.
pub(crate) fn virtuoso() -> Option<Server> {
    let (Some(bin), Some(isql)) = (on_path("virtuoso-t"), on_path("isql-vt")) else {
        return missing("Virtuoso (virtuoso-t, isql-vt: apt-get install virtuoso-opensource)");
    };
    let ini = Path::new("/usr/share/virtuoso-opensource-7/virtuoso.ini");
    let Ok(template) = std::fs::read_to_string(ini) else {
        return missing("Virtuoso's /usr/share/virtuoso-opensource-7/virtuoso.ini");
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let db = format!("{}/", dir.path().display());
    let (sql_port, http_port) = (free_port(), free_port());
    let mut text = String::new();
    let mut section = String::new();
    for line in template.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            section = t.to_string();
        }
        let line = line.replace("/var/lib/virtuoso-opensource-7/db/", &db);
        if t.starts_with("ServerPort") {
            match section.as_str() {
                "[Parameters]" => text.push_str(&format!("ServerPort = 127.0.0.1:{sql_port}\n")),
                "[HTTPServer]" => text.push_str(&format!("ServerPort = 127.0.0.1:{http_port}\n")),
                _ => text.push_str(&(line + "\n")),
            }
            continue;
        }
        text.push_str(&line);
        text.push('\n');
    }
    let config = dir.path().join("virtuoso.ini");
    std::fs::write(&config, text).expect("write virtuoso.ini");
    let mut child = spawn_virtuoso(&bin, &config, dir.path());
    let url = format!("http://127.0.0.1:{http_port}/sparql");
    online_or_panic("Virtuoso", &url, &mut child, dir.path());
    grant_update(&isql, sql_port);
    Some(Server {
        name: "Virtuoso",
        url,
        child,
        dir,
        kind: Kind::Virtuoso {
            bin,
            isql,
            config,
            sql_port,
        },
    })
}

/// `oxigraph serve` with a RocksDB directory in a temp dir, reading the
/// union of its graphs as the default graph; the endpoint is
/// `http://127.0.0.1:PORT/` (`/query`, `/update`). The binary:
/// `$GEOSEM_OXIGRAPH_SERVER`, else `oxigraph` on the PATH.
pub(crate) fn oxigraph() -> Option<Server> {
    let bin = match std::env::var_os("GEOSEM_OXIGRAPH_SERVER") {
        Some(b) => Some(PathBuf::from(b)),
        None => on_path("oxigraph"),
    };
    let Some(bin) = bin.filter(|b| b.is_file()) else {
        return missing(
            "Oxigraph's server (pip install oxigraph==0.5.13, or $GEOSEM_OXIGRAPH_SERVER)",
        );
    };
    let dir = tempfile::tempdir().expect("temp dir");
    oxigraph_in(bin, dir, free_port())
}

/// `oxigraph serve` on `port` with its database in `dir` (a restart keeps
/// what the last one stored).
pub(crate) fn oxigraph_in(bin: PathBuf, dir: tempfile::TempDir, port: u16) -> Option<Server> {
    let mut child = spawn_oxigraph(&bin, dir.path(), port);
    let base = format!("http://127.0.0.1:{port}/");
    online_or_panic(
        "oxigraph serve",
        &format!("{base}query"),
        &mut child,
        dir.path(),
    );
    Some(Server {
        name: "oxigraph serve",
        url: base,
        child,
        dir,
        kind: Kind::Oxigraph { bin, port },
    })
}

/// Every server installed here (a message for each one that is not).
pub(crate) fn all() -> Vec<Server> {
    [virtuoso(), oxigraph()].into_iter().flatten().collect()
}
