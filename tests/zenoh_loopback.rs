//! In-process Zenoh round trip: a controller session (separate from the node's) subscribes
//! to the plant state and drives an rpm ramp over the command key; the shaft speed follows
//! the commands under the slew limit and the fluid's torque resists the rotation
//! ([`check_speed_ramp`]). Keys and payloads follow zenoh-bridge-ros2dds conventions.

use pumpsph_integration_tests::{check_speed_ramp, lockstep_config, rpm, run_with, runtime, Patience};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_node::config::ZenohConfig;
use pumpsph_node::plant::StopReason;
use pumpsph_node::transport::zenoh::{open, wait_matching};

#[test]
fn rpm_ramp_over_zenoh_drives_the_shaft_against_the_fluid() {
    let endpoint = "tcp/127.0.0.1:17447".to_string();
    let mut cfg = lockstep_config(None, 0.6, 0.05);
    cfg.zenoh = ZenohConfig { enabled: true, listen: vec![endpoint.clone()], ..Default::default() };
    let slew = cfg.command.slew_rpm_per_s;
    let rt = runtime();
    let (ready_tx, ready_rx) = tokio::sync::oneshot::channel();
    let controller = async move {
        ready_rx.await.expect("node started");
        let s = open(&ZenohConfig { enabled: true, connect: vec![endpoint], ..Default::default() }).await.expect("session");
        let states = s.declare_subscriber("pump/state").await.expect("sub");
        let clock = s.declare_subscriber("clock").await.expect("clock sub");
        let cmd = s.declare_publisher("pump/cmd/speed_rpm").await.expect("pub");
        wait_matching(&cmd).await.expect("node's command subscriber matched");
        let mut k = 1;
        let mut patience = Patience::default();
        let mut sent = vec![20.0];
        cmd.put(rpm(20.0)).await.expect("put");
        let mut seen = Vec::new();
        loop {
            let Ok(sample) = tokio::time::timeout(Patience::WAIT, states.recv_async()).await else {
                patience.lost();
                cmd.put(rpm(sent[sent.len() - 1])).await.expect("put");
                continue;
            };
            let sample = sample.expect("sample");
            patience.heard();
            let st: PumpState = pumpsph_msgs::decode(&sample.payload().to_bytes()).expect("CDR PumpState");
            let stopped = st.health == PumpState::HEALTH_STOPPED;
            seen.push(st);
            if stopped {
                break;
            }
            k += 1;
            sent.push((20.0 * k as f64).min(120.0));
            cmd.put(rpm(sent[sent.len() - 1])).await.expect("put");
        }
        let clock_msgs = std::iter::from_fn(|| clock.try_recv().ok().flatten()).count();
        s.close().await.ok();
        (seen, sent, clock_msgs)
    };
    let (rep, (seen, sent, clock_msgs)) = rt.block_on(async {
        tokio::join!(run_with(cfg, move |_| {
            let _ = ready_tx.send(());
        }), controller)
    });
    assert!(matches!(rep.stop, StopReason::EndTime), "{:?}", rep.stop);
    assert!(seen.len() >= 10, "{} states", seen.len());
    assert!(clock_msgs >= 10, "{clock_msgs} clock samples");
    check_speed_ramp(&seen, &sent, slew);
}
