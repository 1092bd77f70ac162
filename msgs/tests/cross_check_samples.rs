//! Hooks for `tests/cross_check_rosbags.py`, which compares this codec with the `rosbags`
//! CDR implementation. Both tests do nothing unless their environment variable is set:
//!
//! - `PUMPSPH_MSGS_SAMPLE_DIR=DIR`: write `DIR/<Type>.cdr` (our encoding of each sample)
//!   and `DIR/<Type>.schema.txt` (our MCAP schema text);
//! - `PUMPSPH_MSGS_PEER_DIR=DIR`: decode `DIR/<Type>.le.cdr` and `DIR/<Type>.be.cdr`
//!   (written by rosbags) and compare them with the samples.

mod common;

use std::path::PathBuf;

use pumpsph_msgs::{decode, encode, RosMessage};

fn dir(var: &str) -> Option<PathBuf> {
    std::env::var_os(var).map(PathBuf::from)
}

#[test]
fn write_samples_for_cross_check() {
    let Some(dir) = dir("PUMPSPH_MSGS_SAMPLE_DIR") else {
        return;
    };
    std::fs::create_dir_all(&dir).expect("create sample dir");
    fn write<T: RosMessage>(dir: &std::path::Path, name: &str, value: &T) {
        std::fs::write(dir.join(format!("{name}.cdr")), encode(value)).expect("write cdr");
        std::fs::write(dir.join(format!("{name}.schema.txt")), T::schema_text())
            .expect("write schema");
        std::fs::write(dir.join(format!("{name}.type.txt")), T::TYPE_NAME).expect("write type");
    }
    macro_rules! w {
        ($name:expr, $value:expr) => {
            write(&dir, $name, &$value)
        };
    }
    for_each_sample!(w);
}

#[test]
fn peer_encodings_decode_to_the_samples() {
    let Some(dir) = dir("PUMPSPH_MSGS_PEER_DIR") else {
        return;
    };
    let mut checked = 0;
    macro_rules! v {
        ($name:expr, $value:expr) => {{
            let expected = $value;
            for order in ["le", "be"] {
                let path = dir.join(format!("{}.{order}.cdr", $name));
                let bytes =
                    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let got = decode_as(&expected, &bytes)
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert_eq!(got, expected, "{}", path.display());
                checked += 1;
            }
        }};
    }
    fn decode_as<T: RosMessage>(_: &T, b: &[u8]) -> Result<T, pumpsph_msgs::MsgsError> {
        decode::<T>(b)
    }
    for_each_sample!(v);
    println!("decoded {checked} rosbags payloads");
}
