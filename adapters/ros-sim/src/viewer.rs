//! The node's episodes in the browser (`serve_port`): each goal is an
//! episode of geosem-web's viewer, the page `geosem watch` serves, so a
//! robot can be watched without RViz. Off by default; on loopback unless
//! `serve_bind` names another address. The node is told of it with
//! [`geosem_ros::GeosemNode::with_observer`].

use geosem_engine::RgbImage;
use geosem_ros::brain::{Brain, BrainDecision};
use geosem_ros::NodeParams;
use geosem_ros::{GoalObserver, RosError};
use geosem_web::{EpisodeEnd, EpisodeHeader, Hub, ViewStep};

/// The viewer's hub and its server, alive as long as the node.
pub struct WebViewer {
    hub: Hub,
    server: geosem_web::Running,
    rotation_step: f64,
}

impl WebViewer {
    /// The viewer of `params`, or `None` when `serve_port` is 0.
    pub fn start(params: &NodeParams) -> Result<Option<WebViewer>, RosError> {
        if params.serve_port == 0 {
            return Ok(None);
        }
        let ip: std::net::IpAddr = params.serve_bind.parse().map_err(|e| {
            RosError::Other(format!(
                "serve_bind {:?} is not an IP address: {e}",
                params.serve_bind
            ))
        })?;
        let hub = Hub::new();
        let addr = std::net::SocketAddr::new(ip, params.serve_port);
        let server =
            geosem_web::serve(addr, geosem_web::Mode::Watch(hub.clone())).map_err(|e| {
                RosError::Setup {
                    what: "viewer".into(),
                    source: Box::new(e),
                }
            })?;
        if !ip.is_loopback() {
            log::warn!("the viewer on {addr} is reachable from that network");
        }
        log::info!("viewer: {}", server.url());
        Ok(Some(WebViewer {
            hub,
            server,
            rotation_step: params.rotation_step,
        }))
    }

    /// Where the page is.
    pub fn url(&self) -> String {
        self.server.url()
    }
}

impl GoalObserver for WebViewer {
    /// A goal starts a new episode.
    fn begin(&mut self, target: &str, max_steps: u32) {
        self.hub.begin(
            EpisodeHeader {
                source: "ros".into(),
                world: None,
                target: target.to_string(),
                // The page sizes the view from the frames themselves.
                image: [0, 0],
                start: [0.0, 0.0, 0.0],
                max_steps: Some(max_steps),
                map: None,
            },
            None,
        );
    }

    /// One decision: the engine's explanation when the brain has one, the
    /// pose from the brain's map (metres from the start, by dead reckoning).
    fn step(
        &mut self,
        step: u32,
        decision: &BrainDecision,
        brain: &dyn Brain,
        image: &RgbImage,
        time: f64,
    ) {
        let map = brain.map();
        let (x, y) = map
            .as_ref()
            .and_then(|m| {
                m.path
                    .last()
                    .map(|&(x, y)| (x * m.cell_size_m, y * m.cell_size_m))
            })
            .unwrap_or((0.0, 0.0));
        let view = match brain.explained() {
            Some((d, detections)) => {
                let yaw = (d.why.pose.heading as f64 * self.rotation_step) as f32;
                let at = [x as f32, y as f32, yaw];
                ViewStep::from_decision(step, d, detections, None, at, at, time)
            }
            None => ViewStep {
                step,
                action: decision.action.name().to_string(),
                outcome: None,
                rule: decision.rule.clone(),
                priority: 0,
                because: decision.explanation.clone(),
                plan: None,
                facts: vec![],
                boxes: vec![],
                runners_up: vec![],
                zone: None,
                at: [x as f32, y as f32, 0.0],
                landmark: 0.0,
                pose: [x as f32, y as f32, 0.0],
                time,
            },
        };
        self.hub.push(view, image);
    }

    /// The goal's end.
    fn finish(&mut self, found: bool, steps: u32, time: f64, reason: &str) {
        self.hub.finish(EpisodeEnd {
            declared_found: found,
            success: None,
            steps,
            spl: None,
            time,
            verdict: if found {
                "FOUND".into()
            } else {
                reason.to_string()
            },
        });
    }
}
