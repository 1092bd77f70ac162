//! The table of known `.msg` definitions and the dependency resolution of schema texts.

use crate::{builtin_interfaces, diagnostic_msgs, geometry_msgs, pumpsph_msgs, rosgraph_msgs};
use crate::{sensor_msgs, std_msgs, RosMessage};

/// The separator rosbag2 writes between the definitions of a schema text.
const SEPARATOR: &str =
    "================================================================================";

/// ROS primitive type names (a field of one of these needs no dependency).
const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// `(type name, definition)` of every message type of this crate.
fn table() -> [(&'static str, &'static str); 16] {
    fn entry<T: RosMessage>() -> (&'static str, &'static str) {
        (T::TYPE_NAME, T::DEFINITION)
    }
    [
        entry::<builtin_interfaces::Time>(),
        entry::<std_msgs::Header>(),
        entry::<std_msgs::Float64>(),
        entry::<std_msgs::String>(),
        entry::<sensor_msgs::FluidPressure>(),
        entry::<geometry_msgs::Vector3>(),
        entry::<geometry_msgs::Wrench>(),
        entry::<geometry_msgs::WrenchStamped>(),
        entry::<rosgraph_msgs::Clock>(),
        entry::<diagnostic_msgs::KeyValue>(),
        entry::<diagnostic_msgs::DiagnosticStatus>(),
        entry::<diagnostic_msgs::DiagnosticArray>(),
        entry::<pumpsph_msgs::FlowRate>(),
        entry::<pumpsph_msgs::PumpState>(),
        entry::<pumpsph_msgs::PeriodStatistics>(),
        entry::<pumpsph_msgs::PumpStateStats>(),
    ]
}

/// The definition of `pkg/Type` (or `pkg/msg/Type`), if this crate knows it.
pub fn definition(type_name: &str) -> Option<&'static str> {
    let wanted = short_name(type_name);
    table()
        .into_iter()
        .find(|(name, _)| short_name(name) == wanted)
        .map(|(_, def)| def)
}

/// `pkg/msg/Type` -> `pkg/Type` (the form used in `MSG:` lines and field types).
fn short_name(type_name: &str) -> String {
    type_name.replacen("/msg/", "/", 1)
}

/// The package of a `pkg/Type` or `pkg/msg/Type` name.
fn package(type_name: &str) -> &str {
    type_name.split('/').next().unwrap_or(type_name)
}

/// The message types (as `pkg/Type`) that the fields of `definition` use, in field order;
/// unqualified names resolve to `own_package`.
pub(crate) fn field_types(definition: &str, own_package: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in definition.lines() {
        let code = line.split('#').next().unwrap_or("").trim();
        let Some(ty) = code.split_whitespace().next() else {
            continue;
        };
        // Strip array and bound suffixes: `Type[]`, `Type[3]`, `Type[<=3]`, `string<=5`.
        let base = ty.split(['[', '<']).next().unwrap_or(ty);
        if base.is_empty() || PRIMITIVES.contains(&base) {
            continue;
        }
        let full = if base.contains('/') {
            short_name(base)
        } else {
            format!("{own_package}/{base}")
        };
        out.push(full);
    }
    out
}

/// Builds the schema text of `type_name` whose own definition is `definition`.
/// Dependencies unknown to this crate are left out (the crate's tests prove there are none).
pub(crate) fn schema_text(type_name: &str, definition: &str) -> String {
    let mut text = definition.trim_end().to_owned();
    let mut seen = vec![short_name(type_name)];
    let mut stack: Vec<String> = field_types(definition, package(type_name));
    stack.reverse();
    // Depth-first, in order of first use, each type once.
    while let Some(dep) = stack.pop() {
        if seen.contains(&dep) {
            continue;
        }
        let Some(def) = self::definition(&dep) else {
            continue;
        };
        text.push('\n');
        text.push_str(SEPARATOR);
        text.push_str("\nMSG: ");
        text.push_str(&dep);
        text.push('\n');
        text.push_str(def.trim_end());
        let mut children = field_types(def, package(&dep));
        children.reverse();
        stack.extend(children);
        seen.push(dep);
    }
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry_msgs::WrenchStamped;

    #[test]
    fn wrench_stamped_schema_lists_header_time_wrench_vector3_once_each() {
        let schema = WrenchStamped::schema_text();
        let msg_lines: Vec<&str> = schema.lines().filter(|l| l.starts_with("MSG: ")).collect();
        assert_eq!(
            msg_lines,
            [
                "MSG: std_msgs/Header",
                "MSG: builtin_interfaces/Time",
                "MSG: geometry_msgs/Wrench",
                "MSG: geometry_msgs/Vector3",
            ]
        );
        let separators = schema.lines().filter(|l| *l == SEPARATOR).count();
        assert_eq!(separators, 4);
        assert_eq!(SEPARATOR.len(), 80);
        assert!(schema.starts_with(WrenchStamped::DEFINITION.trim_end()));
        // Each separator is followed by its MSG: line.
        assert_eq!(schema.matches(&format!("{SEPARATOR}\nMSG: ")).count(), 4);
    }

    #[test]
    fn field_types_resolve_relative_names_to_the_own_package() {
        let types = field_types(crate::geometry_msgs::Wrench::DEFINITION, "geometry_msgs");
        assert_eq!(types, ["geometry_msgs/Vector3", "geometry_msgs/Vector3"]);
        let types = field_types(
            "KeyValue[] values\nstring<=5 s\nint32[3] a\nbyte OK=0",
            "diagnostic_msgs",
        );
        assert_eq!(types, ["diagnostic_msgs/KeyValue"]);
    }

    #[test]
    fn types_without_dependencies_have_just_their_definition() {
        assert_eq!(
            crate::geometry_msgs::Vector3::schema_text(),
            format!("{}\n", crate::geometry_msgs::Vector3::DEFINITION.trim_end())
        );
    }
}
