//! Fuzz target: the speed command decoder (and, on the same input, the other decoders)
//! must never panic, and an accepted payload must re-encode to the same value.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pumpsph_msgs::std_msgs::Float64;
use pumpsph_msgs::{decode, decode_speed_command, encode};

fuzz_target!(|data: &[u8]| {
    if let Ok(rpm) = decode_speed_command(data) {
        let again = decode_speed_command(&encode(&Float64 { data: rpm }));
        assert_eq!(again.map(f64::to_bits), Ok(rpm.to_bits()));
    }
    let _ = decode::<pumpsph_msgs::pumpsph_msgs::PumpState>(data);
    let _ = decode::<pumpsph_msgs::diagnostic_msgs::DiagnosticArray>(data);
    let _ = decode::<pumpsph_msgs::sensor_msgs::FluidPressure>(data);
});
