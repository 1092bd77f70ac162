//! Fuzz-style property test: thousands of random, truncated and mutated payloads go to every
//! decoder. None may panic (a panic fails the test), and whatever decodes re-encodes to a
//! payload that decodes to the same encoding (the decoder accepts only what it understands).

mod common;

use pumpsph_msgs::builtin_interfaces::Time;
use pumpsph_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use pumpsph_msgs::geometry_msgs::{Vector3, Wrench, WrenchStamped};
use pumpsph_msgs::pumpsph_msgs::{FlowRate, PeriodStatistics, PumpState, PumpStateStats};
use pumpsph_msgs::rosgraph_msgs::Clock;
use pumpsph_msgs::sensor_msgs::FluidPressure;
use pumpsph_msgs::std_msgs::{Float64, Header};
use pumpsph_msgs::{decode, decode_speed_command, encode, RosMessage};

/// xorshift64*: deterministic, dependency-free.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn byte(&mut self) -> u8 {
        self.next() as u8
    }
}

/// Decodes as `T`; on success checks that the value re-encodes stably.
fn check<T: RosMessage>(payload: &[u8]) -> bool {
    match decode::<T>(payload) {
        Ok(v) => {
            let once = encode(&v);
            let again = decode::<T>(&once).map(|w| encode(&w));
            assert_eq!(again.as_ref(), Ok(&once), "{} re-encoding", T::TYPE_NAME);
            true
        }
        Err(e) => {
            // Errors must render (Display is part of the contract).
            assert!(!e.to_string().is_empty());
            false
        }
    }
}

/// Every decoder of the crate; returns how many accepted the payload.
fn feed_all(payload: &[u8]) -> usize {
    let _ = decode_speed_command(payload);
    [
        check::<Time>(payload),
        check::<Header>(payload),
        check::<Float64>(payload),
        check::<FluidPressure>(payload),
        check::<Vector3>(payload),
        check::<Wrench>(payload),
        check::<WrenchStamped>(payload),
        check::<Clock>(payload),
        check::<KeyValue>(payload),
        check::<DiagnosticStatus>(payload),
        check::<DiagnosticArray>(payload),
        check::<FlowRate>(payload),
        check::<PumpState>(payload),
        check::<pumpsph_msgs::std_msgs::String>(payload),
        check::<PeriodStatistics>(payload),
        check::<PumpStateStats>(payload),
    ]
    .into_iter()
    .filter(|ok| *ok)
    .count()
}

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut p = seed.to_vec();
    for _ in 0..=rng.below(4) {
        match rng.below(7) {
            0 if !p.is_empty() => {
                let i = rng.below(p.len());
                p[i] = rng.byte();
            }
            1 if !p.is_empty() => {
                let i = rng.below(p.len());
                p[i] ^= 1 << rng.below(8);
            }
            2 => p.truncate(rng.below(p.len() + 1)),
            3 if p.len() >= 8 => {
                // A hostile length prefix at an aligned body offset.
                let at = 4 + 4 * rng.below((p.len() - 4) / 4);
                let huge =
                    [u32::MAX, u32::MAX / 2, 0x8000_0000, 1 << 20, p.len() as u32][rng.below(5)];
                if at + 4 <= p.len() {
                    p[at..at + 4].copy_from_slice(&huge.to_le_bytes());
                }
            }
            4 => {
                let n = rng.below(16);
                p.extend((0..n).map(|_| rng.byte()));
            }
            5 if p.len() >= 2 => p[1] ^= 1, // flip byte order
            6 if !p.is_empty() => {
                let i = rng.below(p.len());
                p.remove(i);
            }
            _ => {}
        }
    }
    p
}

#[test]
fn random_payloads_never_panic_any_decoder() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for i in 0..4000 {
        let len = rng.below(160);
        let mut p: Vec<u8> = (0..len).map(|_| rng.byte()).collect();
        if i % 2 == 0 && p.len() >= 4 {
            p[..4].copy_from_slice(&[0, (i % 4 == 0) as u8, 0, 0]);
        }
        feed_all(&p);
    }
}

#[test]
fn mutated_and_truncated_samples_never_panic_any_decoder() {
    let mut seeds = Vec::new();
    macro_rules! add {
        ($name:expr, $value:expr) => {
            seeds.push(encode(&$value));
        };
    }
    for_each_sample!(add);
    let mut rng = Rng(42);
    let mut accepted = 0;
    for seed in &seeds {
        for len in 0..=seed.len() {
            feed_all(&seed[..len]);
        }
        for _ in 0..600 {
            accepted += feed_all(&mutate(&mut rng, seed));
        }
    }
    // Sanity: the mutations are not all rejected (the test exercises the success path too).
    assert!(accepted > 100, "only {accepted} mutated payloads decoded");
}
