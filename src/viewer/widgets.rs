//! The widgets on screen by label, place and state, for the `widgets` event: what a script
//! (the tests under Xvfb among them) clicks by name rather than by a remembered
//! position. Read from the AccessKit tree egui builds for screen readers, which the
//! viewer asks egui for only when it writes events.

use std::collections::HashMap;

use egui::accesskit::{Node, NodeId};

use super::events::{Event, EventLog, WidgetPlace};

/// The clickable, labelled widgets of the last frame that changed them.
#[derive(Default)]
pub struct Widgets {
    last: Vec<WidgetPlace>,
}

impl Widgets {
    /// Emits a `widgets` event when this frame's labelled widgets that take a click or
    /// the keyboard (their labels, places or states) differ from those last reported.
    pub fn observe(&mut self, output: &egui::PlatformOutput, events: &mut EventLog) {
        let Some(update) = &output.accesskit_update else {
            return;
        };
        let nodes: HashMap<NodeId, &Node> = update.nodes.iter().map(|(id, node)| (*id, node)).collect();
        let mut now: Vec<WidgetPlace> = update
            .nodes
            .iter()
            .filter(|(_, node)| {
                use egui::accesskit::Action;
                node.supports_action(Action::Click) || node.supports_action(Action::Focus)
            })
            .filter_map(|(_, node)| {
                let (label, b) = (label_of(node, &nodes)?, node.bounds()?);
                let rect = [b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0].map(|v| v.round() as i32);
                let checked = node.toggled().map(|t| t == egui::accesskit::Toggled::True);
                let (role, value) = (format!("{:?}", node.role()), node.numeric_value());
                Some(WidgetPlace { label: label.to_string(), role, rect, checked, value })
            })
            .collect();
        // In reading order, so that equal frames compare equal.
        now.sort_by_key(|w| (w.rect[1], w.rect[0]));
        if now != self.last {
            events.emit(Event::Widgets { widgets: now.clone() });
            self.last = now;
        }
    }
}

/// A widget's label: its own, or that of the label naming it (a slider's text is a
/// label of its own, linked by `labelled_by`).
fn label_of<'a>(node: &'a Node, nodes: &HashMap<NodeId, &'a Node>) -> Option<&'a str> {
    // A label node carries its text as its value.
    let text = |n: &&'a Node| n.label().or_else(|| n.value());
    node.label().or_else(|| node.labelled_by().iter().find_map(|id| nodes.get(id).and_then(text)))
}
