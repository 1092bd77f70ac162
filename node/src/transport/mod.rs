//! Transports: ROS 2 over DDS ([`ros2`]) and Zenoh ([`zenoh`]). Both publish the CDR payloads
//! that the run loop encodes once per sample (the same bytes go to the recorder), and hand
//! every received speed command to the plant decoded ([`SpeedCommand`]), or with the reason
//! it could not be decoded.

pub mod ros2;
pub mod zenoh;

pub use self::ros2::Ros2Transport;
pub use self::zenoh::ZenohTransport;

use crate::plant::{PlantInput, SpeedCommand};

/// Where received commands go: the plant's bounded input channel.
#[derive(Clone)]
pub struct CommandSink {
    tx: std::sync::mpsc::SyncSender<PlantInput>,
}

impl CommandSink {
    /// A sink feeding `tx`.
    pub fn new(tx: std::sync::mpsc::SyncSender<PlantInput>) -> Self {
        Self { tx }
    }

    /// Forward a command; never blocks (a full queue drops the command and says so).
    pub fn send(&self, command: SpeedCommand) {
        let via = command.via;
        match self.tx.try_send(PlantInput::SpeedCommand(command)) {
            Ok(()) => {}
            Err(std::sync::mpsc::TrySendError::Full(_)) => {
                tracing::warn!("speed command from {via} dropped: the plant's command queue is full");
            }
            Err(std::sync::mpsc::TrySendError::Disconnected(_)) => {
                tracing::debug!("speed command from {via} after the plant stopped: ignored");
            }
        }
    }
}
