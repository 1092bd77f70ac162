//! The shipped Foxglove layout (docs/foxglove/pumpsph_plant.json) plots only topics and fields
//! the plant publishes: a renamed topic or field would leave a panel empty without a word.

use pumpsph_integration_tests::root;

#[test]
fn every_plotted_path_is_a_published_topic_and_field() {
    let text = std::fs::read_to_string(root().join("docs/foxglove/pumpsph_plant.json")).expect("layout");
    let layout: serde_json::Value = serde_json::from_str(&text).expect("the layout is JSON");
    let topics = pumpsph_node::topics::topics("/pump", true, true, true, &[]);
    let mut checked = 0;
    for (id, panel) in layout["configById"].as_object().expect("configById") {
        for path in panel["paths"].as_array().unwrap_or_else(|| panic!("{id}: no paths")) {
            let value = path["value"].as_str().expect("path value");
            let (topic, field) = value.split_once('.').unwrap_or_else(|| panic!("{id}: {value} has no field"));
            let t = topics.iter().find(|t| t.name == topic).unwrap_or_else(|| panic!("{id}: {topic} is not a plant topic"));
            // Each step of the field path is a field of the schema text (the message or one of
            // its dependencies): `wrench.torque.z` needs wrench, torque and z.
            let schema = (t.ty.schema_text)();
            for step in field.split('.') {
                assert!(
                    schema.lines().any(|l| l.split('#').next().unwrap_or("").split_whitespace().nth(1) == Some(step)),
                    "{id}: {topic} ({}) has no field {step}",
                    t.ty.full_name
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} paths");
}
