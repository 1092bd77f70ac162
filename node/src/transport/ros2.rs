//! ROS 2 transport over DDS (ros2-client / RustDDS).
//!
//! - Domain: `[ros2] domain_id`, else `ROS_DOMAIN_ID`, else 0 (ros2-client's `Context::new()`
//!   would always use 0).
//! - Loopback only by default: the participant is built with `with_only_networks([127.0.0.1])`
//!   and finds other local processes by unicast (rclpy side: `ROS_AUTOMATIC_DISCOVERY_RANGE=
//!   LOCALHOST`).
//! - QoS per topic from [`crate::topics`]: state and measurements reliable, volatile,
//!   keep-last 10 (matches rclpy's default subscriber); `/clock` best effort keep-last 1; the
//!   speed command subscription reliable keep-last 10 (a best-effort rclpy publisher would not
//!   match it; rclpy's default publisher does); the plant card `/pump/plant_info` reliable,
//!   transient-local, keep-last 1 (a late subscriber with transient-local durability gets it).
//! - Outgoing: the CDR bytes that the run loop encoded once for every consumer are published
//!   unchanged (see [`RawCdr`]), so DDS peers receive exactly what Zenoh peers receive and what
//!   is recorded, and replay republishes recorded bytes through the same publishers.
//! - Incoming: ros2-client decodes the speed command into [`Float64`] with its serde CDR
//!   decoder (cdr-encoding); a sample it cannot decode is handed to the plant as a
//!   [`MalformedCommand`] with ros2-client's reason, so it is rejected and reported like a
//!   bad Zenoh payload.

use std::collections::BTreeMap;
use std::net::Ipv4Addr;

use futures::StreamExt;
use pumpsph_msgs::std_msgs::Float64;
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, Subscription};
use ros2_client::qos::{Durability, History, QosProfile};
use serde::ser::SerializeTuple;

use crate::config::Ros2Config;
use crate::error::{NodeError, Result};
use crate::plant::{MalformedCommand, SpeedCommand, Via};
use crate::topics::{Direction, Reliability, Topic};
use crate::transport::CommandSink;

/// A CDR body (the payload without its 4-byte encapsulation header) that serialises as
/// itself: a tuple of `u8`s has no length prefix and no alignment in CDR, so ros2-client's
/// serialiser (which writes the little-endian header `00 01 00 00`, the one
/// [`pumpsph_msgs::encode`] writes) reproduces the payload byte for byte. One publisher type
/// serves every topic, live and in replay, and each message is encoded once for all consumers
/// instead of once more by ros2-client.
#[derive(Clone, Debug)]
pub struct RawCdr(pub Vec<u8>);

impl serde::Serialize for RawCdr {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(self.0.len())?;
        for b in &self.0 {
            t.serialize_element(b)?;
        }
        t.end()
    }
}

/// How long [`Ros2Transport::close`] keeps matched reliable writers alive for the last
/// samples to be delivered: more than one slow heartbeat period of RustDDS (1 s) plus the
/// repair round trip.
pub const LINGER: std::time::Duration = std::time::Duration::from_millis(1500);

/// The QoS of a topic.
pub fn qos(r: Reliability) -> QosProfile {
    match r {
        Reliability::Reliable { depth } => {
            QosProfile::publisher_default().history(History::KeepLast { depth: usize::try_from(depth).unwrap_or(10) })
        }
        Reliability::BestEffort => QosProfile::subscription_default(),
        Reliability::Latched => {
            QosProfile::publisher_default().history(History::KeepLast { depth: 1 }).durability(Durability::TransientLocal)
        }
    }
}

/// A DDS context for `domain`, loopback-only when asked.
///
/// # Errors
/// [`NodeError::Ros2`].
pub fn context(domain: u16, localhost_only: bool) -> Result<Context> {
    use ros2_client::dds::rustdds::DomainParticipantBuilder;
    let b = DomainParticipantBuilder::new(domain);
    let b = if localhost_only { b.with_only_networks([Ipv4Addr::LOCALHOST]) } else { b };
    let dp = b.build().map_err(|e| NodeError::Ros2(format!("domain participant (domain {domain}): {e}")))?;
    Context::from_domain_participant(dp).map_err(|e| NodeError::Ros2(format!("context: {e:?}")))
}

/// Split `/pump/state` into a namespace `/pump` and a base name `state` for [`Name::new`].
pub fn split_name(topic: &str) -> (String, String) {
    match topic.rfind('/') {
        Some(0) | None => ("/".to_string(), topic.trim_start_matches('/').to_string()),
        Some(i) => (topic[..i].to_string(), topic[i + 1..].to_string()),
    }
}

/// Create a topic on `node`.
///
/// # Errors
/// [`NodeError::Ros2`].
pub fn create_topic(node: &Node, t: &Topic) -> Result<ros2_client::dds::rustdds::Topic> {
    let (ns, base) = split_name(&t.name);
    let name = Name::new(&ns, &base).map_err(|e| NodeError::Ros2(format!("topic name {}: {e:?}", t.name)))?;
    node.create_topic(&name, MessageTypeName::new(t.ty.package, t.ty.name), &qos(t.qos))
        .map_err(|e| NodeError::Ros2(format!("topic {}: {e:?}", t.name)))
}

