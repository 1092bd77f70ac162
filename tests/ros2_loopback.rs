//! ros2-client to ros2-client with separate Contexts (one DomainParticipant each), in one
//! process: a controller node subscribes to the plant state and commands an rpm ramp; the
//! shaft speed follows the commands under the slew limit and the fluid's torque resists the
//! rotation ([`check_speed_ramp`]). Waits for matching, never sleeps.

use futures::StreamExt;
use pumpsph_integration_tests::{check_speed_ramp, lockstep_config, run_with, runtime, Patience};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_msgs::std_msgs::Float64;
use pumpsph_node::plant::StopReason;
use pumpsph_node::topics::{self, Direction};
use pumpsph_node::transport::ros2::{context, create_topic, qos};
use ros2_client::{NodeName, NodeOptions};

const DOMAIN: u16 = 41;

#[test]
fn rpm_ramp_over_ros2_drives_the_shaft_against_the_fluid() {
    let mut cfg = lockstep_config(None, 0.6, 0.05);
    cfg.ros2.enabled = true;
    cfg.ros2.domain_id = Some(DOMAIN);
    let slew = cfg.command.slew_rpm_per_s;
    let rt = runtime();
    let (ready_tx, ready_rx) = tokio::sync::oneshot::channel();
    let controller = async move {
        ready_rx.await.expect("node started");
        let ctx = context(DOMAIN, true).expect("context");
        let mut node = ctx.new_node(NodeName::new("/", "test_controller").expect("name"), NodeOptions::new().enable_rosout(false)).expect("node");
        let spinner = node.spinner().expect("spinner");
        let spin = tokio::spawn(async move {
            let _ = spinner.spin().await;
        });
        let all = topics::topics("/pump", true, true, true, &[]);
        let state_t = all.iter().find(|t| t.name == "/pump/state").expect("state topic");
        let cmd_t = all.iter().find(|t| t.direction == Direction::In).expect("cmd topic");
        let sub = node
            .create_subscription::<PumpState>(&create_topic(&node, state_t).expect("topic"), Some(qos(state_t.qos)))
            .expect("sub");
        let publ = node.create_publisher::<Float64>(&create_topic(&node, cmd_t).expect("topic"), Some(qos(cmd_t.qos))).expect("pub");
        // Both directions must be matched before the first command: in lockstep a state
        // published before the state subscription matched would be lost and both sides
        // would wait for each other.
        tokio::time::timeout(std::time::Duration::from_secs(30), publ.wait_for_subscription(&node)).await.expect("command matched within 30 s");
        tokio::time::timeout(std::time::Duration::from_secs(30), sub.wait_for_publisher(&node)).await.expect("state matched within 30 s");
        let mut k = 1;
        let mut sent = vec![20.0];
        publ.async_publish(Float64 { data: 20.0 }).await.expect("publish");
        let mut seen = Vec::new();
        let mut patience = Patience::default();
        let mut stream = Box::pin(sub.async_stream());
        loop {
            let Ok(next) = tokio::time::timeout(Patience::WAIT, stream.next()).await else {
                patience.lost();
                publ.async_publish(Float64 { data: sent[sent.len() - 1] }).await.expect("publish");
                continue;
            };
            let (st, _) = next.expect("stream").expect("decodes as PumpState");
            patience.heard();
            let stopped = st.health == PumpState::HEALTH_STOPPED;
            seen.push(st);
            if stopped {
                break;
            }
            k += 1;
            sent.push((20.0 * k as f64).min(120.0));
            publ.async_publish(Float64 { data: sent[sent.len() - 1] }).await.expect("publish");
        }
        spin.abort();
        (seen, sent)
    };
    let (rep, (seen, sent)) = rt.block_on(async {
        tokio::join!(run_with(cfg, move |_| {
            let _ = ready_tx.send(());
        }), controller)
    });
    assert!(matches!(rep.stop, StopReason::EndTime), "{:?}", rep.stop);
    assert!(seen.len() >= 10, "{} states", seen.len());
    check_speed_ramp(&seen, &sent, slew);
}
