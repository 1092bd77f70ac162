//! Zenoh transport with zenoh-bridge-ros2dds conventions: key = ROS topic without the
//! leading '/' (after an optional prefix), payload = CDR bytes including the 4-byte
//! encapsulation header. Peer mode, multicast scouting off by default, endpoints from config.
//! Received speed commands are decoded here ([`SpeedCommand::decode`]), in the subscriber's
//! callback. A latched topic (the plant card) is also a queryable: a `get` on its key answers
//! with the last payload put, so a peer that connects later still reads it (Zenoh's stand-in
//! for DDS's transient-local durability).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use zenoh::Wait;

use zenoh::qos::CongestionControl;

use crate::config::ZenohConfig;
use crate::error::{NodeError, Result};
use crate::plant::{SpeedCommand, Via};
use crate::topics::{zenoh_key, Direction, Reliability, Topic};
use crate::transport::CommandSink;

/// Build a zenoh config for `cfg` (peer mode).
///
/// # Errors
/// [`NodeError::Zenoh`] for endpoints zenoh does not accept.
pub fn session_config(cfg: &ZenohConfig) -> Result<zenoh::Config> {
    let mut c = zenoh::Config::default();
    let ins = |c: &mut zenoh::Config, k: &str, v: String| c.insert_json5(k, &v).map_err(|e| NodeError::Zenoh(format!("config {k} = {v}: {e}")));
    ins(&mut c, "mode", "\"peer\"".into())?;
    ins(&mut c, "scouting/multicast/enabled", cfg.multicast_scouting.to_string())?;
    let list = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
    ins(&mut c, "listen/endpoints", list(&cfg.listen))?;
    ins(&mut c, "connect/endpoints", list(&cfg.connect))?;
    Ok(c)
}

/// Open a session.
///
/// # Errors
/// [`NodeError::Zenoh`].
pub async fn open(cfg: &ZenohConfig) -> Result<zenoh::Session> {
    let c = session_config(cfg)?;
    zenoh::open(c).await.map_err(|e| NodeError::Zenoh(format!("cannot open a session (listen {:?}, connect {:?}): {e}", cfg.listen, cfg.connect)))
}

/// The node's Zenoh side.
pub struct ZenohTransport {
    session: zenoh::Session,
    publishers: BTreeMap<String, zenoh::pubsub::Publisher<'static>>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    /// The last payload of each latched topic, which its queryable answers with.
    latched: BTreeMap<String, Arc<Mutex<Option<Vec<u8>>>>>,
    _queryables: Vec<zenoh::query::Queryable<()>>,
}

impl ZenohTransport {
    /// Open a session, declare a publisher for every outgoing topic and a subscriber for
    /// every incoming one (feeding `sink`).
    ///
    /// # Errors
    /// [`NodeError::Zenoh`].
    pub async fn start(cfg: &ZenohConfig, topics: &[Topic], sink: CommandSink) -> Result<Self> {
        let session = open(cfg).await?;
        let mut publishers = BTreeMap::new();
        let mut subs = Vec::new();
        let mut latched = BTreeMap::new();
        let mut queryables = Vec::new();
        for t in topics {
            let key = zenoh_key(&cfg.key_prefix, &t.name);
            match t.direction {
                Direction::Out => {
                    // Reliable topics block rather than drop under congestion (zenoh's
                    // default for puts is to drop), as the DDS side's reliable QoS does.
                    let congestion = match t.qos {
                        Reliability::Reliable { .. } | Reliability::Latched => CongestionControl::Block,
                        Reliability::BestEffort => CongestionControl::Drop,
                    };
                    if t.qos == Reliability::Latched {
                        let last: Arc<Mutex<Option<Vec<u8>>>> = Arc::new(Mutex::new(None));
                        let held = last.clone();
                        let q = session
                            .declare_queryable(key.clone())
                            .callback(move |query| {
                                let payload = held.lock().map(|g| g.clone()).unwrap_or_default();
                                if let Some(p) = payload {
                                    if let Err(e) = query.reply(query.key_expr().clone(), p).wait() {
                                        tracing::debug!("zenoh reply on {}: {e}", query.key_expr());
                                    }
                                }
                            })
                            .await
                            .map_err(|e| NodeError::Zenoh(format!("queryable {key}: {e}")))?;
                        queryables.push(q);
                        latched.insert(t.name.clone(), last);
                    }
                    let p = session
                        .declare_publisher(key.clone())
                        .congestion_control(congestion)
                        .await
                        .map_err(|e| NodeError::Zenoh(format!("publisher {key}: {e}")))?;
                    publishers.insert(t.name.clone(), p);
                }
                Direction::In => {
                    let sink = sink.clone();
                    let s = session
                        .declare_subscriber(key.clone())
                        .callback(move |sample| sink.send(SpeedCommand::decode(&sample.payload().to_bytes(), Via::Zenoh)))
                        .await
                        .map_err(|e| NodeError::Zenoh(format!("subscriber {key}: {e}")))?;
                    subs.push(s);
                }
            }
        }
        Ok(Self { session, publishers, _subscribers: subs, latched, _queryables: queryables })
    }

    /// Publish `payload` on `topic` (a topic without a publisher is ignored).
    pub async fn publish(&self, topic: &str, payload: &[u8]) {
        if let Some(held) = self.latched.get(topic) {
            if let Ok(mut g) = held.lock() {
                *g = Some(payload.to_vec());
            }
        }
        if let Some(p) = self.publishers.get(topic) {
            if let Err(e) = p.put(payload.to_vec()).await {
                tracing::warn!("zenoh put on {topic}: {e}");
            }
        }
    }

    /// Wait until the publisher of `topic` has a matching subscriber.
    ///
    /// # Errors
    /// [`NodeError::Zenoh`] when `topic` has no publisher or zenoh fails.
    pub async fn wait_for_subscriber(&self, topic: &str) -> Result<()> {
        let p = self.publishers.get(topic).ok_or_else(|| NodeError::Zenoh(format!("no publisher for {topic}")))?;
        wait_matching(p).await
    }

    /// Close the session.
    pub async fn close(self) {
        drop(self._subscribers);
        drop(self._queryables);
        drop(self.publishers);
        if let Err(e) = self.session.close().await {
            tracing::warn!("zenoh close: {e}");
        }
    }
}

/// Wait until `p` has a matching subscriber (no sleeping: the matching listener wakes us).
///
/// # Errors
/// [`NodeError::Zenoh`].
pub async fn wait_matching(p: &zenoh::pubsub::Publisher<'_>) -> Result<()> {
    let listener = p.matching_listener().await.map_err(|e| NodeError::Zenoh(format!("matching listener: {e}")))?;
    if p.matching_status().await.map_err(|e| NodeError::Zenoh(format!("matching status: {e}")))?.matching() {
        return Ok(());
    }
    while let Ok(s) = listener.recv_async().await {
        if s.matching() {
            return Ok(());
        }
    }
    Err(NodeError::Zenoh("matching listener closed".into()))
}
