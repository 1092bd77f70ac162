//! The binary stopped by SIGINT (and SIGTERM) finishes its recording: the file is valid,
//! summarised, and its last state says "stopped on request". Lives in the `pumpsph` package
//! so that cargo builds the binary for it (`CARGO_BIN_EXE_pumpsph`).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_node::reading::Recording;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace").to_path_buf()
}

fn stop_with(signal: &str) {
    let dir = std::env::temp_dir().join(format!("pumpsph-signal-{}-{signal}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("s.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pumpsph"))
        .current_dir(root())
        .args(["run", "--end-time", "60", "--quiet", "--record-file"])
        .arg(&file)
        .env("RUST_LOG", "info")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn pumpsph");
    // Ready when the plant reports its particle count; then wait for the first checkpoint
    // (the file grows past its header) so that the run is really under way.
    let stderr = child.stderr.take().expect("stderr");
    let mut lines = BufReader::new(stderr).lines();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let line = lines.next().expect("pumpsph ended before it was ready").expect("line");
        if line.contains("plant ready") {
            break;
        }
        assert!(Instant::now() < deadline, "not ready within 60 s");
    }
    std::thread::spawn(move || for _ in lines {});
    let initial = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
    while std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0) <= initial {
        assert!(Instant::now() < deadline, "no checkpoint within 60 s");
        std::thread::yield_now();
        std::thread::sleep(Duration::from_millis(20)); // polling a file size, not waiting blindly
    }
    let pid = child.id().to_string();
    let st = Command::new("kill").args([signal, &pid]).status().expect("kill");
    assert!(st.success());
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "did not stop within 30 s of {signal}");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(0), "exit status after {signal}");
    let rec = Recording::read(&file).expect("finished recording after the signal");
    assert!(rec.has_summary);
    let last: PumpState = pumpsph_msgs::decode(&rec.on("/pump/state").last().expect("states").data).expect("decode");
    assert_eq!(last.health, PumpState::HEALTH_STOPPED);
    assert_eq!(last.health_message, "stopped on request");
    assert!(last.header.stamp.as_secs_f64() < 60.0);
}

#[test]
fn sigint_finishes_the_recording() {
    stop_with("-INT");
}

#[test]
fn sigterm_finishes_the_recording() {
    stop_with("-TERM");
}
