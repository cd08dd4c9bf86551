//! The DDS side shared by the node, the sim bridge (geosem-ros-sim) and the
//! goal client: the context (domain id, loopback-only), QoS presets, topic
//! subscriptions and publishers, and the error type.

use ros2_client::dds::rustdds::Topic;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, Publisher, QosProfile, Subscription};
use std::net::{IpAddr, Ipv4Addr};
use std::time::Duration;

/// Why a ROS entity could not be created or used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RosError {
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
    #[error("bad ROS name {name:?}: {message}")]
    Name { name: String, message: String },
    /// ros2-client or RustDDS refused (a participant, node, topic, reader,
    /// writer or action call); the cause is theirs.
    #[error("DDS: {0}")]
    Dds(#[source] Box<dyn std::error::Error + Send + Sync>),
    #[error(transparent)]
    Motion(#[from] crate::motion::MotionError),
    #[error(transparent)]
    Brain(#[from] crate::brain::BrainError),
    #[error("the control thread panicked")]
    ControlThread,
    /// The node's control thread could not be started.
    #[error("cannot start the control thread: {0}")]
    Thread(#[source] std::io::Error),
    /// The classes a goal may name could not be read from the knowledge.
    #[error("cannot read the knowledge's classes: {0}")]
    Knowledge(#[source] Box<geosem_engine::KnowledgeError>),
    #[error("cannot install the Ctrl-C handler: {0}")]
    Signal(#[source] ctrlc::Error),
    /// Something the node or bridge was set up with (a world, an
    /// actuation, the viewer's server) failed; `what` names it.
    #[error("{what}: {source}")]
    Setup {
        what: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("{0}")]
    Other(String),
}

/// A ros2-client / RustDDS error as a [`RosError::Dds`], the cause kept.
pub fn dds_err(e: impl std::error::Error + Send + Sync + 'static) -> RosError {
    RosError::Dds(Box::new(e))
}

/// A subscription to `topic` (a ROS name from the parameters).
pub fn subscribe<T: 'static>(
    node: &mut Node,
    topic: &str,
    type_name: MessageTypeName,
    qos: &QosProfile,
) -> Result<Subscription<T>, RosError> {
    let topic = create_topic(node, topic, type_name, qos)?;
    node.create_subscription::<T>(&topic, None).map_err(dds_err)
}

/// A publisher on `topic` (a ROS name from the parameters).
pub fn advertise<T: serde::Serialize>(
    node: &mut Node,
    topic: &str,
    type_name: MessageTypeName,
    qos: &QosProfile,
) -> Result<Publisher<T>, RosError> {
    let topic = create_topic(node, topic, type_name, qos)?;
    node.create_publisher::<T>(&topic, None).map_err(dds_err)
}

fn create_topic(
    node: &mut Node,
    topic: &str,
    type_name: MessageTypeName,
    qos: &QosProfile,
) -> Result<Topic, RosError> {
    node.create_topic(&name(topic)?, type_name, qos)
        .map_err(dds_err)
}

/// Where and how to join the DDS domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Network {
    pub domain_id: u16,
    /// Only 127.0.0.1 for multicast, unicast locators and discovery.
    pub loopback_only: bool,
}

impl Network {
    /// `ROS_DOMAIN_ID` from the environment; loopback-only when `param` asks
    /// or `ROS_LOCALHOST_ONLY=1` / `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`.
    pub fn from_env(loopback_param: bool) -> Result<Network, RosError> {
        Ok(Network {
            domain_id: crate::params::domain_id_from_env()?,
            loopback_only: loopback_param || crate::params::localhost_only_from_env(),
        })
    }

    /// A ROS 2 context (one DDS participant).
    pub fn context(&self) -> Result<Context, RosError> {
        use ros2_client::dds::rustdds::DomainParticipantBuilder;
        let mut b = DomainParticipantBuilder::new(self.domain_id);
        if self.loopback_only {
            b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        }
        let dp = b.build().map_err(dds_err)?;
        Context::from_domain_participant(dp).map_err(dds_err)
    }
}

/// A topic or action name (`/camera/image_raw`).
pub fn name(full: &str) -> Result<Name, RosError> {
    Name::parse(full).map_err(|e| RosError::Name {
        name: full.to_string(),
        message: e.to_string(),
    })
}

/// Reliable, volatile, keep last `depth` (the `rclcpp` default is 10).
pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Best effort, keep last `depth` (`SensorDataQoS`).
pub fn best_effort(depth: usize) -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth })
}

/// Reliable, transient local, keep last 1: late subscribers (RViz started
/// after the node) get the last map and status.
pub fn latched() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

/// The QoS of the `find_object` action (both sides must agree).
pub fn action_qos() -> QosProfile {
    reliable(10)
}
