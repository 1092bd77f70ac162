//! Package `diagnostic_msgs`.

use serde::{Deserialize, Serialize};

use crate::ros_message::ros_message;
use crate::std_msgs::Header;

/// `diagnostic_msgs/msg/KeyValue`: one labelled value of a status.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Label of the value.
    pub key: String,
    /// The value, as text.
    pub value: String,
}
ros_message!(
    KeyValue,
    "diagnostic_msgs",
    "KeyValue",
    "std_defs/diagnostic_msgs/msg/KeyValue.msg"
);

/// `diagnostic_msgs/msg/DiagnosticStatus`: status of one component.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// Level of operation: [`Self::OK`], [`Self::WARN`], [`Self::ERROR`] or [`Self::STALE`].
    pub level: u8,
    /// Name of the component or test reporting.
    pub name: String,
    /// Description of the status.
    pub message: String,
    /// Hardware unique string.
    pub hardware_id: String,
    /// Values associated with the status.
    pub values: Vec<KeyValue>,
}
ros_message!(
    DiagnosticStatus,
    "diagnostic_msgs",
    "DiagnosticStatus",
    "std_defs/diagnostic_msgs/msg/DiagnosticStatus.msg"
);

impl DiagnosticStatus {
    /// Level: operating normally.
    pub const OK: u8 = 0;
    /// Level: warning.
    pub const WARN: u8 = 1;
    /// Level: error.
    pub const ERROR: u8 = 2;
    /// Level: no recent data.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`: statuses reported together.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Time of the report.
    pub header: Header,
    /// The components' statuses.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(
    DiagnosticArray,
    "diagnostic_msgs",
    "DiagnosticArray",
    "std_defs/diagnostic_msgs/msg/DiagnosticArray.msg"
);