/// The node's ROS 2 side.
pub struct Ros2Transport {
    node: Node,
    publishers: BTreeMap<String, Publisher<RawCdr>>,
    tasks: Vec<tokio::task::JoinHandle<()>>,
    _context: Context,
}

impl Ros2Transport {
    /// Create the participant and node, a publisher per outgoing topic, and a subscription
    /// for the speed command feeding `sink`.
    ///
    /// # Errors
    /// [`NodeError::Ros2`] / [`NodeError::ConfigValue`] (bad `ROS_DOMAIN_ID`).
    pub fn start(cfg: &Ros2Config, topics: &[Topic], sink: CommandSink) -> Result<Self> {
        let domain = cfg.effective_domain()?;
        let ctx = context(domain, cfg.localhost_only)?;
        let mut node = ctx
            .new_node(
                NodeName::new("/", &cfg.node_name).map_err(|e| NodeError::Ros2(format!("node name {}: {e:?}", cfg.node_name)))?,
                NodeOptions::new().enable_rosout(false),
            )
            .map_err(|e| NodeError::Ros2(format!("node: {e:?}")))?;
        let mut tasks = Vec::new();
        let spinner = node.spinner().map_err(|e| NodeError::Ros2(format!("spinner: {e:?}")))?;
        tasks.push(tokio::spawn(async move {
            if let Err(e) = spinner.spin().await {
                tracing::warn!("ros2 spinner: {e:?}");
            }
        }));
        let mut publishers = BTreeMap::new();
        for t in topics {
            let topic = create_topic(&node, t)?;
            match t.direction {
                Direction::Out => {
                    let p = node
                        .create_publisher::<RawCdr>(&topic, Some(qos(t.qos)))
                        .map_err(|e| NodeError::Ros2(format!("publisher {}: {e:?}", t.name)))?;
                    publishers.insert(t.name.clone(), p);
                }
                Direction::In => {
                    let sub: Subscription<Float64> = node
                        .create_subscription(&topic, Some(qos(t.qos)))
                        .map_err(|e| NodeError::Ros2(format!("subscription {}: {e:?}", t.name)))?;
                    let sink = sink.clone();
                    let name = t.name.clone();
                    tasks.push(tokio::spawn(async move {
                        let mut stream = Box::pin(sub.async_stream());
                        while let Some(r) = stream.next().await {
                            match r {
                                Ok((m, _info)) => sink.send(SpeedCommand { via: Via::Ros2, message: Ok(m) }),
                                Err(e) => {
                                    // ros2-client does not hand out the bytes it failed on.
                                    tracing::debug!("ros2 {name}: undecodable sample: {e:?}");
                                    let reason = format!("ros2-client could not decode the sample: {e:?}");
                                    sink.send(SpeedCommand { via: Via::Ros2, message: Err(MalformedCommand { reason, payload_len: None }) });
                                }
                            }
                        }
                    }));
                }
            }
        }
        tracing::info!("ros2: node /{} on domain {domain}{}", cfg.node_name, if cfg.localhost_only { " (loopback only)" } else { "" });
        Ok(Self { node, publishers, tasks, _context: ctx })
    }

    /// Publish a CDR payload (with its 4-byte header) on `topic`.
    pub async fn publish(&self, topic: &str, payload: &[u8]) {
        let Some(p) = self.publishers.get(topic) else { return };
        let body = RawCdr(payload.get(4..).unwrap_or_default().to_vec());
        if let Err(e) = p.async_publish(body).await {
            tracing::warn!("ros2 publish on {topic}: {e:?}");
        }
    }

    /// Wait until `topic`'s publisher has a matched subscription.
    ///
    /// # Errors
    /// [`NodeError::Ros2`] when `topic` has no publisher.
    pub async fn wait_for_subscriber(&self, topic: &str) -> Result<()> {
        let p = self.publishers.get(topic).ok_or_else(|| NodeError::Ros2(format!("no publisher for {topic}")))?;
        p.wait_for_subscription(&self.node).await;
        Ok(())
    }

    /// Stop the tasks and drop the node, after giving the last samples time to arrive.
    ///
    /// Dropping a RustDDS writer removes it at once, together with the samples that its
    /// matched readers have not acknowledged yet: nothing is retransmitted after that. The
    /// final sample of a run (`health = STOPPED`) is published just before `close`, and its
    /// first transmission can be missed by a reader (it is repaired after the next heartbeat,
    /// up to 1 s later). ros2-client 0.12 does not expose the writer's
    /// `wait_for_acknowledgments`, so while any publisher has a matched subscription the
    /// transport stays up for [`LINGER`] (the spinner and command task keep running, so a
    /// late command is still answered with "after the plant stopped: ignored").
    pub async fn close(self) {
        let matched = self.publishers.values().any(|p| p.get_subscription_count(&self.node) > 0);
        if matched {
            tokio::time::sleep(LINGER).await;
        }
        for t in &self.tasks {
            t.abort();
        }
    }
}
