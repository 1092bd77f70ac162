//! ros2-client to ros2-client with separate Contexts (one DomainParticipant each), in one
//! process: a controller node subscribes to the plant state and commands an rpm ramp;
//! measured speed and torque change. Waits for matching, never sleeps.

use futures::StreamExt;
use pumpsph_integration_tests::{lockstep_config, run_with, runtime, Patience};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_msgs::std_msgs::Float64;
use pumpsph_node::plant::StopReason;
use pumpsph_node::topics::{self, Direction};
use pumpsph_node::transport::ros2::{context, create_topic, qos};
use ros2_client::{NodeName, NodeOptions};

const DOMAIN: u16 = 41;

#[test]
fn rpm_ramp_over_ros2_changes_speed_and_torque() {
    let mut cfg = lockstep_config(None, 0.6, 0.05);
    cfg.ros2.enabled = true;
    cfg.ros2.domain_id = Some(DOMAIN);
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
        publ.async_publish(Float64 { data: 20.0 }).await.expect("publish");
        let mut seen = Vec::new();
        let mut patience = Patience::default();
        let mut stream = Box::pin(sub.async_stream());
        loop {
            let Ok(next) = tokio::time::timeout(Patience::WAIT, stream.next()).await else {
                patience.lost();
                publ.async_publish(Float64 { data: (20.0 * k as f64).min(120.0) }).await.expect("publish");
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
            publ.async_publish(Float64 { data: (20.0 * k as f64).min(120.0) }).await.expect("publish");
        }
        spin.abort();
        seen
    };
    let (rep, seen) = rt.block_on(async {
        tokio::join!(run_with(cfg, move |_| {
            let _ = ready_tx.send(());
        }), controller)
    });
    assert!(matches!(rep.stop, StopReason::EndTime), "{:?}", rep.stop);
    assert!(seen.len() >= 10, "{} states", seen.len());
    let first = &seen[0];
    let last = seen.last().expect("states");
    assert!(last.shaft_speed_rpm > 100.0, "speed {}", last.shaft_speed_rpm);
    // The fluid resists the faster wheel: torque negative (pumping) and clearly changed.
    assert!(
        last.shaft_torque < 0.0 && (last.shaft_torque - first.shaft_torque).abs() > 0.2 * first.shaft_torque.abs(),
        "torque {} -> {}",
        first.shaft_torque,
        last.shaft_torque
    );
}
