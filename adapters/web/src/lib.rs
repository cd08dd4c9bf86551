//! geosem-web: geosem in the browser, served from the binary on loopback.
//!
//! Two modes of one page (`assets.rs`): **play**, where a person drives the
//! simulated robot from its ego view with the robot's five actions and the
//! simulator's own motion, collisions and success check (`play.rs`), each
//! game appended to a JSON-lines results file (`results.rs`) that
//! [`report`] turns into the paper's Table 1 beside the robot; and
//! **watch**, a viewer of robot episodes live and as a replay: any episode
//! source (the simulator through `sim_feed.rs`, the ROS node) feeds a
//! [`view::Hub`] with step records, and the page streams them over
//! Server-Sent Events (`server.rs`).
//!
//! The server binds 127.0.0.1 unless told otherwise and answers only
//! requests addressed to the host it serves, so a web page elsewhere cannot
//! reach it through a rebound DNS name.

mod assets;
mod play;
pub mod report;
mod results;
mod server;
mod sim_feed;
mod view;

pub use play::{Game, GameStatus, PlaySetup, RobotRun};
pub use results::{load as load_results, Ending, GameRecord, ResultsError};
pub use server::{serve, Mode, OnGame, Running, WebError};
pub use sim_feed::SimFeed;
pub use view::{BoxView, EpisodeEnd, EpisodeHeader, FactView, Hub, RunnerUp, ViewStep, ZoneView};

/// PNG bytes of an image (encoding into memory does not fail for RGB8).
pub fn png_bytes(img: &geosem_engine::RgbImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let _ = img.write_to(&mut out, image::ImageFormat::Png);
    out.into_inner()
}
