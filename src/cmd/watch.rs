//! `geosem watch`: one simulated episode as `geosem run` runs it, shown in
//! the browser while it runs (ego view with boxes, the GeoSem map growing,
//! the rule behind each action) and as a replay afterwards (step slider).

use super::run::{RunArgs, Watcher};
use anyhow::{Context, Result};
use clap::Args;
use geosem_sim::{EpisodeOptions, EpisodeResult, StepRecord, World};
use geosem_web::{Hub, Mode, SimFeed};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::Duration;

/// Where the page is served.
#[derive(Args, Clone)]
pub(crate) struct ServeArgs {
    /// Address to serve on; anything but loopback makes the page reachable from the network
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    pub bind: IpAddr,
    /// Port (0: any free port)
    #[arg(long, default_value_t = 8017)]
    pub port: u16,
}

impl ServeArgs {
    /// Starts the server and says where it is.
    pub(crate) fn serve(&self, mode: Mode) -> Result<geosem_web::Running> {
        let addr = SocketAddr::new(self.bind, self.port);
        if !self.bind.is_loopback() {
            eprintln!(
                "warning: serving on {addr}: the page is reachable from other machines on that network"
            );
        }
        Ok(geosem_web::serve(addr, mode)?)
    }
}

#[derive(Args, Clone)]
pub(crate) struct WatchArgs {
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub serve: ServeArgs,
    /// Pause after each step (milliseconds), so a live run can be followed
    #[arg(long, default_value_t = 300)]
    pub step_ms: u64,
    /// Exit when the episode ends instead of serving its replay until Ctrl-C
    #[arg(long)]
    pub exit: bool,
}

struct Viewer {
    hub: Hub,
    delay: Duration,
    feed: Option<SimFeed>,
}

impl Watcher for Viewer {
    fn begin(&mut self, world: &World, target: &str, options: &EpisodeOptions) -> Result<()> {
        self.feed = Some(SimFeed::new(
            self.hub.clone(),
            world,
            target,
            options,
            self.delay,
        )?);
        Ok(())
    }
    fn step(&mut self, record: &StepRecord) {
        if let Some(f) = &mut self.feed {
            f.on_step(record);
        }
    }
    fn end(&mut self, result: &EpisodeResult) {
        if let Some(f) = &self.feed {
            f.finish(result);
            if let Some(e) = f.error() {
                eprintln!("warning: the viewer could not replay every frame: {e}");
            }
        }
    }
}

pub(crate) fn run(args: WatchArgs) -> Result<()> {
    let hub = Hub::new();
    let server = args.serve.serve(Mode::Watch(hub.clone()))?;
    say!("watch:         {} (live, then a replay)", server.url());
    let mut viewer = Viewer {
        hub,
        delay: Duration::from_millis(args.step_ms),
        feed: None,
    };
    // Found or not, the replay is served: `watch` is for looking.
    super::run::run_watched(args.run, Some(&mut viewer)).context("the watched episode")?;
    if args.exit {
        return Ok(());
    }
    say!("replay:        {} (Ctrl-C to stop)", server.url());
    server.wait();
    Ok(())
}
