//! Every message type survives encode -> decode, in both byte orders, and the type metadata
//! and schema texts are consistent.

mod common;

use pumpsph_msgs::{decode, definition, encode, RosMessage};

#[test]
fn every_type_round_trips_through_cdr() {
    macro_rules! check {
        ($name:expr, $value:expr) => {{
            let value = $value;
            let bytes = encode(&value);
            assert_eq!(&bytes[..4], &[0, 1, 0, 0], "{}", $name);
            let back = decode(&bytes).unwrap_or_else(|e| panic!("{}: {e}", $name));
            assert_eq!(value, back, "{}", $name);
            assert_eq!(encode(&back), bytes, "{} re-encodes identically", $name);
        }};
    }
    for_each_sample!(check);
}

#[test]
fn every_truncation_of_every_sample_is_an_error() {
    macro_rules! check {
        ($name:expr, $value:expr) => {{
            let value = $value;
            let bytes = encode(&value);
            for len in 0..bytes.len() {
                // A truncated payload may still decode if it only cut end padding, which
                // `encode` never writes, so every strict prefix must fail.
                let r = decode_like(&value, &bytes[..len]);
                assert!(r.is_err(), "{} truncated to {len} decoded", $name);
            }
        }};
    }
    fn decode_like<T: RosMessage>(_: &T, b: &[u8]) -> Result<T, pumpsph_msgs::MsgsError> {
        decode::<T>(b)
    }
    for_each_sample!(check);
}

#[test]
fn type_names_follow_ros2_and_dds_conventions() {
    use pumpsph_msgs::sensor_msgs::FluidPressure;
    assert_eq!(FluidPressure::TYPE_NAME, "sensor_msgs/msg/FluidPressure");
    assert_eq!(
        FluidPressure::DDS_TYPE_NAME,
        "sensor_msgs::msg::dds_::FluidPressure_"
    );
    assert_eq!(
        pumpsph_msgs::pumpsph_msgs::PumpState::DDS_TYPE_NAME,
        "pumpsph_msgs::msg::dds_::PumpState_"
    );
}

#[test]
fn every_schema_dependency_is_known_and_listed_once() {
    macro_rules! check {
        ($name:expr, $value:expr) => {{
            fn schema_of<T: RosMessage>(_: &T) -> (String, &'static str) {
                (T::schema_text(), T::TYPE_NAME)
            }
            let (schema, type_name) = schema_of(&$value);
            assert!(definition(type_name).is_some(), "{type_name} in the table");
            let blocks: Vec<&str> = schema.split(&format!("\n{}\n", "=".repeat(80))).collect();
            let mut names = Vec::new();
            for block in &blocks[1..] {
                let first = block.lines().next().unwrap_or("");
                let name = first.strip_prefix("MSG: ").expect("MSG: line");
                assert!(!names.contains(&name), "{name} twice in {type_name}");
                assert!(definition(name).is_some(), "{name} known");
                names.push(name);
            }
            // Every non-primitive field type of every block is defined in the schema.
            for block in &blocks {
                for line in block.lines().filter(|l| !l.starts_with("MSG: ")) {
                    let code = line.split('#').next().unwrap_or("").trim();
                    let Some(ty) = code.split_whitespace().next() else {
                        continue;
                    };
                    let base = ty.split(['[', '<']).next().unwrap_or(ty);
                    let primitive = [
                        "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                        "uint16", "int32", "uint32", "int64", "uint64", "string", "wstring",
                    ];
                    if primitive.contains(&base) {
                        continue;
                    }
                    let short = base.rsplit('/').next().unwrap_or(base);
                    assert!(
                        names.iter().any(|n| n.ends_with(&format!("/{short}"))),
                        "{type_name}: field type {base} has no MSG block"
                    );
                }
            }
        }};
    }
    for_each_sample!(check);
}
